// ViSP's simulated robots as driver arms (robot/visp_arm.h): they start at their start pose, give
// the same fMe as eyeloop's own model of the same arm, and scale a twist beyond the driver's
// limits down, counting it once.
#include "robot/visp_arm.h"

#include "core/input_error.h"
#include "sim/sim_robot.h"
#include "sim/viper_arm.h"
#include "test_utilities/input_error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace eyeloop::robot {
namespace {

using ::testing::HasSubstr;

void RunFor(DriverArm& arm, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    arm.Step(0.005);
  }
}

TEST(VispArmTest, TheViper850StartsAtHomeWithEyeloopsKinematics) {
  const std::unique_ptr<DriverArm> arm = MakeDriverArm("visp-viper850-sim");
  EXPECT_LT((arm->q() - sim::HomeJoints()).cwiseAbs().maxCoeff(), 1e-3);
  const sim::ViperArm model(arm->q());
  EXPECT_TRUE(arm->fMe().isApprox(model.fMe(), 1e-12));
  EXPECT_TRUE(arm->fault().empty());
}

TEST(VispArmTest, ATwistBeyondTheDriversLimitsIsScaledDownAndCountedOnce) {
  const std::unique_ptr<DriverArm> arm = MakeDriverArm("visp-afma6-sim");
  const double limit = arm->max_translation_speed();
  ASSERT_GT(limit, 0.0);
  sim::Vector6d twist = sim::Vector6d::Zero();
  twist(0) = 5.0 * limit;  // five times too fast along e's x
  const Eigen::Vector3d start = arm->fMe().translation();
  const auto begin = std::chrono::steady_clock::now();
  for (int k = 0; k < 40; ++k) {
    arm->SetEndEffectorTwist(twist);
    RunFor(*arm, 0.005);
  }
  arm->Stop();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  RunFor(*arm, 0.05);
  const double speed = (arm->fMe().translation() - start).norm() / seconds;
  EXPECT_EQ(arm->saturated_twists(), 1) << "one twist, sent 40 times";
  EXPECT_GT(speed, 0.3 * limit) << "it moved";
  EXPECT_LE(speed, 1.1 * limit) << "within the driver's limit";
  EXPECT_TRUE(arm->fault().empty()) << arm->fault();
}

TEST(VispArmTest, ASimulatedDriverStartsAtTheJointsItIsGiven) {
  sim::Vector6d start = StartJoints("visp-viper850-sim");
  start(0) += 0.2;
  start(5) -= 0.3;
  const std::unique_ptr<DriverArm> arm = MakeDriverArm("visp-viper850-sim", start);
  EXPECT_LT((arm->q() - start).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(VispArmTest, AJointDrivenToItsLimitIsAFaultThatStays) {
  const std::unique_ptr<DriverArm> arm = MakeDriverArm("visp-afma6-sim");
  sim::Vector6d twist = sim::Vector6d::Zero();
  twist(2) = arm->max_translation_speed();  // along e's z until a joint stops it
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (arm->fault().empty() && std::chrono::steady_clock::now() < give_up) {
    arm->SetEndEffectorTwist(twist);
    RunFor(*arm, 0.01);
  }
  ASSERT_FALSE(arm->fault().empty())
      << "no joint limit within 15 s, at q = " << arm->q().transpose();
  EXPECT_THAT(arm->fault(), HasSubstr("joint 3 reached its upper limit 0.4601"));
  const sim::Vector6d stopped_at = arm->q();
  arm->SetEndEffectorTwist(-twist);  // the driver obeys no more
  RunFor(*arm, 0.2);
  EXPECT_LT((arm->q() - stopped_at).cwiseAbs().maxCoeff(), 1e-9)
      << arm->q().transpose() << " / " << stopped_at.transpose();
  EXPECT_FALSE(arm->fault().empty());
}

TEST(VispArmTest, UnknownAndAbsentDriversNameTheAvailableOnes) {
  EXPECT_THAT(
      test::InputErrorMessage([] { RequireDriver("viper"); }),
      HasSubstr("unknown driver 'viper'; this build has visp-viper850-sim, visp-afma6-sim"));
  EXPECT_THAT(test::InputErrorMessage([] { MakeDriverArm("ur"); }),
              HasSubstr("--driver ur: a Universal Robots arm"));
}

}  // namespace
}  // namespace eyeloop::robot
