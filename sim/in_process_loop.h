// The in-process lockstep loop: the simulated robot and its LCM peers (the servo) sharing one
// lcm::LCM (memq://) in one thread, as the demo and the integration tests run them.
#pragma once

#include "sim/sim_robot_node.h"

#include <lcm/lcm-cpp.hpp>

#include <functional>

namespace eyeloop::sim {

/// Repeats robot.AdvanceToNextImage() and drains `lcm` (every subscriber of the same LCM
/// instance handles what was published, and what it publishes in turn) until `done()` is true
/// after a drain or `max_simulated_s` of the robot's clock have passed.
/// @return the simulated seconds run.
double RunInProcess(lcm::LCM& lcm, SimRobotNode& robot, double max_simulated_s,
                    const std::function<bool()>& done);

}  // namespace eyeloop::sim
