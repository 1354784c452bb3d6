#include "servo/twist_transform.h"

#include "core/rotation.h"

namespace eyeloop::servo {

Matrix6d TwistTransform(const Eigen::Isometry3d& aMb) { return eyeloop::Adjoint(aMb); }

Vector6d MountDriftCompensation(const Eigen::Isometry3d& eMc, const Vector6d& drift_rate) {
  const Eigen::Vector3d v = drift_rate.head<3>();
  const Eigen::Vector3d w = drift_rate.tail<3>();
  Vector6d compensation;
  compensation << -v - eMc.translation().cross(w), -w;
  return compensation;
}

}  // namespace eyeloop::servo
