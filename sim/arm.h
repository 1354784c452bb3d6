// A six-joint arm as the simulated robot (sim/sim_robot.h) drives it: joint positions and
// velocities, the arm's kinematics, commanded by end-effector twists. ViperArm simulates one;
// robot/ drives ViSP's robots through it.
//
// Frames: f robot base, e end-effector (the flange, the control frame). Twists are (v, w):
// linear velocity (m/s) then angular velocity (rad/s), both expressed in frame e. Joints in rad
// (m for a prismatic joint).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>

namespace eyeloop::sim {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

class Arm {
 public:
  virtual ~Arm() = default;

  /// The joint positions and velocities, as of the last Step (or the start).
  virtual const Vector6d& q() const = 0;
  virtual const Vector6d& qdot() const = 0;

  /// The end-effector pose in the base frame at the joint positions `q`: the arm's kinematics.
  virtual Eigen::Isometry3d FMeAt(const Vector6d& q) const = 0;
  /// The end-effector pose in the base frame now (at q()).
  Eigen::Isometry3d fMe() const { return FMeAt(q()); }

  /// Commands the end-effector twist `e_twist` (v, w in frame e), within the arm's limits.
  virtual void SetEndEffectorTwist(const Vector6d& e_twist) = 0;
  /// Commands the arm to rest.
  virtual void Stop() = 0;
  /// Advances by `dt` seconds: a simulated arm integrates its joints; a driven one reads them.
  virtual void Step(double dt) = 0;
  /// Why the arm stopped on its own and will not obey again (a joint at its limit, a driver
  /// error), or "" while it obeys. Once set, it stays. Thread-safe: another thread may ask while
  /// Step runs.
  virtual std::string fault() const { return ""; }
};

}  // namespace eyeloop::sim
