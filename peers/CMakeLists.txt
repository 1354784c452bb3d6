# eyeloop::peers: the hand-eye methods users compare eyeloop with, called rather than
# rewritten: OpenCV's cv::calibrateHandEye (five methods) and ViSP's vpHandEyeCalibration.
add_library(eyeloop_peers
  peer_methods.cc
)
add_library(eyeloop::peers ALIAS eyeloop_peers)
set_target_properties(eyeloop_peers PROPERTIES EXPORT_NAME peers)
target_compile_features(eyeloop_peers PUBLIC cxx_std_17)
target_include_directories(eyeloop_peers PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_peers PUBLIC eyeloop::calib eyeloop::core
  PRIVATE visp_core visp_vision opencv_core opencv_calib3d)
install(TARGETS eyeloop_peers EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/peers FILES_MATCHING PATTERN "*.h")
