// ViSP's free-flying camera as a driver arm (robot/flying_camera_arm.h): it starts where it is
// told, moves by the twist it is given in its own frame, integrated on SE(3), and scales a twist
// beyond vpRobot's speed limits down, counting it once.
#include "robot/flying_camera_arm.h"

#include "core/input_error.h"
#include "test_utilities/input_error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace eyeloop::robot {
namespace {

using ::testing::HasSubstr;

TEST(FlyingCameraArmTest, StartsAtItsStartPoseAndItsJointsAreThatPose) {
  sim::Vector6d start;
  start << 0.1, -0.2, 0.3, 0.4, -0.5, 0.6;  // t (m), theta u (rad)
  const std::unique_ptr<DriverArm> arm = MakeFlyingCameraArm(start);
  EXPECT_LT((arm->q() - start).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(arm->qdot().isZero(0.0));
  const Eigen::Isometry3d fMe = arm->fMe();
  EXPECT_LT((fMe.translation() - start.head<3>()).norm(), 1e-12);
  const Eigen::AngleAxisd rotation(fMe.linear());
  EXPECT_LT((rotation.angle() * rotation.axis() - start.tail<3>()).norm(), 1e-12);
  EXPECT_TRUE(arm->fault().empty());
}

TEST(FlyingCameraArmTest, AScrewTwistInItsOwnFrameMovesItAlongTheScrew) {
  sim::Vector6d start;
  start << 0.0, 0.0, 0.0, 0.0, M_PI / 2, 0.0;  // its z axis along the base's x
  const std::unique_ptr<DriverArm> arm = MakeFlyingCameraArm(start);
  const Eigen::Isometry3d before = arm->fMe();
  sim::Vector6d twist = sim::Vector6d::Zero();
  twist(2) = 0.1;  // 0.1 m/s along its own z
  twist(5) = 0.4;  // 0.4 rad/s about its own z
  arm->SetEndEffectorTwist(twist);
  for (int k = 0; k < 100; ++k) arm->Step(0.005);  // 0.5 s
  // A screw about the body's z: 0.2 rad about it and 0.05 m along it.
  Eigen::Isometry3d screw = Eigen::Isometry3d::Identity();
  screw.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  screw.translation() = Eigen::Vector3d(0.0, 0.0, 0.05);
  const Eigen::Isometry3d expected = before * screw;
  EXPECT_LT((arm->fMe().translation() - expected.translation()).norm(), 1e-9);
  EXPECT_LT(Eigen::AngleAxisd(arm->fMe().linear().transpose() * expected.linear()).angle(), 1e-9);
  EXPECT_NEAR(arm->fMe().translation().x(), 0.05, 1e-9) << "the body's z is the base's x";
  EXPECT_FALSE(arm->qdot().isZero(0.0));
  arm->Stop();
  arm->Step(0.005);
  EXPECT_TRUE(arm->qdot().isZero(0.0));
  EXPECT_EQ(arm->saturated_twists(), 0);
}

TEST(FlyingCameraArmTest, ATwistBeyondItsSpeedLimitIsScaledDownAndCountedOnce) {
  const std::unique_ptr<DriverArm> arm = MakeFlyingCameraArm(sim::Vector6d::Zero());
  const double limit = arm->max_translation_speed();
  ASSERT_GT(limit, 0.0);
  sim::Vector6d twist = sim::Vector6d::Zero();
  twist(0) = 3.0 * limit;
  twist(4) = 0.1;
  for (int k = 0; k < 20; ++k) {
    arm->SetEndEffectorTwist(twist);
    arm->Step(0.01);
  }
  EXPECT_EQ(arm->saturated_twists(), 1) << "one twist, sent 20 times";
  // Scaled as a whole: 0.2 s at the limit along x, the rotation scaled by the same factor.
  EXPECT_NEAR(arm->fMe().translation().norm(), 0.2 * limit, 0.01 * limit);
  EXPECT_NEAR(Eigen::AngleAxisd(arm->fMe().linear()).angle(), 0.2 * 0.1 / 3.0, 1e-9);
}

TEST(FlyingCameraArmTest, RefusesAStartPoseThatIsNotOne) {
  sim::Vector6d start = sim::Vector6d::Zero();
  start(3) = 4.0;  // an angle beyond pi
  EXPECT_THAT(test::InputErrorMessage([&] { MakeFlyingCameraArm(start); }),
              HasSubstr("angle at most pi"));
  start(3) = std::nan("");
  EXPECT_THAT(test::InputErrorMessage([&] { MakeFlyingCameraArm(start); }),
              HasSubstr("must be finite"));
}

}  // namespace
}  // namespace eyeloop::robot
