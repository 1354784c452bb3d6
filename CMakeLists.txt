cmake_minimum_required(VERSION 3.18)
project(eyeloop VERSION 0.1.0 DESCRIPTION "Visual servoing with online hand-eye calibration"
        LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(EYELOOP_BUILD_BENCHMARKS "Build the Google Benchmark binaries in bench/" ON)
# Checked builds, clang++ only (cmake/sanitizers.cmake): scripts/sanitize and scripts/fuzz.
option(EYELOOP_SANITIZE "Compile everything with -fsanitize=address,undefined" OFF)
option(EYELOOP_FUZZ "Build only the libFuzzer targets of tests/fuzz and what they link" OFF)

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
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d videoio)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra)
include(cmake/sanitizers.cmake)

# The libraries, each on the ones above it (README, "Layout"):
add_subdirectory(core)        # errors, rotations and poses, numbers as text, files, units
add_subdirectory(calib)       # the mathematics of hand-eye calibration, online updater
add_subdirectory(projection)  # camera models of Lingrand (RR-3682)
add_subdirectory(io)          # file formats: station CSV, ViSP YAML, MoveIt JSON, updater state
add_subdirectory(peers)       # OpenCV's and ViSP's hand-eye methods, for comparison
add_subdirectory(vision)      # target poses from images, camera intrinsics
add_subdirectory(messages)    # LCM types, channels, message conversions
add_subdirectory(camera)      # a real camera's frames on LCM: V4L2, video files, image files
add_subdirectory(recording)   # LCM logs of missions, and stations from them
add_subdirectory(servo)       # the task-function servo and its node
add_subdirectory(autocalib)   # calibration without a target
add_subdirectory(sim)         # the simulated stations, arm, camera and scene
add_subdirectory(robot)       # the robot side of the protocol on ViSP's robots
add_subdirectory(app)         # the eyeloop executable's commands, and its main
add_subdirectory(examples)    # a robot bridge for a third party, against a stub robot

if(EYELOOP_FUZZ)
  # `all` is the fuzzers and the libraries they link, nothing else.
  foreach(folder core calib projection io peers vision messages camera recording servo autocalib sim robot app
                 examples)
    set_property(DIRECTORY ${folder} PROPERTY EXCLUDE_FROM_ALL ON)
  endforeach()
  add_subdirectory(tests/fuzz)
elseif(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(EYELOOP_BUILD_BENCHMARKS AND NOT EYELOOP_FUZZ)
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
