// Triangulation of one scene point from two or more calibrated views.
//
// Frames: w is the world frame of the reconstruction (in target-free calibration, the frame in
// which the sequence reconstruction places its cameras and points; it is known only up to one
// scale), c_i the frame of view i. cMw_i is the pose of w in c_i (ViSP aMb convention: it maps
// w-coordinates to c_i-coordinates, c_p = cMw * w_p).
//
// Observations are undistorted normalized image coordinates (x, y) = (X / Z, Y / Z) of the point
// (X, Y, Z) in the camera frame: pixel coordinates with the intrinsics and the distortion removed
// (unitless). Multiply by a focal length in pixels to read them as pixels.
//
// Method: the linear (DLT) solution of the stacked equations x * P3 - P1 = 0, y * P3 - P2 = 0
// (P = [R | t] of each view), computed in a frame centred and scaled on the camera centres, then
// Gauss-Newton on the reprojection error sum_i |pi(cMw_i * w_p) - (x_i, y_i)|^2.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace eyeloop::autocalib {

/// What the caller may do with a triangulated point; the first failing check wins, in this order.
enum class TriangulationStatus {
  kOk,            ///< well conditioned: use it
  kDegenerate,    ///< no finite point (parallel rays, point at infinity) or non-finite result
  kBehindCamera,  ///< the point is not in front of every camera (depth <= 0 in some view)
  kLowParallax,   ///< the largest parallax is below TriangulationOptions::min_parallax_rad
  kLargeError,    ///< the RMS reprojection error is above TriangulationOptions::max_rms_error
};

struct TriangulationOptions {
  /// Gauss-Newton iterations after the linear solution (at most; it stops when a step no
  /// longer lowers the error). 0 keeps the DLT point.
  int max_iterations = 10;
  /// Below this largest parallax angle (rad) the depth is ill conditioned: kLowParallax.
  /// Default 1.5 degrees.
  double min_parallax_rad = 1.5 * 3.14159265358979323846 / 180.0;
  /// Above this RMS reprojection error (normalized units, per image coordinate) the
  /// observations disagree: kLargeError. Default 0.005, i.e. 3 px at a 600 px focal length.
  double max_rms_error = 0.005;
};

/// A triangulated point and the figures to judge it by. Every field is filled whatever the
/// status (w_p is the best estimate found, zero when kDegenerate from the linear step).
struct TriangulatedPoint {
  TriangulationStatus status = TriangulationStatus::kDegenerate;
  std::string message;  ///< empty when kOk, otherwise says which check failed and by how much
  Eigen::Vector3d w_p = Eigen::Vector3d::Zero();  ///< the point in the world frame w
  bool in_front_of_all_cameras = false;           ///< depth > 0 in every view
  /// The largest angle (rad, in [0, pi]) between two observation rays, the measured bearings
  /// R_i^T (x_i, y_i, 1) rotated into w; independent of the estimated point.
  double max_parallax_rad = 0.0;
  /// sqrt(sum_i |pi(cMw_i * w_p) - (x_i, y_i)|^2 / (2 n)), normalized units per coordinate.
  double rms_reprojection_error = 0.0;
  int iterations = 0;  ///< Gauss-Newton steps taken

  bool IsUsable() const { return status == TriangulationStatus::kOk; }
};

/// Triangulates one point seen in n >= 2 views: cMw[i] is view i's pose (see the file comment)
/// and observations[i] the point's undistorted normalized coordinates (x, y) in view i.
/// @throws eyeloop::InputError when the sizes differ, n < 2, or an entry is not finite.
TriangulatedPoint TriangulatePoint(const std::vector<Eigen::Isometry3d>& cMw,
                                   const std::vector<Eigen::Vector2d>& observations,
                                   const TriangulationOptions& options = {});

/// The largest angle (rad) between the world-frame observation rays R_i^T (x_i, y_i, 1), as
/// TriangulatedPoint::max_parallax_rad; 0 for fewer than 2 views.
/// @throws eyeloop::InputError when the sizes differ.
double MaxParallaxAngle(const std::vector<Eigen::Isometry3d>& cMw,
                        const std::vector<Eigen::Vector2d>& observations);

}  // namespace eyeloop::autocalib
