#include "sim/viper_arm.h"

#include "core/input_error.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

namespace eyeloop::sim {
namespace {

using test::MatricesNear;

// A configuration away from singularities and limits.
Vector6d Home() {
  Vector6d q;
  q << 0.1, -0.6, 0.3, 0.2, 0.8, -0.4;
  return q;
}

// The twist (v, w) in frame e that takes fMe_a to fMe_b over unit time, to first order.
Vector6d TwistBetween(const Eigen::Isometry3d& fMe_a, const Eigen::Isometry3d& fMe_b) {
  const Eigen::Isometry3d aMb = fMe_a.inverse() * fMe_b;
  const Eigen::AngleAxisd angle_axis(aMb.linear());
  Vector6d twist;
  twist << aMb.translation(), angle_axis.angle() * angle_axis.axis();
  return twist;
}

// eJe against central finite differences of the forward kinematics.
TEST(ViperArmTest, JacobianMatchesFiniteDifferencesOfForwardKinematics) {
  ViperArm arm(Home());
  const Matrix6d J = arm.eJe();
  constexpr double h = 1e-6;
  for (int j = 0; j < 6; ++j) {
    Vector6d plus = Home(), minus = Home();
    plus(j) += h;
    minus(j) -= h;
    const ViperArm arm_plus(plus), arm_minus(minus);
    const Vector6d numeric = TwistBetween(arm_minus.fMe(), arm_plus.fMe()) / (2.0 * h);
    EXPECT_TRUE(MatricesNear(J.col(j), numeric, 1e-6)) << "joint " << j;
  }
}

TEST(ViperArmTest, CommandedTwistIsFollowed) {
  ViperArm arm(Home());
  const Eigen::Isometry3d start = arm.fMe();
  Vector6d twist;
  twist << 0.01, -0.02, 0.015, 0.05, -0.03, 0.04;
  constexpr double dt = 1e-3;
  for (int i = 0; i < 100; ++i) {
    arm.SetEndEffectorTwist(twist);
    arm.Step(dt);
  }
  // 0.1 s of a constant end-effector twist: the displacement is 0.1 * twist to second order.
  EXPECT_TRUE(MatricesNear(TwistBetween(start, arm.fMe()), 0.1 * twist, 1e-4));
}

TEST(ViperArmTest, JointVelocityLimitScalesAndKeepsTheDirection) {
  ViperArm arm(Home(), 0.5);
  Vector6d twist;
  twist << 1.0, 0.0, 0.5, 0.0, 2.0, 0.0;  // far beyond what 0.5 rad/s allows
  arm.SetEndEffectorTwist(twist);
  EXPECT_NEAR(arm.qdot().cwiseAbs().maxCoeff(), 0.5, 1e-12);
  const Vector6d achieved = arm.eJe() * arm.qdot();
  EXPECT_NEAR(achieved.normalized().dot(twist.normalized()), 1.0, 1e-9);
}

TEST(ViperArmTest, AJointStopsAtItsLimit) {
  ViperArm arm(Home(), 1.0);
  // The twist that joint 1 alone produces moves joint 1 alone, at 1 rad/s: 4 s reach its limit.
  for (int i = 0; i < 4000; ++i) {
    arm.SetEndEffectorTwist(arm.eJe().col(0));
    arm.Step(1e-3);
  }
  EXPECT_NEAR(arm.q()(0), arm.JointMax()(0), 1e-12);
  EXPECT_EQ(arm.qdot()(0), 0.0);
  EXPECT_TRUE(MatricesNear(arm.q().tail<5>(), Home().tail<5>(), 1e-6));
}

TEST(ViperArmTest, InitialJointsOutsideTheLimitsAreRefused) {
  Vector6d q = Home();
  q(1) = 10.0;
  EXPECT_THROW(ViperArm{q}, InputError);
  q = Home();
  q(2) = std::nan("");
  EXPECT_THROW(ViperArm{q}, InputError);
}

}  // namespace
}  // namespace eyeloop::sim
