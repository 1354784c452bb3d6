# libFuzzer targets (configured with -DEYELOOP_FUZZ=ON, clang++ only; scripts/fuzz runs them).
# Every library is compiled with -fsanitize=fuzzer-no-link,address,undefined (the top-level
# CMakeLists), so the fuzzers see its coverage and the sanitizers check it; only the fuzzers link
# libFuzzer's main. Each fuzzer <name> is <build>/fuzzers/<name> and starts from the seed corpus
# tests/fuzz/corpus/<name>/ (small valid inputs).

set(EYELOOP_FUZZER_DIR ${PROJECT_BINARY_DIR}/fuzzers)

# eyeloop_add_fuzzer(<name> SOURCES <file>... LIBRARIES <lib>...)
# The executable <name>, written to ${EYELOOP_FUZZER_DIR}, where scripts/fuzz finds every fuzzer.
# SOURCES: the file defining LLVMFuzzerTestOneInput (tests/fuzz/<name>.cc), and any single source
# file of a library the fuzzer should not link whole (e.g. one file of eyeloop::app).
function(eyeloop_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "eyeloop_add_fuzzer(${name}): no SOURCES")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${EYELOOP_FUZZER_DIR})
endfunction()

eyeloop_add_fuzzer(camera_intrinsics_fuzzer
  SOURCES camera_intrinsics_fuzzer.cc LIBRARIES eyeloop::vision)
eyeloop_add_fuzzer(online_handeye_state_fuzzer
  SOURCES online_handeye_state_fuzzer.cc LIBRARIES eyeloop::io eyeloop::calib)
eyeloop_add_fuzzer(handeye_file_fuzzer
  SOURCES handeye_file_fuzzer.cc ${PROJECT_SOURCE_DIR}/app/handeye_file.cc
  LIBRARIES eyeloop::io nlohmann_json::nlohmann_json)
eyeloop_add_fuzzer(apriltag_estimator_fuzzer
  SOURCES apriltag_estimator_fuzzer.cc LIBRARIES eyeloop::vision)

# The LCM messages' validated decoding and the LCM log reader: tests/fuzz/lcm/.
add_subdirectory(lcm)
