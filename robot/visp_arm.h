// ViSP's robots as the arm `eyeloop robot` drives (sim/arm.h): a vpRobot in velocity control,
// given the servo's end-effector twist re-expressed in its base frame (vpRobot::REFERENCE_FRAME:
// the end-effector's twist expressed in the base frame f, v_f = fRe v_e, w_f = fRe w_e), within
// the driver's own speed limits; joint positions and fMe read back from the driver and its
// kinematics.
//
// Frames: f the robot's base (ViSP's reference frame), e its end-effector. Twists (v, w), m/s and
// rad/s; joints rad (m for a prismatic joint).
#pragma once

#include "sim/arm.h"

#include <memory>
#include <string>
#include <vector>

namespace eyeloop::robot {

/// A driver `eyeloop robot --driver NAME` knows, and whether this build has it.
struct DriverInfo {
  std::string name;         ///< e.g. "visp-viper850-sim"
  std::string description;  ///< one line, for --help
  bool available = false;   ///< compiled in: the ViSP found has it
};

/// Every driver: ViSP's own simulators (vpSimulatorViper850, vpSimulatorAfma6, without display:
/// their own kinematics, joint limits and control thread, in real time), then the real robots of
/// ViSP (vpRobotFranka, vpRobotUniversalRobots, vpRobotKinova), which the ViSP found has only
/// when built with them (VISP_HAVE_FRANKA, VISP_HAVE_UR_RTDE, VISP_HAVE_KINOVA; Debian's has
/// none) and eyeloop does not drive yet: their descriptions say which.
const std::vector<DriverInfo>& Drivers();

/// A driver arm as SimRobot drives it: Step reads the driver's joints (its simulator moves in
/// its own thread, in real time), SetEndEffectorTwist commands it. Counts the twists it had to
/// scale down to the driver's limits.
class DriverArm : public sim::Arm {
 public:
  /// Twists scaled down to the driver's speed limits (each new twist counted once).
  virtual long saturated_twists() const = 0;
  /// The driver's speed limits: translation m/s, rotation rad/s.
  virtual double max_translation_speed() const = 0;
  virtual double max_rotation_speed() const = 0;
};

/// Connects to the driver `name` and puts it in velocity control, at rest.
/// @throws InputError naming the drivers this build has: `name` unknown or not compiled in.
std::unique_ptr<DriverArm> MakeDriverArm(const std::string& name);

}  // namespace eyeloop::robot
