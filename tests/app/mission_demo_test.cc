// The demo mission's helpers: the knocked camera of --initial-eMc-error (DisplacedHandEye) and
// the hand-eye error it is measured with, and the default mission.
#include "app/mission_demo.h"

#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eyeloop::app {
namespace {

const Eigen::Isometry3d keMc = test::Pose(test::Rot(1.4, {0.1, 0.2, 1.0}), {0.046, -0.021, 0.09});

TEST(MissionDemoTest, DisplacedHandEyeIsOffByWhatWasAsked) {
  for (const std::uint32_t seed : {1u, 2u, 77u}) {
    for (const auto& [degrees, millimetres] :
         {std::pair{5.0, 20.0}, std::pair{0.5, 0.0}, std::pair{0.0, 3.0}, std::pair{170.0, 1.0}}) {
      const Eigen::Isometry3d displaced = DisplacedHandEye(keMc, degrees, millimetres, seed);
      const HandEyeError error = HandEyeErrorAgainst(displaced, keMc);
      EXPECT_NEAR(error.rotation_deg, degrees, 1e-9) << seed << " " << degrees;
      EXPECT_NEAR(error.translation_m, 1e-3 * millimetres, 1e-12) << seed << " " << millimetres;
      // Still a rigid transform.
      EXPECT_NEAR((displaced.linear().transpose() * displaced.linear() -
                   Eigen::Matrix3d::Identity()).norm(),
                  0.0, 1e-12);
    }
  }
}

TEST(MissionDemoTest, DisplacedHandEyeIsTheSameForASeedAndDiffersAcrossSeeds) {
  const Eigen::Isometry3d a = DisplacedHandEye(keMc, 5.0, 20.0, 1);
  const Eigen::Isometry3d b = DisplacedHandEye(keMc, 5.0, 20.0, 1);
  const Eigen::Isometry3d c = DisplacedHandEye(keMc, 5.0, 20.0, 2);
  EXPECT_TRUE(a.isApprox(b, 0.0));
  EXPECT_FALSE(a.isApprox(c, 1e-6));
  // No displacement: the transform itself.
  EXPECT_TRUE(DisplacedHandEye(keMc, 0.0, 0.0, 1).isApprox(keMc, 1e-15));
}

TEST(MissionDemoTest, HandEyeErrorOfATransformAgainstItselfIsZero) {
  const HandEyeError none = HandEyeErrorAgainst(keMc, keMc);
  EXPECT_NEAR(none.rotation_deg, 0.0, 1e-6);
  EXPECT_EQ(none.translation_m, 0.0);
}

TEST(MissionDemoTest, DefaultMissionEndsAtTheNominalView) {
  const std::vector<servo::Goal> mission = DefaultDemoMission();
  ASSERT_EQ(mission.size(), 3u);
  EXPECT_EQ(mission.back().name, "nominal view");
  // The tag centred 0.5 m ahead, facing the camera (its z against the optical axis).
  EXPECT_TRUE(mission.back().cdMo.translation().isApprox(Eigen::Vector3d(0.0, 0.0, 0.5)));
  EXPECT_NEAR(mission.back().cdMo.linear()(2, 2), -1.0, 1e-15);
}

}  // namespace
}  // namespace eyeloop::app
