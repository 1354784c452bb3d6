#include "sim/in_process_loop.h"

#include "messages/lcm_wait.h"

namespace eyeloop::sim {

double RunInProcess(lcm::LCM& lcm, SimRobotNode& robot, double max_simulated_s,
                    const std::function<bool()>& done) {
  const int64_t start = robot.robot().now_utime();
  const int64_t end = start + static_cast<int64_t>(max_simulated_s * 1e6);
  while (robot.robot().now_utime() < end) {
    robot.AdvanceToNextImage();
    messages::HandlePending(lcm);
    if (done()) break;
  }
  return 1e-6 * static_cast<double>(robot.robot().now_utime() - start);
}

}  // namespace eyeloop::sim
