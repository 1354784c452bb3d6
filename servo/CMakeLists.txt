# eyeloop::servo: the task-function servo (interaction matrices, control law), its transport-free
# loop (servo_loop.h) and the loop's LCM node.
add_library(eyeloop_servo
  control_law.cc
  decay_fit.cc
  excitation.cc
  handeye_step.cc
  interaction_matrix.cc
  mission.cc
  point_subset.cc
  servo_loop.cc
  servo_node.cc
  tag_tracker.cc
  twist_transform.cc
  visual_servo.cc
)
add_library(eyeloop::servo ALIAS eyeloop_servo)
set_target_properties(eyeloop_servo PROPERTIES EXPORT_NAME servo)
target_compile_features(eyeloop_servo PUBLIC cxx_std_17)
target_include_directories(eyeloop_servo PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_servo PUBLIC eyeloop::calib eyeloop::core eyeloop::io eyeloop::messages eyeloop::vision
  Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
install(TARGETS eyeloop_servo EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/servo FILES_MATCHING PATTERN "*.h")
