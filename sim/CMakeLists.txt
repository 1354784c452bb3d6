# eyeloop::sim: simulated stations (and, with the servo, the simulated robot and camera) for the
# demo, the benchmarks and the tests.
add_library(eyeloop_sim
  command_gate.cc
  in_process_loop.cc
  printed_target.cc
  scene_camera.cc
  scene_stations.cc
  feature_simulator.cc
  sim_robot.cc
  sim_robot_node.cc
  station_simulator.cc
  target_camera.cc
  viper_arm.cc
)
add_library(eyeloop::sim ALIAS eyeloop_sim)
set_target_properties(eyeloop_sim PROPERTIES EXPORT_NAME sim)
target_compile_features(eyeloop_sim PUBLIC cxx_std_17)
target_include_directories(eyeloop_sim PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
# TargetCamera's header returns a vision::GrayImage; the printed targets' tags are libapriltag's
# tag36h11 and their markers OpenCV's aruco dictionaries.
# apriltag.pc names only -lapriltag (no flags), and image_u8_destroy lives in libapriltag-utils,
# which it does not name: link both by name, so that the exported (static) eyeloop::sim needs no
# imported target that eyeloopConfig.cmake does not define.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EYELOOP_SIM_APRILTAG REQUIRED apriltag)
# The simulated robot node's headers use the LCM message types (and lcm-cpp.hpp).
target_link_libraries(eyeloop_sim PUBLIC eyeloop::calib eyeloop::core eyeloop::messages eyeloop::vision
  Eigen3::Eigen
  PRIVATE visp_core visp_robot apriltag apriltag-utils opencv_core opencv_aruco Threads::Threads)
install(TARGETS eyeloop_sim EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/sim FILES_MATCHING PATTERN "*.h")
