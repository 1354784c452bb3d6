# Unit tests mirror the source tree: calib/kronecker.cc -> tests/calib/kronecker_test.cc.
include(GoogleTest)

# Real data sets live outside the project (../shared/data); tests skip, saying why, without them.
set(EYELOOP_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder of the shared real data sets (handeye/...); tests that need it skip when it is absent")

add_library(eyeloop_test_utilities INTERFACE)
target_include_directories(eyeloop_test_utilities INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# Debian's visp-images-data: real images with ground truth (AprilTag benchmark, calibration grids).
set(EYELOOP_VISP_IMAGES_DIR "/usr/share/visp-images-data/ViSP-images" CACHE PATH
  "Folder of ViSP's image data set (Debian's visp-images-data); tests that need it skip without it")
target_compile_definitions(eyeloop_test_utilities INTERFACE
  EYELOOP_SHARED_DATA_DIR="${EYELOOP_SHARED_DATA_DIR}"
  EYELOOP_VISP_IMAGES_DIR="${EYELOOP_VISP_IMAGES_DIR}"
  EYELOOP_BINARY_DIR="${PROJECT_BINARY_DIR}"
  EYELOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(eyeloop_test_utilities INTERFACE GTest::gtest GTest::gtest_main Eigen3::Eigen)

# eyeloop_add_test(<folder>/<name>_test [LABEL unit|integration|slow] LIBRARIES ...)
# One label per test: `unit` (the default) for tests of a library's functions, quick enough for
# the edit-test loop (`ctest -L unit -j2`, well under a minute); `integration` for tests that run
# the executable, an LCM node, a log or a whole pipeline end to end; `slow` for the integration
# tests whose cases take tens of seconds (simulated missions; `ctest -LE slow` skips them).
# Timeouts are per test case: 60 s for a unit test, 300 s otherwise. The target
# eyeloop_unit_tests builds the unit tests alone (scripts/sanitize).
add_custom_target(eyeloop_unit_tests)
function(eyeloop_add_test path)
  cmake_parse_arguments(ARG "" "LABEL" "LIBRARIES" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  if(ARG_LABEL STREQUAL "unit")
    set(timeout 60)
  else()
    set(timeout 300)
  endif()
  string(REPLACE "/" "_" target ${path})
  add_executable(${target} ${path}.cc)
  target_link_libraries(${target} PRIVATE eyeloop_test_utilities ${ARG_LIBRARIES})
  if(ARG_LABEL STREQUAL "unit")
    add_dependencies(eyeloop_unit_tests ${target})
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${timeout} LABELS ${ARG_LABEL})
endfunction()

eyeloop_add_test(calib/kronecker_test LIBRARIES eyeloop::calib)
eyeloop_add_test(calib/robust_mean_test LIBRARIES eyeloop::calib)
# The README's Layout table against the CMake link lines.
add_test(NAME ReadmeLayoutMatchesTheLinkLines
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_layout_test.cmake)
set_tests_properties(ReadmeLayoutMatchesTheLinkLines PROPERTIES LABELS unit TIMEOUT 60)

eyeloop_add_test(core/pose_test LIBRARIES eyeloop::core)
eyeloop_add_test(core/stdout_capture_test LIBRARIES eyeloop::core)
eyeloop_add_test(core/text_test LIBRARIES eyeloop::core)
eyeloop_add_test(core/json_file_test LIBRARIES eyeloop::core)
eyeloop_add_test(core/file_io_test LIBRARIES eyeloop::core)
eyeloop_add_test(io/stations_csv_test LIBRARIES eyeloop::io visp_core)
eyeloop_add_test(io/visp_pose_yaml_test LIBRARIES eyeloop::io visp_core)
eyeloop_add_test(io/moveit_samples_test LIBRARIES eyeloop::io visp_core)
eyeloop_add_test(io/target_detections_test LIBRARIES eyeloop::io)
eyeloop_add_test(io/handeye_export_test LIBRARIES eyeloop::io opencv_core)
eyeloop_add_test(io/easy_handeye_yaml_test LIBRARIES eyeloop::io)
eyeloop_add_test(io/pose_stream_csv_test LIBRARIES eyeloop::io)
eyeloop_add_test(io/online_handeye_plausibility_test LIBRARIES eyeloop::io eyeloop::sim)
eyeloop_add_test(io/online_handeye_state_test LIBRARIES eyeloop::io)
eyeloop_add_test(calib/station_test LIBRARIES eyeloop::calib)

# eyeloop::vision: synthetic images of the targets as eyeloop::sim prints them
# (sim/printed_target.h).
eyeloop_add_test(vision/intrinsics_agreement_test LIBRARIES eyeloop::vision)
eyeloop_add_test(vision/camera_intrinsics_test LIBRARIES eyeloop::vision visp_core opencv_core opencv_calib3d)
eyeloop_add_test(vision/lens_distortion_test LIBRARIES eyeloop::vision visp_core opencv_core opencv_calib3d)
eyeloop_add_test(vision/intrinsics_file_test LIBRARIES eyeloop::vision opencv_core)
eyeloop_add_test(vision/gray_image_test LIBRARIES eyeloop::vision opencv_core opencv_imgcodecs)
eyeloop_add_test(vision/apriltag_estimator_test LIBRARIES eyeloop::sim eyeloop::vision)
eyeloop_add_test(vision/apriltag_real_images_test LIBRARIES eyeloop::vision)
eyeloop_add_test(vision/apriltag_preconditions_test LIBRARIES eyeloop::sim eyeloop::vision)
eyeloop_add_test(vision/chessboard_estimator_test LIBRARIES eyeloop::sim eyeloop::vision opencv_core opencv_calib3d)
eyeloop_add_test(vision/circle_grid_estimator_test LIBRARIES eyeloop::sim eyeloop::vision opencv_core opencv_calib3d)
eyeloop_add_test(vision/charuco_estimator_test LIBRARIES eyeloop::sim eyeloop::vision)
eyeloop_add_test(vision/planar_target_pose_test LIBRARIES eyeloop::vision)
eyeloop_add_test(vision/aruco_grid_estimator_test LIBRARIES eyeloop::sim eyeloop::vision)
eyeloop_add_test(vision/apriltag_grid_estimator_test LIBRARIES eyeloop::sim eyeloop::vision)
eyeloop_add_test(vision/apriltag_bundle_estimator_test LIBRARIES eyeloop::sim eyeloop::vision)
eyeloop_add_test(app/poses_command_test LABEL integration LIBRARIES eyeloop::sim eyeloop::vision visp_core opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
add_dependencies(app_poses_command_test eyeloop)

# Hand-eye calibration methods and the station simulator they are tested with.
eyeloop_add_test(sim/station_simulator_test LIBRARIES eyeloop::sim)
eyeloop_add_test(sim/viper_arm_test LIBRARIES eyeloop::sim)
eyeloop_add_test(sim/target_camera_test LIBRARIES eyeloop::sim eyeloop::vision)
eyeloop_add_test(sim/target_camera_boards_test LIBRARIES eyeloop::sim eyeloop::vision)
eyeloop_add_test(sim/scene_camera_test LIBRARIES eyeloop::sim eyeloop::vision opencv_core opencv_features2d)
eyeloop_add_test(sim/scene_stations_test LIBRARIES eyeloop::sim)
eyeloop_add_test(sim/feature_simulator_test LIBRARIES eyeloop::sim)
eyeloop_add_test(calib/refinement_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/pipeline_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/station_residuals_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/rigidity_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(peers/peer_methods_test LIBRARIES eyeloop::peers visp_core visp_vision)
eyeloop_add_test(calib/outliers_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/subset_estimates_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/observability_test LIBRARIES eyeloop::calib)
eyeloop_add_test(calib/real_data_test LIBRARIES eyeloop::calib eyeloop::io)

# The executable's commands, run as a user would.
eyeloop_add_test(app/calibrate_command_test LABEL integration LIBRARIES eyeloop::calib eyeloop::io visp_core nlohmann_json::nlohmann_json)
add_dependencies(app_calibrate_command_test eyeloop)
eyeloop_add_test(app/demo_command_test LABEL slow LIBRARIES nlohmann_json::nlohmann_json)
add_dependencies(app_demo_command_test eyeloop)
# The commands' logic, called directly.
eyeloop_add_test(app/main_test LABEL integration)
eyeloop_add_test(app/camera_command_test LABEL integration LIBRARIES eyeloop::messages eyeloop::recording eyeloop::sim eyeloop::vision nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_videoio)
add_dependencies(app_main_test eyeloop)
eyeloop_add_test(app/calibrate_time_offset_test LIBRARIES eyeloop::app)
eyeloop_add_test(app/mission_demo_test LIBRARIES eyeloop::app)
eyeloop_add_test(app/image_order_test LIBRARIES eyeloop::app)
eyeloop_add_test(app/servo_report_test LIBRARIES eyeloop::app)
eyeloop_add_test(app/drop_log_test LIBRARIES eyeloop::app)
eyeloop_add_test(app/lcm_connection_test LIBRARIES eyeloop::app)
eyeloop_add_test(app/handeye_file_test LIBRARIES eyeloop::app nlohmann_json::nlohmann_json)
eyeloop_add_test(app/calibrate_streams_test LIBRARIES eyeloop::app eyeloop::calib)
eyeloop_add_test(app/estimate_advice_test LIBRARIES eyeloop::app)
eyeloop_add_test(app/progress_line_test LIBRARIES eyeloop::app)
eyeloop_add_test(app/option_parser_test LIBRARIES eyeloop::app)
eyeloop_add_test(app/target_option_test LIBRARIES eyeloop::app)
eyeloop_add_test(app/option_groups_test LIBRARIES eyeloop::app)

# LCM message types.
eyeloop_add_test(messages/messages_test LIBRARIES eyeloop::messages)
eyeloop_add_test(messages/camera_info_message_test LIBRARIES eyeloop::messages)
eyeloop_add_test(camera/camera_node_test LIBRARIES eyeloop::camera)
eyeloop_add_test(messages/image_message_test LIBRARIES eyeloop::messages)
eyeloop_add_test(messages/validated_decode_test LIBRARIES eyeloop::messages)
eyeloop_add_test(messages/lcm_wait_test LIBRARIES eyeloop::messages)
# The Java types for lcm-spy (messages/CMakeLists.txt) decode a log of every type that eyeloop's
# C++ encoders wrote (the LCM fuzzers' seed generator), when the build has them.
if(TARGET eyeloop_lcm_java)
  find_package(Java COMPONENTS Development Runtime REQUIRED)
  include(UseJava)
  add_executable(messages_lcm_sample_log fuzz/lcm/make_corpus.cc)
  target_link_libraries(messages_lcm_sample_log PRIVATE eyeloop::messages)
  get_target_property(java_types_jar eyeloop_lcm_java JAR_FILE)
  add_jar(messages_java_types_check SOURCES messages/DecodeLogWithJavaTypes.java
    INCLUDE_JARS ${java_types_jar} ${LCM_JAR})
  add_dependencies(messages_java_types_check eyeloop_lcm_java)
  get_target_property(java_check_jar messages_java_types_check JAR_FILE)
  set(samples ${CMAKE_CURRENT_BINARY_DIR}/lcm_samples)
  add_test(NAME JavaTypesDecodeEveryMessageTheCppEncodersWrite
    COMMAND sh -c "mkdir -p '${samples}/lcm_message_fuzzer' '${samples}/lcm_log_fuzzer' && \
'$<TARGET_FILE:messages_lcm_sample_log>' '${samples}' && \
'${Java_JAVA_EXECUTABLE}' -cp '${LCM_JAR}:${java_types_jar}:${java_check_jar}' \
DecodeLogWithJavaTypes '${samples}/lcm_log_fuzzer/mission.lcmlog'")
  set_tests_properties(JavaTypesDecodeEveryMessageTheCppEncodersWrite PROPERTIES LABELS unit
    TIMEOUT 60)
  add_dependencies(eyeloop_unit_tests messages_lcm_sample_log messages_java_types_check)
endif()
eyeloop_add_test(messages/session_lock_test LIBRARIES eyeloop::messages)

# The servo's interaction matrices and control law.
eyeloop_add_test(servo/interaction_matrix_test LIBRARIES eyeloop::servo visp_core visp_visual_features)
eyeloop_add_test(servo/twist_transform_test LIBRARIES eyeloop::servo visp_core)
eyeloop_add_test(servo/control_law_test LIBRARIES eyeloop::servo visp_core visp_visual_features visp_vs)

# The simulated robot node.
eyeloop_add_test(sim/command_gate_test LIBRARIES eyeloop::sim)
eyeloop_add_test(robot/visp_arm_test LABEL integration LIBRARIES eyeloop::robot eyeloop::sim)
eyeloop_add_test(robot/flying_camera_arm_test LIBRARIES eyeloop::robot eyeloop::sim)
eyeloop_add_test(sim/sim_robot_test LIBRARIES eyeloop::sim)
eyeloop_add_test(sim/sim_robot_node_test LABEL integration LIBRARIES eyeloop::sim eyeloop::vision)

# The servo node, its tag tracking, missions, and the loop closed with the simulated robot.
eyeloop_add_test(servo/decay_fit_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/handeye_step_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/mission_test LIBRARIES eyeloop::servo)
eyeloop_add_test(calib/pose_history_test LIBRARIES eyeloop::calib)
eyeloop_add_test(servo/tag_tracker_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/point_subset_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/servo_loop_test LIBRARIES eyeloop::servo eyeloop::sim)
eyeloop_add_test(servo/servo_node_test LABEL slow LIBRARIES eyeloop::servo eyeloop::sim)
eyeloop_add_test(servo/servo_node_messages_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/excitation_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/recalibration_test LABEL slow LIBRARIES eyeloop::servo eyeloop::sim)

# eyeloop simrobot and eyeloop servo as separate processes over udpm://, in real time: each test
# runs alone (RUN_SERIAL), so that other tests do not load the cores under its processes.
add_executable(app_multi_process_test app/multi_process_test.cc)
target_link_libraries(app_multi_process_test PRIVATE eyeloop_test_utilities eyeloop::sim
  eyeloop::servo eyeloop::calib eyeloop::io eyeloop::messages nlohmann_json::nlohmann_json)
gtest_discover_tests(app_multi_process_test DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS slow)
add_dependencies(app_multi_process_test eyeloop)
# SIGINT and SIGTERM to each long-running command, in a private network namespace.
add_executable(app_stop_signal_test app/stop_signal_test.cc)
target_link_libraries(app_stop_signal_test PRIVATE eyeloop_test_utilities eyeloop::sim
  eyeloop::core nlohmann_json::nlohmann_json)
gtest_discover_tests(app_stop_signal_test DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS slow)
add_dependencies(app_stop_signal_test eyeloop)

# The online hand-eye updater.
eyeloop_add_test(calib/linear_system_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/keyframes_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/online_handeye_test LIBRARIES eyeloop::calib eyeloop::io eyeloop::sim nlohmann_json::nlohmann_json)
eyeloop_add_test(calib/change_detector_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/station_window_test LIBRARIES eyeloop::calib eyeloop::sim)

# Calibration from an LCM log of a mission, the camera-to-robot time offset, the LCM recorder.
eyeloop_add_test(calib/time_offset_test LIBRARIES eyeloop::calib)
eyeloop_add_test(recording/log_stations_test LABEL integration LIBRARIES eyeloop::recording eyeloop::sim)
target_link_libraries(app_calibrate_command_test PRIVATE eyeloop::io eyeloop::sim)
eyeloop_add_test(recording/lcm_recorder_test LABEL integration LIBRARIES eyeloop::recording eyeloop::sim)
eyeloop_add_test(recording/lcm_log_reader_test LIBRARIES eyeloop::recording)

# Camera models of Lingrand (RR-3682): projection/.
eyeloop_add_test(projection/camera_model_test LIBRARIES eyeloop::projection)
eyeloop_add_test(projection/fundamental_matrix_test LIBRARIES eyeloop::projection)
eyeloop_add_test(projection/homography_test LIBRARIES eyeloop::projection)
eyeloop_add_test(projection/homography_conditions_test LIBRARIES eyeloop::projection)
eyeloop_add_test(projection/disparity_test LIBRARIES eyeloop::projection)

# Autocalibration without a target: autocalib/.
# AUTOCALIB TESTS
eyeloop_add_test(autocalib/autocalibration_test LABEL integration LIBRARIES eyeloop::autocalib eyeloop::sim)
eyeloop_add_test(app/autocalibrate_command_test LABEL slow LIBRARIES nlohmann_json::nlohmann_json)
add_dependencies(app_autocalibrate_command_test eyeloop)
eyeloop_add_test(autocalib/two_view_motion_test LIBRARIES eyeloop::autocalib)
eyeloop_add_test(autocalib/triangulation_test LIBRARIES eyeloop::autocalib)
eyeloop_add_test(autocalib/bundle_adjustment_test LIBRARIES eyeloop::autocalib)
eyeloop_add_test(autocalib/motion_gate_test LIBRARIES eyeloop::autocalib)
eyeloop_add_test(autocalib/posterior_variance_test LIBRARIES eyeloop::autocalib)
eyeloop_add_test(autocalib/determination_test LIBRARIES eyeloop::autocalib)

