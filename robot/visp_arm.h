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
#include <optional>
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
/// their own kinematics, joint limits and control thread, in real time; vpSimulatorCamera, a
/// free-flying body integrated at each step), then the real robots of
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

/// Checks that this build has the driver `name`, before connecting to it.
/// @throws InputError naming the drivers this build has: `name` unknown or not compiled in.
void RequireDriver(const std::string& name);

/// Connects to the driver `name`, moves a simulated one to its start pose (`start`, default
/// StartJoints) and puts it in velocity control, at rest.
/// @throws InputError naming the drivers this build has: `name` unknown or not compiled in; or
/// a `start` the driver cannot take.
/// @throws std::runtime_error when a simulated arm does not reach its start pose in 20 s (a
/// pose beyond its joint limits).
std::unique_ptr<DriverArm> MakeDriverArm(const std::string& name,
                                         const std::optional<sim::Vector6d>& start = {});

/// The start pose of a simulated driver, every joint well inside its limits (rad, m for the
/// Afma6's three prismatic joints): the Viper 850 at sim::HomeJoints (the simulated robot's own
/// home, the same kinematics), the Afma6 at its joints' mid-range but for the first three and
/// the fourth, left at 0 (ViSP's default puts its fifth joint 0.1 rad from its limit), the
/// free-flying camera at the origin of its world frame (robot/flying_camera_arm.h).
/// @throws InputError for a driver without one.
sim::Vector6d StartJoints(const std::string& name);

}  // namespace eyeloop::robot
