// The point-target estimators (vision/chessboard_estimator.h, circle_grid_estimator.h,
// charuco_estimator.h, aruco_grid_estimator.h) on small images: OpenCV's detectors behind them must
// never crash, hang or escape with anything but InputError, whatever the pixels and the board's
// dimensions. Input (fuzz/fuzz_image.h): the image, its setting byte choosing the target, its
// dimensions and the lens.
#include "vision/aruco_grid_estimator.h"
#include "vision/charuco_estimator.h"
#include "vision/chessboard_estimator.h"
#include "vision/circle_grid_estimator.h"

#include "core/input_error.h"
#include "fuzz/fuzz_image.h"

#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size <= eyeloop::fuzz::kImageHeaderBytes) return 0;
  const eyeloop::vision::GrayImage image = eyeloop::fuzz::FuzzImage(data, size);
  const std::uint8_t setting = eyeloop::fuzz::FuzzImageSetting(data);
  const int cols = 2 + (setting / 4) % 4;   // 2..5
  const int rows = 2 + (setting / 16) % 3;  // 2..4
  eyeloop::vision::CameraIntrinsics intrinsics;
  intrinsics.px = intrinsics.py = 60.0;
  intrinsics.u0 = image.width / 2.0;
  intrinsics.v0 = image.height / 2.0;
  if ((setting / 48) % 2 == 1) {
    intrinsics.distortion = eyeloop::vision::VispDistortion(-0.2, 0.0);
  }
  try {
    switch (setting % 4) {
      case 0:
        (void)eyeloop::vision::EstimateChessboardPose(image, intrinsics, {cols, rows, 0.01});
        break;
      case 1:
        (void)eyeloop::vision::EstimateCircleGridPose(image, intrinsics, {cols, rows, 0.01});
        break;
      case 2: {
        eyeloop::vision::ArucoGridOptions options;
        options.markers_x = cols;
        options.markers_y = rows;
        options.marker_m = 0.01;
        options.separation_m = 0.002;
        options.dictionary = (setting / 96) % 2 == 0 ? "4X4_50" : "APRILTAG_36h11";
        options.min_markers = 1;
        (void)eyeloop::vision::EstimateArucoGridPose(image, intrinsics, options);
        break;
      }
      default: {
        eyeloop::vision::CharucoOptions options;
        options.squares_x = cols + 1;
        options.squares_y = rows + 1;
        options.square_m = 0.01;
        options.marker_m = 0.007;
        options.dictionary = (setting / 96) % 2 == 0 ? "4X4_50" : "APRILTAG_36h11";
        options.legacy_layout = (setting / 192) % 2 == 1;
        options.min_corners = 4;
        (void)eyeloop::vision::EstimateCharucoPose(image, intrinsics, options);
        break;
      }
    }
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
