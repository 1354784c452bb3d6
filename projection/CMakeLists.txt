# eyeloop::projection: the camera models of Lingrand (RR-3682): perspective,
# para-perspective, ortho-perspective and orthographic projection with the combined model of
# eq. 6, the fundamental matrix of any of them (section 5.2), the homography conditions of
# section 6 and the vector disparity of section 4. Eigen only.
add_library(eyeloop_projection
  camera_model.cc
  disparity.cc
  fundamental_matrix.cc
  homography.cc
  homography_conditions.cc
)
add_library(eyeloop::projection ALIAS eyeloop_projection)
set_target_properties(eyeloop_projection PROPERTIES EXPORT_NAME projection)
target_compile_features(eyeloop_projection PUBLIC cxx_std_17)
target_include_directories(eyeloop_projection PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_projection PUBLIC eyeloop::core Eigen3::Eigen)
install(TARGETS eyeloop_projection EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/projection FILES_MATCHING PATTERN "*.h")
