# eyeloop::recording: LCM logs of missions. LcmRecorder writes every message of a running
# mission to an lcm::LogFile; ReadLogStations turns a log back into calibration stations (tag
# poses detected in its images, robot poses interpolated at the images' times), for
# `eyeloop calibrate --lcm-log`.
add_library(eyeloop_recording
  lcm_log_reader.cc
  lcm_recorder.cc
  log_stations.cc
)
add_library(eyeloop::recording ALIAS eyeloop_recording)
set_target_properties(eyeloop_recording PROPERTIES EXPORT_NAME recording)
target_compile_features(eyeloop_recording PUBLIC cxx_std_17)
target_include_directories(eyeloop_recording PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_recording PUBLIC eyeloop::calib eyeloop::core eyeloop::messages
  eyeloop::vision)
install(TARGETS eyeloop_recording EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/recording FILES_MATCHING PATTERN "*.h")
