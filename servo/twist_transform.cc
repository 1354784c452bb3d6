#include "servo/twist_transform.h"

#include "core/rotation.h"

namespace eyeloop::servo {

Matrix6d TwistTransform(const Eigen::Isometry3d& aMb) {
  const Eigen::Matrix3d aRb = aMb.linear();
  Matrix6d aVb = Matrix6d::Zero();
  aVb.topLeftCorner<3, 3>() = aRb;
  aVb.topRightCorner<3, 3>() = eyeloop::Skew(aMb.translation()) * aRb;
  aVb.bottomRightCorner<3, 3>() = aRb;
  return aVb;
}

}  // namespace eyeloop::servo
