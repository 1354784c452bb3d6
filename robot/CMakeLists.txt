# eyeloop::robot: the robot side of eyeloop's LCM protocol on ViSP's robots (`eyeloop robot`):
# ViSP's arms as the arm of the simulated robot's node (sim/arm.h), so that the node's command
# gate, watchdog, states and images are the ones `eyeloop simrobot` has.
add_library(eyeloop_robot
  flying_camera_arm.cc
  speed_limit.cc
  visp_arm.cc
)
add_library(eyeloop::robot ALIAS eyeloop_robot)
set_target_properties(eyeloop_robot PROPERTIES EXPORT_NAME robot)
target_compile_features(eyeloop_robot PUBLIC cxx_std_17)
target_include_directories(eyeloop_robot PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_robot PUBLIC eyeloop::sim eyeloop::core Eigen3::Eigen
  PRIVATE visp_core visp_robot)
install(TARGETS eyeloop_robot EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/robot FILES_MATCHING PATTERN "*.h")
