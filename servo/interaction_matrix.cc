#include "servo/interaction_matrix.h"

#include "core/input_error.h"
#include "core/rotation.h"

#include <sstream>

namespace eyeloop::servo {
namespace {

void RequireFinite(double value, const char* name, const std::string& where) {
  if (!std::isfinite(value)) {
    throw InputError(where + ": " + name + " is not finite");
  }
}

// The normalized coordinates of a point in front of the camera.
Eigen::Vector2d Normalized(const Eigen::Vector3d& c_p, const std::string& where) {
  if (!c_p.allFinite()) throw InputError(where + ": the point is not finite");
  if (!(c_p.z() > 0.0)) {
    std::ostringstream message;
    message << where << ": the point has depth Z = " << c_p.z()
            << " m; it must be in front of the camera (Z > 0)";
    throw InputError(message.str());
  }
  return c_p.head<2>() / c_p.z();
}

std::string PointName(const char* function, size_t index) {
  return std::string(function) + ": point " + std::to_string(index);
}

}  // namespace

const PixelIntrinsics& ValidatePixelIntrinsics(const PixelIntrinsics& intrinsics,
                                               const std::string& where) {
  RequireFinite(intrinsics.alpha_u, "alpha_u", where);
  RequireFinite(intrinsics.alpha_v, "alpha_v", where);
  RequireFinite(intrinsics.u0, "u0", where);
  RequireFinite(intrinsics.v0, "v0", where);
  RequireFinite(intrinsics.theta, "theta", where);
  if (!(intrinsics.alpha_u > 0.0) || !(intrinsics.alpha_v > 0.0)) {
    std::ostringstream message;
    message << where << ": pixel intrinsics need alpha_u > 0 and alpha_v > 0, got alpha_u = "
            << intrinsics.alpha_u << ", alpha_v = " << intrinsics.alpha_v;
    throw InputError(message.str());
  }
  if (!(intrinsics.theta > 0.0) || !(intrinsics.theta < M_PI)) {
    std::ostringstream message;
    message << where << ": the angle between the pixel axes must be in (0, pi) rad, got theta = "
            << intrinsics.theta;
    throw InputError(message.str());
  }
  return intrinsics;
}

PixelIntrinsics FromCameraIntrinsics(const vision::CameraIntrinsics& intrinsics) {
  vision::ValidateIntrinsics(intrinsics, "FromCameraIntrinsics");
  PixelIntrinsics pixel;
  pixel.alpha_u = intrinsics.px;
  pixel.alpha_v = intrinsics.py;
  pixel.u0 = intrinsics.u0;
  pixel.v0 = intrinsics.v0;
  pixel.theta = M_PI / 2;
  return pixel;
}

Eigen::Matrix2d PixelFromNormalizedJacobian(const PixelIntrinsics& intrinsics) {
  ValidatePixelIntrinsics(intrinsics, "PixelFromNormalizedJacobian");
  // cos(pi/2) is 6e-17, not 0: keep the ViSP case (theta = pi/2) exactly unskewed.
  const bool square = intrinsics.theta == M_PI / 2;
  const double cot_theta = square ? 0.0 : std::cos(intrinsics.theta) / std::sin(intrinsics.theta);
  const double sin_theta = square ? 1.0 : std::sin(intrinsics.theta);
  Eigen::Matrix2d jacobian;
  jacobian << intrinsics.alpha_u, -intrinsics.alpha_u * cot_theta, 0.0,
      intrinsics.alpha_v / sin_theta;
  return jacobian;
}

Eigen::Vector2d ProjectPoint(const PixelIntrinsics& intrinsics, const Eigen::Vector3d& c_p) {
  const Eigen::Matrix2d jacobian = PixelFromNormalizedJacobian(intrinsics);
  return Eigen::Vector2d(intrinsics.u0, intrinsics.v0) + jacobian * Normalized(c_p, "ProjectPoint");
}

std::vector<Eigen::Vector2d> ProjectPoints(const PixelIntrinsics& intrinsics,
                                           const std::vector<Eigen::Vector3d>& c_points) {
  const Eigen::Matrix2d jacobian = PixelFromNormalizedJacobian(intrinsics);
  const Eigen::Vector2d principal_point(intrinsics.u0, intrinsics.v0);
  std::vector<Eigen::Vector2d> pixels;
  pixels.reserve(c_points.size());
  for (size_t i = 0; i < c_points.size(); ++i) {
    pixels.push_back(principal_point +
                     jacobian * Normalized(c_points[i], PointName("ProjectPoints", i)));
  }
  return pixels;
}

Eigen::Matrix<double, 2, 6> NormalizedPointInteraction(double x, double y, double Z) {
  const std::string where = "NormalizedPointInteraction";
  RequireFinite(x, "x", where);
  RequireFinite(y, "y", where);
  RequireFinite(Z, "Z", where);
  if (!(Z > 0.0)) {
    throw InputError(where + ": the depth Z = " + std::to_string(Z) + " m must be positive");
  }
  const double inverse_depth = 1.0 / Z;
  Eigen::Matrix<double, 2, 6> L;
  L << -inverse_depth, 0.0, x * inverse_depth, x * y, -(1.0 + x * x), y,  //
      0.0, -inverse_depth, y * inverse_depth, 1.0 + y * y, -x * y, -x;
  return L;
}

Eigen::MatrixXd PointsInteraction(const PixelIntrinsics& intrinsics,
                                  const std::vector<Eigen::Vector3d>& c_points) {
  const Eigen::Matrix2d jacobian = PixelFromNormalizedJacobian(intrinsics);
  Eigen::MatrixXd L(2 * c_points.size(), 6);
  for (size_t i = 0; i < c_points.size(); ++i) {
    const Eigen::Vector2d xy = Normalized(c_points[i], PointName("PointsInteraction", i));
    L.middleRows<2>(2 * i) = jacobian * NormalizedPointInteraction(xy.x(), xy.y(), c_points[i].z());
  }
  return L;
}

Eigen::VectorXd PointsError(const std::vector<Eigen::Vector2d>& current_pixels,
                            const std::vector<Eigen::Vector2d>& desired_pixels) {
  if (current_pixels.size() != desired_pixels.size()) {
    throw InputError("PointsError: " + std::to_string(current_pixels.size()) +
                     " current pixels but " + std::to_string(desired_pixels.size()) +
                     " desired ones");
  }
  Eigen::VectorXd error(2 * current_pixels.size());
  for (size_t i = 0; i < current_pixels.size(); ++i) {
    if (!current_pixels[i].allFinite() || !desired_pixels[i].allFinite()) {
      throw InputError(PointName("PointsError", i) + ": the pixel is not finite");
    }
    error.segment<2>(2 * i) = current_pixels[i] - desired_pixels[i];
  }
  return error;
}

Eigen::Matrix3d ThetaUInteraction(const Eigen::Vector3d& thetau) {
  // L = I + [thetau]x / 2 + c(theta) [thetau]x^2 with c = (1 - sinc(theta) / sinc^2(theta/2)) /
  // theta^2 = (1 - (theta/2) cot(theta/2)) / theta^2. The difference cancels near zero, where
  // its series 1/12 + theta^2/720 (next term theta^4/30240) is exact to machine precision.
  const double theta = thetau.norm();
  double c;
  if (theta < 1e-3) {
    c = 1.0 / 12.0 + theta * theta / 720.0;
  } else {
    const double half = 0.5 * theta;
    c = (1.0 - half * std::cos(half) / std::sin(half)) / (theta * theta);
  }
  const Eigen::Matrix3d skew = eyeloop::Skew(thetau);
  return Eigen::Matrix3d::Identity() + 0.5 * skew + c * skew * skew;
}

Vector6d PoseError(const Eigen::Isometry3d& cMo, const Eigen::Isometry3d& cdMo) {
  if (!cMo.matrix().allFinite() || !cdMo.matrix().allFinite()) {
    throw InputError("PoseError: a pose is not finite");
  }
  const Eigen::Matrix3d cdRc = cdMo.linear() * cMo.linear().transpose();
  Vector6d error;
  error << cMo.translation() - cdMo.translation(), eyeloop::RotationLog(cdRc);
  return error;
}

PoseFeatures ComputePoseFeatures(const Eigen::Isometry3d& cMo, const Eigen::Isometry3d& cdMo) {
  PoseFeatures features;
  features.error = PoseError(cMo, cdMo);
  features.interaction.setZero();
  features.interaction.topLeftCorner<3, 3>() = -Eigen::Matrix3d::Identity();
  features.interaction.topRightCorner<3, 3>() = eyeloop::Skew(cMo.translation());
  features.interaction.bottomRightCorner<3, 3>() = ThetaUInteraction(features.error.tail<3>());
  return features;
}

Matrix6d PoseInteraction(const Eigen::Isometry3d& cMo, const Eigen::Isometry3d& cdMo) {
  return ComputePoseFeatures(cMo, cdMo).interaction;
}

}  // namespace eyeloop::servo
