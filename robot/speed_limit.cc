#include "robot/speed_limit.h"

#include <algorithm>

namespace eyeloop::robot {

sim::Vector6d SpeedLimit::Apply(const sim::Vector6d& twist) {
  const double scale =
      std::max({1.0, twist.head<3>().norm() / max_v_, twist.tail<3>().norm() / max_w_});
  if (scale == 1.0) return twist;
  if (twist != last_saturated_) ++saturated_;
  last_saturated_ = twist;
  return twist / scale;
}

}  // namespace eyeloop::robot
