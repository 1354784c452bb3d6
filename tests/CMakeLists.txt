# Unit tests mirror the source tree: calib/kronecker.cc -> tests/calib/kronecker_test.cc.
include(GoogleTest)

# Real data sets live outside the project (../shared/data); tests skip, saying why, without them.
set(EYELOOP_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder of the shared real data sets (handeye/...); tests that need it skip when it is absent")

add_library(eyeloop_test_utilities INTERFACE)
target_include_directories(eyeloop_test_utilities INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(eyeloop_test_utilities INTERFACE
  EYELOOP_SHARED_DATA_DIR="${EYELOOP_SHARED_DATA_DIR}"
  EYELOOP_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(eyeloop_test_utilities INTERFACE GTest::gtest GTest::gtest_main Eigen3::Eigen)

# eyeloop_add_test(<folder>/<name>_test LIBRARIES ...)
function(eyeloop_add_test path)
  cmake_parse_arguments(ARG "" "" "LIBRARIES" ${ARGN})
  string(REPLACE "/" "_" target ${path})
  add_executable(${target} ${path}.cc)
  target_link_libraries(${target} PRIVATE eyeloop_test_utilities ${ARG_LIBRARIES})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

eyeloop_add_test(calib/kronecker_test LIBRARIES eyeloop::calib)
eyeloop_add_test(calib/robust_mean_test LIBRARIES eyeloop::calib)
eyeloop_add_test(calib/station_io_test LIBRARIES eyeloop::calib visp_core)
eyeloop_add_test(calib/station_test LIBRARIES eyeloop::calib)

# eyeloop::vision: synthetic images rendered with libapriltag's tag36h11 (tests only;
# image_u8_destroy lives in libapriltag-utils, which apriltag.pc does not name).
find_package(PkgConfig REQUIRED)
pkg_check_modules(EYELOOP_APRILTAG REQUIRED IMPORTED_TARGET apriltag)
eyeloop_add_test(vision/camera_intrinsics_test LIBRARIES eyeloop::vision visp_core opencv_core opencv_calib3d)
eyeloop_add_test(vision/gray_image_test LIBRARIES eyeloop::vision opencv_core opencv_imgcodecs)
eyeloop_add_test(vision/apriltag_estimator_test LIBRARIES eyeloop::vision PkgConfig::EYELOOP_APRILTAG apriltag-utils)
eyeloop_add_test(vision/chessboard_estimator_test LIBRARIES eyeloop::vision PkgConfig::EYELOOP_APRILTAG apriltag-utils)
eyeloop_add_test(app/poses_command_test LIBRARIES eyeloop::vision visp_core opencv_core opencv_imgcodecs PkgConfig::EYELOOP_APRILTAG apriltag-utils)
add_dependencies(app_poses_command_test eyeloop)

# Hand-eye calibration methods and the station simulator they are tested with.
eyeloop_add_test(sim/station_simulator_test LIBRARIES eyeloop::sim)
eyeloop_add_test(sim/viper_arm_test LIBRARIES eyeloop::sim)
eyeloop_add_test(sim/tag_camera_test LIBRARIES eyeloop::sim eyeloop::vision)
eyeloop_add_test(sim/scene_camera_test LIBRARIES eyeloop::sim eyeloop::vision opencv_core opencv_features2d)
eyeloop_add_test(calib/refinement_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/pipeline_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/peer_methods_test LIBRARIES eyeloop::calib visp_core visp_vision)
eyeloop_add_test(calib/outliers_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/subset_estimates_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/observability_test LIBRARIES eyeloop::calib)
eyeloop_add_test(calib/real_data_test LIBRARIES eyeloop::calib)

# The executable's commands, run as a user would.
eyeloop_add_test(app/calibrate_command_test LIBRARIES eyeloop::calib visp_core nlohmann_json::nlohmann_json)
add_dependencies(app_calibrate_command_test eyeloop)
eyeloop_add_test(app/demo_command_test LIBRARIES nlohmann_json::nlohmann_json)
add_dependencies(app_demo_command_test eyeloop)

# LCM message types.
eyeloop_add_test(messages/messages_test LIBRARIES eyeloop::messages)

# The servo's interaction matrices and control law.
eyeloop_add_test(servo/interaction_matrix_test LIBRARIES eyeloop::servo visp_core visp_visual_features)
eyeloop_add_test(servo/twist_transform_test LIBRARIES eyeloop::servo visp_core)
eyeloop_add_test(servo/control_law_test LIBRARIES eyeloop::servo visp_core visp_visual_features visp_vs)

# The simulated robot node.
eyeloop_add_test(sim/command_gate_test LIBRARIES eyeloop::sim)
eyeloop_add_test(sim/sim_robot_test LIBRARIES eyeloop::sim)
eyeloop_add_test(sim/sim_robot_node_test LIBRARIES eyeloop::sim eyeloop::vision)

# The servo node, its tag tracking, missions, and the loop closed with the simulated robot.
eyeloop_add_test(servo/decay_fit_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/handeye_step_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/mission_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/pose_history_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/tag_tracker_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/servo_node_test LIBRARIES eyeloop::servo eyeloop::sim)
eyeloop_add_test(servo/excitation_test LIBRARIES eyeloop::servo)
eyeloop_add_test(servo/recalibration_test LIBRARIES eyeloop::servo eyeloop::sim)

# eyeloop simrobot and eyeloop servo as separate processes over udpm://, in real time: each test
# runs alone (RUN_SERIAL), so that other tests do not load the cores under its processes.
add_executable(app_multi_process_test app/multi_process_test.cc)
target_link_libraries(app_multi_process_test PRIVATE eyeloop_test_utilities eyeloop::sim
  eyeloop::servo eyeloop::calib eyeloop::messages nlohmann_json::nlohmann_json)
gtest_discover_tests(app_multi_process_test DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
add_dependencies(app_multi_process_test eyeloop)

# The online hand-eye updater.
eyeloop_add_test(calib/linear_system_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/keyframes_test LIBRARIES eyeloop::calib eyeloop::sim)
eyeloop_add_test(calib/online_handeye_test LIBRARIES eyeloop::calib eyeloop::sim nlohmann_json::nlohmann_json)
eyeloop_add_test(calib/station_window_test LIBRARIES eyeloop::calib eyeloop::sim)

# Calibration from an LCM log of a mission, the camera-to-robot time offset, the LCM recorder.
eyeloop_add_test(calib/time_offset_test LIBRARIES eyeloop::calib)
eyeloop_add_test(servo/log_stations_test LIBRARIES eyeloop::servo eyeloop::sim)
target_link_libraries(app_calibrate_command_test PRIVATE eyeloop::sim)
eyeloop_add_test(app/lcm_recorder_test LIBRARIES eyeloop::servo eyeloop::sim)
target_sources(app_lcm_recorder_test PRIVATE ${PROJECT_SOURCE_DIR}/app/lcm_recorder.cc)
target_include_directories(app_lcm_recorder_test PRIVATE ${PROJECT_SOURCE_DIR})

# Camera models of the second seed (Lingrand, RR-3682): projection/.
eyeloop_add_test(projection/camera_model_test LIBRARIES eyeloop::projection)
eyeloop_add_test(projection/fundamental_matrix_test LIBRARIES eyeloop::projection)
eyeloop_add_test(projection/homography_test LIBRARIES eyeloop::projection)
eyeloop_add_test(projection/homography_conditions_test LIBRARIES eyeloop::projection)
eyeloop_add_test(projection/disparity_test LIBRARIES eyeloop::projection)

# Autocalibration without a target: autocalib/.
# AUTOCALIB TESTS
eyeloop_add_test(autocalib/autocalibration_test LIBRARIES eyeloop::autocalib eyeloop::sim)
eyeloop_add_test(app/autocalibrate_command_test LIBRARIES nlohmann_json::nlohmann_json)
add_dependencies(app_autocalibrate_command_test eyeloop)
eyeloop_add_test(autocalib/two_view_motion_test LIBRARIES eyeloop::autocalib)
eyeloop_add_test(autocalib/triangulation_test LIBRARIES eyeloop::autocalib)
eyeloop_add_test(autocalib/bundle_adjustment_test LIBRARIES eyeloop::autocalib)
