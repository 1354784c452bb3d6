// Rotation helpers used throughout eyeloop: the exponential and logarithm maps between
// rotation vectors (axis * angle, rad) and rotation matrices, the cross-product matrix, a
// rotation angle that keeps full precision near zero, and the adjoint of a rigid transform on
// twists.
#pragma once

#include <Eigen/Geometry>

#include <cmath>

namespace eyeloop {

/// [v]x, so that Skew(v) * u == v.cross(u).
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// exp([w]x): the rotation of angle |w| (rad) about w.
inline Eigen::Matrix3d RotationExp(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

/// The rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix.
inline Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd angle_axis(R);
  return angle_axis.angle() * angle_axis.axis();
}

/// The rotation angle in [0, pi] (rad). atan2 keeps full precision for small angles, where
/// acos((trace - 1) / 2) loses half the digits.
inline double RotationAngle(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d axis_sine(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * axis_sine.norm(), 0.5 * (R.trace() - 1.0));
}

/// The adjoint of the rigid transform aMb on twists (v, w), linear first:
///
///     Ad(aMb) = [ aRb   [atb]x aRb ]
///               [ 0     aRb        ]
///
/// so that aMb * Exp(xi) * inv(aMb) = Exp(Ad(aMb) xi): a twist of frame b's motion expressed in
/// frame a (ViSP's vpVelocityTwistMatrix(aMb)).
inline Eigen::Matrix<double, 6, 6> Adjoint(const Eigen::Isometry3d& aMb) {
  const Eigen::Matrix3d aRb = aMb.linear();
  Eigen::Matrix<double, 6, 6> adjoint = Eigen::Matrix<double, 6, 6>::Zero();
  adjoint.topLeftCorner<3, 3>() = aRb;
  adjoint.topRightCorner<3, 3>() = Skew(aMb.translation()) * aRb;
  adjoint.bottomRightCorner<3, 3>() = aRb;
  return adjoint;
}

}  // namespace eyeloop
