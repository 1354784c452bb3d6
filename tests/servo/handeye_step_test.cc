#include "servo/handeye_step.h"

#include "core/rotation.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eyeloop::servo {
namespace {

Eigen::Isometry3d Pose(const Eigen::Vector3d& rotation_vector, const Eigen::Vector3d& t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = eyeloop::RotationExp(rotation_vector);
  pose.translation() = t;
  return pose;
}

TEST(HandEyeStepTest, ANearTargetIsReachedInOneStep) {
  const Eigen::Isometry3d current = Pose({0.1, 0.2, -0.3}, {0.05, -0.02, 0.09});
  const Eigen::Isometry3d target = current * Pose({0.001, 0, 0}, {0.0005, 0, 0});
  EXPECT_TRUE(test::PosesNear(BoundedHandEyeStep(current, target, 1 * kDegree, 0.002), target,
                              1e-12, 1e-12));
}

TEST(HandEyeStepTest, AFarTargetIsApproachedByTheBoundAlongTheWay) {
  const Eigen::Isometry3d current = Pose({0.1, 0.2, -0.3}, {0.05, -0.02, 0.09});
  Eigen::Isometry3d target = current;
  target.linear() = current.linear() * eyeloop::RotationExp(Eigen::Vector3d(0, 10 * kDegree, 0));
  target.translation() += Eigen::Vector3d(0.001, 0.0, 0.0);
  const Eigen::Isometry3d step = BoundedHandEyeStep(current, target, 1 * kDegree, 0.002);
  EXPECT_NEAR(eyeloop::RotationAngle(current.linear().transpose() * step.linear()), 1 * kDegree,
              1e-12);
  // The translation moved by the same fraction (a tenth) of its way.
  EXPECT_NEAR((step.translation() - current.translation()).norm(), 1e-4, 1e-12);
  // Repeated steps arrive.
  Eigen::Isometry3d approach = current;
  for (int k = 0; k < 10; ++k) approach = BoundedHandEyeStep(approach, target, 1 * kDegree, 0.002);
  EXPECT_TRUE(test::PosesNear(approach, target, 1e-9, 1e-12));
}

TEST(HandEyeStepTest, TheTranslationBoundLimitsTooAndKeepsTheDirection) {
  const Eigen::Isometry3d current = Pose({0, 0, 0}, {0, 0, 0});
  const Eigen::Isometry3d target = Pose({0, 0, 0.001}, {0.03, 0.04, 0});
  const Eigen::Isometry3d step = BoundedHandEyeStep(current, target, 1 * kDegree, 0.005);
  EXPECT_TRUE(test::MatricesNear(step.translation(), Eigen::Vector3d(0.003, 0.004, 0), 1e-12));
  EXPECT_NEAR(eyeloop::RotationAngle(step.linear()), 0.0001, 1e-12);
}

}  // namespace
}  // namespace eyeloop::servo
