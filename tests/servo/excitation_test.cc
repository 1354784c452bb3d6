#include "core/units.h"
#include "servo/excitation.h"

#include "core/rotation.h"

#include <gtest/gtest.h>

namespace eyeloop::servo {
namespace {

TEST(ExcitationTest, TwoTurnsAboutTheCameraAxesThatKeepTheTagCentreInPlace) {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  cMo.linear() = cMo.linear() * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  cMo.translation() = Eigen::Vector3d(0.03, -0.02, 0.5);
  const std::vector<Goal> goals = ExcitationGoals(cMo, -15.0 * kDegree);
  ASSERT_EQ(goals.size(), 2u);
  EXPECT_EQ(goals[0].name, "excitation 1");
  EXPECT_EQ(goals[1].name, "excitation 2");
  const Eigen::Vector3d axes[2] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ()};
  for (int k = 0; k < 2; ++k) {
    // The tag's centre keeps its camera coordinates: it stays where it was in the image.
    EXPECT_LT((goals[k].cdMo.translation() - cMo.translation()).norm(), 1e-12);
    // The camera turned by 15 deg about its own x (then z) axis: c M cd = cMo * inv(cdMo).
    const Eigen::Matrix3d turn = cMo.linear() * goals[k].cdMo.linear().transpose();
    const Eigen::AngleAxisd angle_axis(turn);
    EXPECT_NEAR(angle_axis.angle(), 15.0 * kDegree, 1e-12);
    EXPECT_NEAR(std::abs(angle_axis.axis().dot(axes[k])), 1.0, 1e-12);
  }
}

TEST(ExcitationTest, ZeroAngleLeavesTheViewAsItIs) {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.translation() = Eigen::Vector3d(0.0, 0.0, 0.4);
  for (const Goal& goal : ExcitationGoals(cMo, 0.0)) {
    EXPECT_TRUE(goal.cdMo.isApprox(cMo, 1e-15));
  }
}

}  // namespace
}  // namespace eyeloop::servo
