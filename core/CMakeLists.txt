# eyeloop::core: the base every other library stands on. The error types, rotations and poses
# (checks, quaternions, their JSON form), numbers as text, atomic file writes, units, and the
# guard that keeps third-party printing off standard output. Eigen and nlohmann_json only.
add_library(eyeloop_core
  file_io.cc
  internal_error.cc
  json_file.cc
  text.cc
  pose.cc
  pose_json.cc
  stdout_capture.cc
)
add_library(eyeloop::core ALIAS eyeloop_core)
set_target_properties(eyeloop_core PROPERTIES EXPORT_NAME core)
target_compile_features(eyeloop_core PUBLIC cxx_std_17)
target_include_directories(eyeloop_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
install(TARGETS eyeloop_core EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/core FILES_MATCHING PATTERN "*.h")
