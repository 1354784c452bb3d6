# eyeloop::io: the files eyeloop reads and writes, one file per format: the interchange station
# CSV and robot-pose CSV, ViSP's pose YAML files and folders, MoveIt's pose samples, and the
# online hand-eye updater's saved state, and what `poses` saw beside its pose files. ViSP reads
# its own pose files (vpPoseVector::loadYAML).
add_library(eyeloop_io
  easy_handeye_yaml.cc
  handeye_export.cc
  moveit_samples.cc
  online_handeye_plausibility.cc
  online_handeye_state.cc
  pose_file_pattern.cc
  pose_stream_csv.cc
  station_checks.cc
  stations_csv.cc
  target_detections.cc
  visp_pose_yaml.cc
)
add_library(eyeloop::io ALIAS eyeloop_io)
set_target_properties(eyeloop_io PROPERTIES EXPORT_NAME io)
target_compile_features(eyeloop_io PUBLIC cxx_std_17)
target_include_directories(eyeloop_io PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_io PUBLIC eyeloop::calib eyeloop::core PRIVATE visp_core)
install(TARGETS eyeloop_io EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/io FILES_MATCHING PATTERN "*.h")
