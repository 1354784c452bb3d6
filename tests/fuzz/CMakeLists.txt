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
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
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
eyeloop_add_fuzzer(board_estimators_fuzzer
  SOURCES board_estimators_fuzzer.cc LIBRARIES eyeloop::vision)

# The LCM messages' validated decoding and the LCM log reader: tests/fuzz/lcm/.
add_subdirectory(lcm)

# File parsers and option formats.
# Each is built from its reader's own sources on eyeloop::core (and ViSP's core where the reader
# calls it), not on the whole library the reader lives in: the same code, without waiting for
# (or instrumenting) the solvers it never reaches.
set(src ${PROJECT_SOURCE_DIR})
eyeloop_add_fuzzer(json_file_fuzzer SOURCES json_file_fuzzer.cc LIBRARIES eyeloop::core)
eyeloop_add_fuzzer(stations_csv_fuzzer SOURCES stations_csv_fuzzer.cc ${src}/io/stations_csv.cc
  ${src}/io/station_checks.cc LIBRARIES eyeloop::core)
eyeloop_add_fuzzer(target_detections_fuzzer SOURCES target_detections_fuzzer.cc
  ${src}/io/target_detections.cc LIBRARIES eyeloop::core)
eyeloop_add_fuzzer(pose_stream_fuzzer SOURCES pose_stream_fuzzer.cc ${src}/io/pose_stream_csv.cc
  LIBRARIES eyeloop::calib eyeloop::core)
eyeloop_add_fuzzer(visp_pose_yaml_fuzzer SOURCES visp_pose_yaml_fuzzer.cc
  ${src}/io/visp_pose_yaml.cc ${src}/io/pose_file_pattern.cc ${src}/io/station_checks.cc
  LIBRARIES eyeloop::core visp_core)
eyeloop_add_fuzzer(moveit_samples_fuzzer SOURCES moveit_samples_fuzzer.cc
  ${src}/io/moveit_samples.cc ${src}/io/station_checks.cc LIBRARIES eyeloop::core)
eyeloop_add_fuzzer(mission_fuzzer SOURCES mission_fuzzer.cc ${src}/servo/mission.cc
  LIBRARIES eyeloop::core)
eyeloop_add_fuzzer(intrinsics_option_fuzzer SOURCES intrinsics_option_fuzzer.cc
  ${src}/app/intrinsics_option.cc ${src}/app/option_parser.cc LIBRARIES eyeloop::vision)
eyeloop_add_fuzzer(camera_xml_scan_fuzzer SOURCES camera_xml_scan_fuzzer.cc
  ${src}/vision/camera_xml_scan.cc LIBRARIES eyeloop::core)
