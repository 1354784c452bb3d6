# eyeloop::calib: hand-eye calibration (the seed's linear method, observability, robust
# averaging, outlier rejection, maximum-likelihood refinement, the peers' methods, station I/O,
# and the online updater: the linear method's sums with forgetting, keyframes, a saved state).
add_library(eyeloop_calib
  keyframes.cc
  kronecker.cc
  linear_system.cc
  observability.cc
  online_handeye.cc
  outliers.cc
  peer_methods.cc
  pipeline.cc
  refinement.cc
  robust_mean.cc
  station.cc
  station_io.cc
  station_window.cc
  subset_estimates.cc
  time_offset.cc
)
add_library(eyeloop::calib ALIAS eyeloop_calib)
set_target_properties(eyeloop_calib PROPERTIES EXPORT_NAME calib)
target_compile_features(eyeloop_calib PUBLIC cxx_std_17)
target_include_directories(eyeloop_calib PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_calib PUBLIC Eigen3::Eigen PRIVATE visp_core visp_vision opencv_core opencv_calib3d
  nlohmann_json::nlohmann_json)
install(TARGETS eyeloop_calib EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/calib FILES_MATCHING PATTERN "*.h")
