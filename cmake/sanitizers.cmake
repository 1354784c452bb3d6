# EYELOOP_SANITIZE: every target compiled and linked with AddressSanitizer and
# UndefinedBehaviorSanitizer, any undefined behaviour fatal (scripts/sanitize runs the unit tests
# so). EYELOOP_FUZZ: the same, plus libFuzzer's coverage instrumentation (fuzzer-no-link); the
# fuzzers link libFuzzer itself (tests/fuzz/CMakeLists.txt). Both need clang++, whose libFuzzer
# and sanitizer runtimes Debian ships with the compiler.
if(EYELOOP_SANITIZE OR EYELOOP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EYELOOP_SANITIZE and EYELOOP_FUZZ need clang++ "
                        "(-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(eyeloop_sanitizers address,undefined)
  if(EYELOOP_FUZZ)
    set(eyeloop_sanitizers fuzzer-no-link,${eyeloop_sanitizers})
  endif()
  # -g: the reports name lines. vptr: ViSP's and OpenCV's classes come without sanitizer type
  # information, and the check reports their own casts.
  add_compile_options(-fsanitize=${eyeloop_sanitizers} -fno-sanitize-recover=undefined
                      -fno-sanitize=vptr -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
endif()
