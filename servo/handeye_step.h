// Bounded changes of the hand-eye transform the servo uses: an online estimate is taken in
// steps, so a wrong estimate cannot kick the arm and the loop's behaviour changes smoothly.
#pragma once

#include <Eigen/Geometry>

namespace eyeloop::servo {

/// eMc moved from `current` towards `target` by one fraction s in [0, 1] of the way (rotation
/// along the geodesic current_R exp(s log(current_R^T target_R)), translation along the line),
/// s the largest for which the rotation changes by at most `max_rotation_rad` and the
/// translation by at most `max_translation_m` (both > 0). Frames: e end-effector, c camera;
/// metres, radians.
Eigen::Isometry3d BoundedHandEyeStep(const Eigen::Isometry3d& current,
                                     const Eigen::Isometry3d& target, double max_rotation_rad,
                                     double max_translation_m);

}  // namespace eyeloop::servo
