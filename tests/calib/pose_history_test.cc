#include "calib/pose_history.h"

#include "core/rotation.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

namespace eyeloop::calib {
namespace {

// A constant screw motion: the pose at time t (s) of a body moving with twist (v, w) in its own
// frame from `start`.
Eigen::Isometry3d ScrewAt(const Eigen::Isometry3d& start, double t) {
  const Eigen::Vector3d w(0.2, -0.4, 0.3), v(0.05, 0.02, -0.03);
  // Integrated finely: the exact exponential of the constant body twist.
  Eigen::Isometry3d pose = start;
  const int steps = 2000;
  for (int k = 0; k < steps; ++k) {
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = eyeloop::RotationExp(w * t / steps);
    step.translation() = v * t / steps;
    pose = pose * step;
  }
  return pose;
}

Eigen::Isometry3d Start() {
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.linear() = eyeloop::RotationExp(Eigen::Vector3d(0.3, 0.1, -1.2));
  start.translation() = Eigen::Vector3d(0.6, -0.1, 0.4);
  return start;
}

TEST(PoseHistoryTest, InterpolationFollowsAConstantScrewMotionExactly) {
  const Eigen::Isometry3d a = ScrewAt(Start(), 0.0), b = ScrewAt(Start(), 0.5);
  for (const double s : {0.0, 0.25, 0.5, 1.0, 1.2}) {
    EXPECT_TRUE(test::PosesNear(InterpolatePose(a, b, s), ScrewAt(Start(), 0.5 * s), 1e-6, 1e-6))
        << "s = " << s;
  }
}

TEST(PoseHistoryTest, ThePoseAtAnImageTimeIsBetweenTheStatesAroundIt) {
  PoseHistory history;
  for (int k = 0; k <= 20; ++k) history.Add(1'000'000 + 5'000 * k, ScrewAt(Start(), 0.005 * k));
  // An image at 1.0333 s, between the states at 1.030 and 1.035 s.
  const auto pose = history.At(1'033'333);
  ASSERT_TRUE(pose.has_value());
  EXPECT_TRUE(test::PosesNear(*pose, ScrewAt(Start(), 0.033333), 1e-7, 1e-7));
  // Slightly after the newest: extrapolated; far after or before the oldest: unknown.
  ASSERT_TRUE(history.At(1'104'000).has_value());
  EXPECT_TRUE(test::PosesNear(*history.At(1'104'000), ScrewAt(Start(), 0.104), 1e-7, 1e-7));
  EXPECT_FALSE(history.At(1'120'000).has_value());
  EXPECT_FALSE(history.At(999'000).has_value());
}

TEST(PoseHistoryTest, ARestartedRobotClearsTheHistoryAndTheWindowIsBounded) {
  PoseHistory history(10);
  for (int k = 0; k < 30; ++k) history.Add(1'000'000 + 5'000 * k, Start());
  EXPECT_EQ(history.size(), 10u);
  EXPECT_FALSE(history.At(1'000'000).has_value());  // fell out of the window
  history.Add(1'000'000, Start());                  // the clock went back
  EXPECT_EQ(history.size(), 1u);
  EXPECT_FALSE(history.At(1'000'000).has_value());  // one state is not enough
}

}  // namespace
}  // namespace eyeloop::calib
