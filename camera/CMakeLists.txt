# eyeloop::camera: a real image source on LCM (`eyeloop camera`): frames from a V4L2 device, a
# video file or image files (OpenCV's videoio and imgcodecs), published as the servo takes them
# from the simulator, with the camera's intrinsics.
add_library(eyeloop_camera
  camera_node.cc
  capture_source.cc
  image_files_source.cc
)
add_library(eyeloop::camera ALIAS eyeloop_camera)
set_target_properties(eyeloop_camera PROPERTIES EXPORT_NAME camera)
target_compile_features(eyeloop_camera PUBLIC cxx_std_17)
target_include_directories(eyeloop_camera PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_camera PUBLIC eyeloop::core eyeloop::messages eyeloop::vision
  PRIVATE opencv_core opencv_imgproc opencv_videoio)
install(TARGETS eyeloop_camera EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES camera_node.h frame_source.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/camera)
