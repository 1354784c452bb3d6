#include "robot/flying_camera_arm.h"

#include "core/input_error.h"
#include "robot/speed_limit.h"

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoseVector.h>
#include <visp3/robot/vpRobot.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <cmath>

namespace eyeloop::robot {
namespace {

vpHomogeneousMatrix PoseOf(const sim::Vector6d& q) {
  return vpHomogeneousMatrix(vpPoseVector(q(0), q(1), q(2), q(3), q(4), q(5)));
}

sim::Vector6d ParametersOf(const vpHomogeneousMatrix& m) {
  const vpPoseVector pose(m);
  sim::Vector6d q;
  for (unsigned i = 0; i < 6; ++i) q(static_cast<int>(i)) = pose[i];
  return q;
}

class FlyingCameraArm : public DriverArm {
 public:
  explicit FlyingCameraArm(const sim::Vector6d& start)
      : limit_(robot_.getMaxTranslationVelocity(), robot_.getMaxRotationVelocity()) {
    robot_.setVerbose(false);
    robot_.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
    robot_.setPosition(PoseOf(start));
    q_ = ParametersOf(robot_.getPosition());
  }

  const sim::Vector6d& q() const override { return q_; }
  const sim::Vector6d& qdot() const override { return qdot_; }

  Eigen::Isometry3d FMeAt(const sim::Vector6d& q) const override {
    const vpHomogeneousMatrix m = PoseOf(q);
    Eigen::Isometry3d fMe = Eigen::Isometry3d::Identity();
    for (unsigned i = 0; i < 3; ++i) {
      for (unsigned j = 0; j < 3; ++j) fMe.linear()(i, j) = m[i][j];
      fMe.translation()(i) = m[i][3];
    }
    return fMe;
  }

  void SetEndEffectorTwist(const sim::Vector6d& e_twist) override {
    twist_ = limit_.Apply(e_twist);
  }
  void Stop() override { twist_.setZero(); }

  void Step(double dt) override {
    robot_.setSamplingTime(dt);
    vpColVector v(6);
    for (unsigned i = 0; i < 6; ++i) v[i] = twist_(static_cast<int>(i));
    robot_.setVelocity(vpRobot::CAMERA_FRAME, v);
    const sim::Vector6d q = ParametersOf(robot_.getPosition());
    qdot_ = twist_.isZero(0.0) ? sim::Vector6d::Zero() : sim::Vector6d((q - q_) / dt);
    q_ = q;
  }

  long saturated_twists() const override { return limit_.saturated(); }
  double max_translation_speed() const override { return limit_.max_translation_speed(); }
  double max_rotation_speed() const override { return limit_.max_rotation_speed(); }

 private:
  vpSimulatorCamera robot_;
  SpeedLimit limit_;
  sim::Vector6d q_ = sim::Vector6d::Zero(), qdot_ = sim::Vector6d::Zero();
  sim::Vector6d twist_ = sim::Vector6d::Zero();
};

}  // namespace

std::unique_ptr<DriverArm> MakeFlyingCameraArm(const sim::Vector6d& start) {
  if (!start.allFinite() || !(start.tail<3>().norm() <= M_PI)) {
    throw InputError(
        "visp-camera-sim: the start pose (t, theta u) must be finite, its angle at "
        "most pi");
  }
  return std::make_unique<FlyingCameraArm>(start);
}

}  // namespace eyeloop::robot
