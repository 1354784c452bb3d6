# libFuzzer targets of what eyeloop reads from the network and from LCM logs: each LCM
# message's validated decoding (messages/validated_decode.h) and the LCM log reader
# (recording/lcm_log_reader.h). Added by tests/fuzz/CMakeLists.txt (-DEYELOOP_FUZZ=ON, clang);
# written to ${EYELOOP_FUZZER_DIR} with the others, where scripts/fuzz runs them.
# The targets compile the sources they test with the sanitizers (not the libraries, which are
# built without them): they need the generated LCM headers, and eyeloop::vision for the camera
# model that camera_info_t's contents are checked against.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EYELOOP_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

set(lcm_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1)
function(eyeloop_add_lcm_fuzzer name)
  add_executable(${name} ${name}.cc ${ARGN})
  add_dependencies(${name} eyeloop_messages_generated)
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}
    ${PROJECT_BINARY_DIR}/messages/include)
  target_compile_options(${name} PRIVATE ${lcm_fuzz_flags})
  target_link_options(${name} PRIVATE ${lcm_fuzz_flags})
  target_link_libraries(${name} PRIVATE Eigen3::Eigen)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${EYELOOP_FUZZER_DIR})
endfunction()

eyeloop_add_lcm_fuzzer(lcm_message_fuzzer
  ${PROJECT_SOURCE_DIR}/messages/validated_decode.cc
  ${PROJECT_SOURCE_DIR}/messages/camera_info_message.cc
  ${PROJECT_SOURCE_DIR}/core/internal_error.cc)
eyeloop_add_lcm_fuzzer(lcm_log_fuzzer
  ${PROJECT_SOURCE_DIR}/messages/validated_decode.cc
  ${PROJECT_SOURCE_DIR}/messages/camera_info_message.cc
  ${PROJECT_SOURCE_DIR}/recording/lcm_log_reader.cc
  ${PROJECT_SOURCE_DIR}/core/internal_error.cc)
target_link_libraries(lcm_message_fuzzer PRIVATE eyeloop::vision)
target_link_libraries(lcm_log_fuzzer PRIVATE eyeloop::vision)

# The seed corpora's generator (tests/fuzz/corpus/lcm_*), run by hand when a type changes.
add_executable(lcm_fuzz_corpus make_corpus.cc)
target_link_libraries(lcm_fuzz_corpus PRIVATE eyeloop::messages)
