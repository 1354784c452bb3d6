// The pose of a planar target from its detected points, with OpenCV's solvePnP; shared by the
// estimators of point targets (chessboard, circle grid).
#pragma once

#include "vision/camera_intrinsics.h"
#include "vision/target_observation.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace eyeloop::vision {

/// cMo from the target's model points (frame o, metres, on the plane z = 0) and the image points
/// detected for them (pixels, in the same order), by cv::solvePnP (SOLVEPNP_ITERATIVE:
/// Levenberg-Marquardt on the pixel reprojection error) with the camera matrix
/// [px 0 u0; 0 py v0; 0 0 1] and the lens's OpenCV distortion coefficients (ViSP's kud is
/// OpenCV's k1); an equidistant lens's points are undistorted first, since solvePnP has no
/// fisheye model. The reprojection RMS is measured in the lens's own model. The observation
/// carries both point lists.
///
/// Not detected (the reason names `target`, e.g. "chessboard") when the lists differ in size or
/// hold fewer than 4 points, solvePnP fails or throws, the pose puts a point behind the camera,
/// or the pose or its RMS is not finite.
TargetObservation EstimatePlanarTargetPose(const CameraIntrinsics& intrinsics,
                                           std::vector<Eigen::Vector3d> model_points_o,
                                           std::vector<Eigen::Vector2d> image_points_px,
                                           const std::string& target);

/// Points of a grid detected row by row (`cols` per row, cols * rows of them), reordered so that
/// x (along a row) and y (down the rows) are right-handed with z into the board, as the image's u
/// and v are seen from the printed face: the rows reversed when they are not. Precondition:
/// cols, rows >= 2 and points.size() == cols * rows.
std::vector<Eigen::Vector2d> RightHandedGridOrder(int cols, int rows,
                                                  std::vector<Eigen::Vector2d> points);

/// When the detector places each point on its own (a ChArUco corner interpolated from its
/// markers), one can be wrong by pixels while the others are right. Outlier rejection:
/// the points whose reprojection error exceeds both `min_outlier_px` and kOutlierMedianFactor
/// times the median error are left out (TargetObservation::rejected_points) and the pose solved
/// again from the others, once.
struct OutlierRejection {
  double min_outlier_px = 1.0;  ///< an error below this is never an outlier, pixels
  int min_points = 4;           ///< not detected when fewer points remain; >= 4
};
constexpr double kOutlierMedianFactor = 5.0;

/// EstimatePlanarTargetPose with outlier rejection.
TargetObservation EstimatePlanarTargetPose(const CameraIntrinsics& intrinsics,
                                           std::vector<Eigen::Vector3d> model_points_o,
                                           std::vector<Eigen::Vector2d> image_points_px,
                                           const std::string& target,
                                           const OutlierRejection& rejection);

}  // namespace eyeloop::vision
