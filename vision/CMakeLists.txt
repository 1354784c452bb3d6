# eyeloop::vision: target poses from images (AprilTag 36h11 with ViSP's detector; chessboard,
# circle grid and ChArUco board with OpenCV and its contrib aruco module), for `eyeloop poses`.
add_library(eyeloop_vision
  apriltag_bundle_estimator.cc
  apriltag_estimator.cc
  apriltag_grid_estimator.cc
  aruco_dictionary.cc
  aruco_grid_estimator.cc
  camera_intrinsics.cc
  camera_xml_scan.cc
  charuco_estimator.cc
  chessboard_estimator.cc
  circle_grid_estimator.cc
  gray_image.cc
  intrinsics_agreement.cc
  intrinsics_file.cc
  lens_distortion.cc
  opencv_camera.cc
  planar_target_pose.cc
)
add_library(eyeloop::vision ALIAS eyeloop_vision)
set_target_properties(eyeloop_vision PROPERTIES EXPORT_NAME vision)
target_compile_features(eyeloop_vision PUBLIC cxx_std_17)
target_include_directories(eyeloop_vision PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
# The public headers use only Eigen, the standard library and eyeloop::core; ViSP and OpenCV stay
# behind the .cc files (opencv_camera.h, used by them alone, is not installed).
target_link_libraries(eyeloop_vision PUBLIC eyeloop::core Eigen3::Eigen
  PRIVATE visp_core visp_vision visp_detection opencv_core opencv_imgproc opencv_imgcodecs
          opencv_calib3d opencv_aruco)
install(TARGETS eyeloop_vision EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/vision FILES_MATCHING PATTERN "*.h"
  PATTERN "opencv_camera.h" EXCLUDE)
