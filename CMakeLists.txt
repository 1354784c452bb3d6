cmake_minimum_required(VERSION 3.18)
project(eyeloop VERSION 0.1.0 DESCRIPTION "Visual servoing with online hand-eye calibration"
        LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(EYELOOP_BUILD_BENCHMARKS "Build the Google Benchmark binaries in bench/" ON)

include(GNUInstallDirs)
include(CTest)

# Every dependency is a Debian bookworm package (see scripts/setup).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Only the ViSP modules eyeloop calls: core (poses), vision (vpHandEyeCalibration, vpPose),
# detection (AprilTag), io (image files), robot (the Viper 850 kinematic model of the simulated arm),
# gui (vpDisplayX, the servo's optional live display); visual_features and vs (vpFeaturePoint,
# vpServo) only in the tests that check eyeloop's servo against ViSP's.
find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_vision visp_detection visp_io visp_robot
  visp_gui visp_visual_features visp_vs)
# features2d: SIFT features for autocalibration without a target (autocalib/).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra)

add_subdirectory(calib)
add_subdirectory(projection)
add_subdirectory(messages)
add_subdirectory(servo)
add_subdirectory(sim)
add_subdirectory(vision)
add_subdirectory(autocalib)
add_subdirectory(app)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(EYELOOP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# An installed eyeloop is found with find_package(eyeloop).
include(CMakePackageConfigHelpers)
install(EXPORT eyeloopTargets NAMESPACE eyeloop:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eyeloop)
configure_package_config_file(cmake/eyeloopConfig.cmake.in
  ${PROJECT_BINARY_DIR}/eyeloopConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eyeloop)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/eyeloopConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/eyeloopConfig.cmake ${PROJECT_BINARY_DIR}/eyeloopConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eyeloop)
