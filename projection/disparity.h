// The vector disparity between two images (Lingrand, RR-3682, section 4): du = u2 - u1,
// dv = v2 - v1, the retinal motion of a scene point. For para-perspective and orthographic
// cameras and the points of a plane it is affine in (u1, v1) (RR-3682 4.2, 4.3):
//   du = Cu + a u + b v,   dv = Cv + c u + d v;
// for perspective cameras it is rational (RR-3682 4.1), affine only in special cases such as a
// retinal motion (translation parallel to the image plane, rotation about the optical axis,
// RR-3682 4.4) or the configurations of eq. 7.
//
// Frames and units: cameras carry cMw (camera_model.h); planes and points are in the world frame
// w (metres); (u, v) and the disparities are pixels.
#pragma once

#include "projection/camera_model.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace eyeloop::projection {

/// (du, dv) = m2 - m1 (pixels) of the world point `w_point` (metres).
/// @throws InputError as Project.
Eigen::Vector2d Disparity(const Camera& camera1, const Camera& camera2,
                          const Eigen::Vector3d& w_point);

/// Affine disparity coefficients D = [a b Cu; c d Cv], so that (du, dv)^T = D (u1, v1, 1)^T.
using AffineDisparityCoefficients = Eigen::Matrix<double, 2, 3>;

/// An affine map fitted to disparities, and how well it explains them.
struct AffineDisparityFit {
  AffineDisparityCoefficients D = AffineDisparityCoefficients::Zero();
  /// Root mean square and maximum over the points of |(du, dv) - D (u1, v1, 1)| (pixels).
  double rms_residual = 0.0;
  double max_residual = 0.0;
  /// False when the points of image 1 are collinear or coincident (D is then undetermined and
  /// left zero); `message` says so.
  bool determined = false;
  std::string message;
};

/// Least-squares D from correspondences (points1[i], points2[i]) (pixels), in coordinates
/// centred and scaled for conditioning.
/// @throws InputError if the lists differ in size, hold fewer than 3 points, or a coordinate is
///         not finite.
AffineDisparityFit FitAffineDisparity(const std::vector<Eigen::Vector2d>& points1,
                                      const std::vector<Eigen::Vector2d>& points2);

/// The closed-form D of RR-3682 4.2 (para-perspective) or 4.3 (orthographic) for the points of the
/// plane `w_plane`: with H = PlaneInducedHomography(P1, P2, w_plane) scaled so that its last row
/// is (0, 0, 1) (the cameras being affine), D = [H row 1 - (1, 0, 0); H row 2 - (0, 1, 0)].
/// @throws InputError unless both cameras are para-perspective or orthographic, or if the plane
///         is parallel to camera 1's direction of projection (its image is then a line).
AffineDisparityCoefficients AffineDisparityOfPlane(const Camera& camera1, const Camera& camera2,
                                                   const Eigen::Hyperplane<double, 3>& w_plane);

}  // namespace eyeloop::projection
