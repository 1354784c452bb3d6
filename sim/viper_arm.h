// A simulated 6-joint arm with the kinematics of ViSP's Viper 850 model (vpViper850: forward
// kinematics fMe(q) and the end-effector Jacobian eJe(q)), its joint position limits, a joint
// velocity limit, driven by end-effector twists and integrated at a fixed step.
//
// Frames: f robot base, e end-effector (the flange, the control frame). Twists are (v, w):
// linear velocity (m/s) then angular velocity (rad/s), both expressed in frame e. Joints in rad.
#pragma once

#include "sim/arm.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>

namespace eyeloop::sim {

class ViperArm : public Arm {
 public:
  /// Starts at joint positions `q` (rad), at rest. @throws InputError when q is outside the
  /// joint limits or not finite.
  explicit ViperArm(const Vector6d& q, double joint_velocity_limit_rad_s = 1.0);
  ~ViperArm() override;
  ViperArm(const ViperArm&) = delete;
  ViperArm& operator=(const ViperArm&) = delete;

  const Vector6d& q() const override { return q_; }
  const Vector6d& qdot() const override { return qdot_; }
  const Vector6d& JointMin() const { return joint_min_; }
  const Vector6d& JointMax() const { return joint_max_; }

  /// ViSP's vpViper850 kinematics.
  Eigen::Isometry3d FMeAt(const Vector6d& q) const override;
  /// The Jacobian mapping joint velocities to the end-effector twist in frame e.
  Matrix6d eJe() const;

  /// Commands the end-effector twist `e_twist` (v, w in frame e). The joint velocities are
  /// eJe^-1 e_twist (damped near singularities), scaled down together, direction kept, so that
  /// none exceeds the joint velocity limit.
  void SetEndEffectorTwist(const Vector6d& e_twist) override;
  void Stop() override { qdot_.setZero(); }

  /// Integrates the joint velocities over `dt` seconds; a joint reaching its limit stops there
  /// and its velocity is zeroed.
  void Step(double dt) override;

 private:
  struct Model;
  std::unique_ptr<Model> model_;
  Vector6d q_, qdot_, joint_min_, joint_max_;
  double joint_velocity_limit_;
};

}  // namespace eyeloop::sim
