// Lens distortion in normalized image coordinates: the models of OpenCV, ROS and ViSP, their
// exact forward maps and their numerical inverses.
//
// A point c_p = (X, Y, Z) of the camera frame c (metres; x right, y down, z along the optical
// axis) has undistorted normalized coordinates (x, y) = (X / Z, Y / Z). The lens moves the image
// of that ray to the distorted normalized coordinates (x', y') = Distort(x, y); the pixel is then
// u = u0 + px x', v = v0 + py y' (vision/camera_intrinsics.h). Everything here is unitless.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>

namespace eyeloop::vision {

/// The distortion models eyeloop reads. Each is the model of the tool that writes it, term for
/// term, so a file's coefficients mean here what they mean there.
enum class DistortionModel {
  /// No distortion: (x', y') = (x, y). ViSP's perspectiveProjWithoutDistortion, ROS's plumb_bob
  /// with all coefficients 0.
  kNone,
  /// ViSP's perspectiveProjWithDistortion: (x', y') = (x, y)(1 + kud r^2), r^2 = x^2 + y^2.
  /// coefficients[0] = kud. ViSP's kdu (its own fit of the inverse) is kept in
  /// LensDistortion::kdu for round trips and never used: the inverse is computed exactly.
  kVisp,
  /// OpenCV's radial-tangential model, with the rational and thin-prism terms (ROS's plumb_bob is
  /// its first five coefficients, rational_polynomial its first eight). coefficients, in OpenCV's
  /// order: k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4, the ones a file omits 0:
  ///   radial = (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
  ///   x' = x radial + 2 p1 x y + p2 (r^2 + 2 x^2) + s1 r^2 + s2 r^4
  ///   y' = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y + s3 r^2 + s4 r^4
  kRadialTangential,
  /// The equidistant fisheye model (OpenCV's cv::fisheye, ROS's equidistant), coefficients
  /// k1 k2 k3 k4 in [0..3]: theta = atan(r), theta_d = theta (1 + k1 theta^2 + k2 theta^4 +
  /// k3 theta^6 + k4 theta^8), (x', y') = (theta_d / r) (x, y).
  kEquidistant,
};

/// The name of a model as eyeloop prints it: "none", "visp-kud", "radial-tangential",
/// "equidistant".
std::string DistortionModelName(DistortionModel model);

/// How many coefficients a model has at most (0, 1, 12, 4).
int DistortionCoefficientCount(DistortionModel model);

/// The name of coefficient `index` of a model, as its tool names it ("k1", "p2", "s3", "kud").
std::string DistortionCoefficientName(DistortionModel model, int index);

/// A lens's distortion: a model and its coefficients (see DistortionModel for their meaning).
struct LensDistortion {
  DistortionModel model = DistortionModel::kNone;
  /// The model's coefficients in its own order; the entries past its count are 0.
  std::array<double, 12> coefficients{};
  double kdu = 0.0;  ///< kVisp only: ViSP's distorted -> undistorted fit (kept, not used)
};

/// "no distortion", or the model and its coefficients that are not 0, e.g.
/// "radial-tangential distortion k1 -0.3, k2 0.08, p1 0.001".
std::string DistortionDescription(const LensDistortion& distortion);

/// True when the distortion moves some point: a model other than kNone with a coefficient that
/// is not 0.
bool Distorts(const LensDistortion& distortion);

/// The distorted normalized coordinates (x', y') of the undistorted (x, y). Exact (closed form).
/// NaN for kEquidistant never: a ray at any angle below 90 degrees has a finite image.
Eigen::Vector2d Distort(const LensDistortion& distortion, const Eigen::Vector2d& xy);

/// d(x', y') / d(x, y) at (x, y): the Jacobian of Distort (closed form).
Eigen::Matrix2d DistortJacobian(const LensDistortion& distortion, const Eigen::Vector2d& xy);

/// The undistorted (x, y) whose Distort is `distorted`, by Newton's method from (x, y) =
/// (x', y'), converged to 1e-14. A lens model is invertible only where it does not fold over:
/// the answer must map to `distorted` within 1e-12, and det DistortJacobian must stay positive
/// at 8 points from the optical axis out to it. Where either fails there is no honest answer
/// and the result is NaN (a pixel outside the region the calibration describes, where a
/// polynomial fitted inside it turns back).
Eigen::Vector2d Undistort(const LensDistortion& distortion, const Eigen::Vector2d& distorted);

}  // namespace eyeloop::vision
