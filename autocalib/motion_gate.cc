#include "autocalib/motion_gate.h"

#include "core/rotation.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace eyeloop::autocalib {

std::optional<std::string> RotationAngleMismatch(const calib::Motion& motion,
                                                 double angle_sigma_rad,
                                                 const MotionGateOptions& options) {
  const double camera = RotationAngle(motion.A.linear());
  const double robot = RotationAngle(motion.B.linear());
  const double bound = options.sigmas * angle_sigma_rad + options.floor_rad;
  if (std::abs(camera - robot) <= bound) return std::nullopt;
  std::ostringstream why;
  why << std::fixed << std::setprecision(2) << "the camera turns " << camera / kDegree
      << " deg, the robot " << robot / kDegree << " deg: " << std::abs(camera - robot) / kDegree
      << " deg apart, beyond ";
  if (std::isfinite(angle_sigma_rad)) {
    why << options.sigmas << " x " << angle_sigma_rad / kDegree << " + ";
  }
  why << options.floor_rad / kDegree << " deg (RR-3507 3.2.2: equal for any rigid eMc)";
  return why.str();
}

std::optional<std::string> ScrewPitchMismatch(const calib::Motion& motion, double scale,
                                              double angle_sigma_rad,
                                              const MotionGateOptions& options) {
  const Eigen::AngleAxisd camera(motion.A.linear());
  const Eigen::AngleAxisd robot(motion.B.linear());
  // Near a half turn the two axes' signs are each a guess: no pitch to compare.
  if (!(robot.angle() >= options.min_pitch_angle_rad) ||
      !(robot.angle() <= kPi - options.min_pitch_angle_rad) || !std::isfinite(angle_sigma_rad)) {
    return std::nullopt;
  }
  const Eigen::Vector3d t_A = scale * motion.A.translation();
  const double camera_pitch = camera.axis().dot(t_A);
  const double robot_pitch = robot.axis().dot(motion.B.translation());
  const double lever = std::max(t_A.norm(), motion.B.translation().norm());
  const double bound =
      options.sigmas * angle_sigma_rad / robot.angle() * lever + options.pitch_floor_m;
  if (std::abs(camera_pitch - robot_pitch) <= bound) return std::nullopt;
  std::ostringstream why;
  why << std::fixed << std::setprecision(2) << "the camera moves " << 1e3 * camera_pitch
      << " mm along its rotation axis, the robot " << 1e3 * robot_pitch
      << " mm along its own, beyond " << 1e3 * bound
      << " mm (the screw pitch, equal for any rigid eMc)";
  return why.str();
}

double ChainedAngleSigma(const SceneReconstruction::CameraCovariance& cameras, int a, int b,
                         const Eigen::Isometry3d& A) {
  const Eigen::AngleAxisd angle_axis(A.linear());
  if (!(angle_axis.angle() > 1e-9)) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d& u = angle_axis.axis();
  const auto block = [&](int p, int q) {
    return Eigen::Matrix3d(cameras.covariance.block<3, 3>(6 * p + 3, 6 * q + 3));
  };
  const Eigen::Matrix3d C = block(a, a) + block(b, b) - block(a, b) - block(b, a);
  return std::sqrt(std::max(0.0, u.dot(C * u)));
}

double TwoViewAngleSigma(int inliers, double noise_px, double focal_px) {
  if (inliers <= 0 || !(focal_px > 0.0)) return std::numeric_limits<double>::infinity();
  return 10.0 * noise_px / focal_px / std::sqrt(static_cast<double>(inliers));
}

}  // namespace eyeloop::autocalib
