# libFuzzer targets: one file each, tests/fuzz/<name>_fuzzer.cc, with its seed corpus in
# tests/fuzz/corpus/<name>/. Built only with -DEYELOOP_FUZZ=ON and clang++; run one with
#   build-fuzz/bin/<name>_fuzzer -max_total_time=300 tests/fuzz/corpus/<name>
# (give a scratch folder first to keep what it finds out of the seed corpus).

# eyeloop_add_fuzzer(<name> SOURCES <file> LIBRARIES <libraries...>)
if(NOT COMMAND eyeloop_add_fuzzer)
  function(eyeloop_add_fuzzer name)
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES})
  endfunction()
endif()

# ---- file parsers and option formats (branch strict-input) ----
# Each is built from its reader's own sources on eyeloop::core (and ViSP's core where the reader
# calls it), not on the whole library the reader lives in: the same code, without waiting for
# (or instrumenting) the solvers it never reaches.
set(src ${PROJECT_SOURCE_DIR})
eyeloop_add_fuzzer(json_file_fuzzer SOURCES json_file_fuzzer.cc LIBRARIES eyeloop::core)
eyeloop_add_fuzzer(stations_csv_fuzzer SOURCES stations_csv_fuzzer.cc ${src}/io/stations_csv.cc
  ${src}/io/station_checks.cc LIBRARIES eyeloop::core)
eyeloop_add_fuzzer(visp_pose_yaml_fuzzer SOURCES visp_pose_yaml_fuzzer.cc
  ${src}/io/visp_pose_yaml.cc ${src}/io/station_checks.cc LIBRARIES eyeloop::core visp_core)
eyeloop_add_fuzzer(moveit_samples_fuzzer SOURCES moveit_samples_fuzzer.cc
  ${src}/io/moveit_samples.cc ${src}/io/station_checks.cc LIBRARIES eyeloop::core)
eyeloop_add_fuzzer(mission_fuzzer SOURCES mission_fuzzer.cc ${src}/servo/mission.cc
  LIBRARIES eyeloop::core)
eyeloop_add_fuzzer(handeye_file_fuzzer SOURCES handeye_file_fuzzer.cc ${src}/app/handeye_file.cc
  ${src}/io/visp_pose_yaml.cc ${src}/io/station_checks.cc LIBRARIES eyeloop::core visp_core)
eyeloop_add_fuzzer(intrinsics_option_fuzzer SOURCES intrinsics_option_fuzzer.cc
  ${src}/app/intrinsics_option.cc ${src}/app/option_parser.cc ${src}/vision/camera_intrinsics.cc
  ${src}/vision/camera_xml_scan.cc LIBRARIES eyeloop::core visp_core)
eyeloop_add_fuzzer(camera_xml_scan_fuzzer SOURCES camera_xml_scan_fuzzer.cc
  ${src}/vision/camera_xml_scan.cc LIBRARIES eyeloop::core)
# ---- end of the strict-input block ----
