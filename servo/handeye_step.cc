#include "servo/handeye_step.h"

#include "core/internal_error.h"
#include "core/rotation.h"

#include <algorithm>

namespace eyeloop::servo {

Eigen::Isometry3d BoundedHandEyeStep(const Eigen::Isometry3d& current,
                                     const Eigen::Isometry3d& target, double max_rotation_rad,
                                     double max_translation_m) {
  EYELOOP_DEMAND(max_rotation_rad > 0.0 && max_translation_m > 0.0);
  const Eigen::Vector3d rotation =
      eyeloop::RotationLog(current.linear().transpose() * target.linear());
  const Eigen::Vector3d translation = target.translation() - current.translation();
  double s = 1.0;
  if (rotation.norm() > max_rotation_rad) s = std::min(s, max_rotation_rad / rotation.norm());
  if (translation.norm() > max_translation_m) {
    s = std::min(s, max_translation_m / translation.norm());
  }
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.linear() = current.linear() * eyeloop::RotationExp(s * rotation);
  step.translation() = current.translation() + s * translation;
  return step;
}

}  // namespace eyeloop::servo
