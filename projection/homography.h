// A homography fitted to point correspondences by the normalised direct linear transform, to
// test whether a homography relates two images (Lingrand, RR-3682, section 6).
//
// Frames and units: points1[i] and points2[i] are the pixels (u, v) of one scene point in
// images 1 and 2; the fitted H maps image 1 to image 2: lambda (u2, v2, 1)^T = H (u1, v1, 1)^T.
#pragma once

#include "core/input_error.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace eyeloop::projection {

/// The fitted homography and how well it explains the correspondences.
struct HomographyFit {
  /// Image 1 to image 2 (pixels), scaled to unit Frobenius norm; zero when not `determined`.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  /// Root mean square and maximum over the points of |m2 - H(m1)| (pixels), the transfer error
  /// in image 2. Infinite when a point is mapped to infinity.
  double rms_transfer_error = 0.0;
  double max_transfer_error = 0.0;
  /// False when the correspondences do not determine H (e.g. all points of image 1 on a line):
  /// the two smallest singular values of the normalised DLT system are both below 1e-10 times
  /// the largest. `message` says why.
  bool determined = false;
  std::string message;
};

/// The normalised DLT (Hartley): each image's points are translated to their centroid and
/// scaled to a mean distance of sqrt(2), H is the right singular vector of the stacked 2n x 9
/// system for the smallest singular value, then denormalised. The algebraic least-squares
/// solution: exact (transfer error at rounding level) when a homography relates the points.
/// @throws InputError if the two lists differ in size, hold fewer than 4 points, or a
///         coordinate is not finite.
HomographyFit FitHomography(const std::vector<Eigen::Vector2d>& points1,
                            const std::vector<Eigen::Vector2d>& points2);

/// |m2 - H(m1)| for each correspondence (pixels), +inf where H maps m1 to infinity.
/// @throws InputError if the two lists differ in size.
std::vector<double> TransferErrors(const Eigen::Matrix3d& H,
                                   const std::vector<Eigen::Vector2d>& points1,
                                   const std::vector<Eigen::Vector2d>& points2);

}  // namespace eyeloop::projection
