# eyeloop::calib: the mathematics of hand-eye calibration. The linear method of Andreff et al.
# (RR-3507), observability, robust averaging, outlier rejection, maximum-likelihood refinement,
# the camera-to-robot time offset, and the online updater (the linear method's sums with
# forgetting, keyframes, a window of stations). Eigen and eyeloop::core only: files are io/'s,
# the peer methods peers/'s.
add_library(eyeloop_calib
  change_detector.cc
  keyframes.cc
  kronecker.cc
  linear_system.cc
  observability.cc
  online_handeye.cc
  outliers.cc
  pipeline.cc
  pose_history.cc
  pose_streams.cc
  refinement.cc
  rigidity.cc
  robust_mean.cc
  station.cc
  station_residuals.cc
  station_window.cc
  subset_estimates.cc
  time_offset.cc
)
add_library(eyeloop::calib ALIAS eyeloop_calib)
set_target_properties(eyeloop_calib PROPERTIES EXPORT_NAME calib)
target_compile_features(eyeloop_calib PUBLIC cxx_std_17)
target_include_directories(eyeloop_calib PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_calib PUBLIC eyeloop::core Eigen3::Eigen)
install(TARGETS eyeloop_calib EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/calib FILES_MATCHING PATTERN "*.h")
