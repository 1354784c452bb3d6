# eyeloop::autocalib: hand-eye calibration without a target (Andreff et al., RR-3507, chapter 4):
# camera motions from images of an unknown scene, reconstructed up to one scale, then calib's
# scale-aware solver.
add_library(eyeloop_autocalib
  # AUTOCALIB SOURCES
  two_view_motion.cc
  triangulation.cc
  bundle_adjustment.cc
  features.cc
  sequence_reconstruction.cc
  motion_gate.cc
  posterior_variance.cc
  determination.cc
  autocalibration.cc
)
add_library(eyeloop::autocalib ALIAS eyeloop_autocalib)
set_target_properties(eyeloop_autocalib PROPERTIES EXPORT_NAME autocalib)
target_compile_features(eyeloop_autocalib PUBLIC cxx_std_17)
target_include_directories(eyeloop_autocalib PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_autocalib PUBLIC eyeloop::calib eyeloop::core eyeloop::vision Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc opencv_features2d opencv_calib3d)
install(TARGETS eyeloop_autocalib EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/autocalib FILES_MATCHING PATTERN "*.h")
