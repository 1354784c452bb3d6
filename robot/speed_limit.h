// A driver's speed limits on end-effector twists (v, w: m/s, rad/s): a twist beyond them is
// scaled down as a whole, its direction kept (as vpRobot::saturateVelocities does), and counted.
#pragma once

#include "sim/arm.h"

namespace eyeloop::robot {

class SpeedLimit {
 public:
  /// `max_translation_speed` m/s and `max_rotation_speed` rad/s, both > 0.
  SpeedLimit(double max_translation_speed, double max_rotation_speed)
      : max_v_(max_translation_speed), max_w_(max_rotation_speed) {}

  /// `twist`, scaled down so that |v| <= max_translation and |w| <= max_rotation. A twist that
  /// had to be scaled is counted once, however often it is applied in a row.
  sim::Vector6d Apply(const sim::Vector6d& twist);

  /// Twists scaled down so far (each new one counted once).
  long saturated() const { return saturated_; }
  double max_translation_speed() const { return max_v_; }
  double max_rotation_speed() const { return max_w_; }

 private:
  double max_v_, max_w_;
  sim::Vector6d last_saturated_ = sim::Vector6d::Zero();
  long saturated_ = 0;
};

}  // namespace eyeloop::robot
