#include "vision/planar_target_pose.h"

#include "core/units.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <random>

namespace eyeloop::vision {
namespace {

using test::PosesNear;

struct Scene {
  CameraIntrinsics intrinsics = MakeIntrinsicsWithoutDistortion(600.0, 602.0, 321.5, 238.7);
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> model;
  std::vector<Eigen::Vector2d> image;
};

// A 6x5 grid of points 3 cm apart, tilted 25 deg, 0.5 m away, imaged with 0.1 px of noise.
Scene GridScene(std::mt19937& rng) {
  Scene scene;
  scene.cMo.linear() =
      Eigen::AngleAxisd(25.0 * kDegree, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  scene.cMo.translation() = Eigen::Vector3d(-0.07, -0.05, 0.5);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int j = 0; j < 5; ++j) {
    for (int i = 0; i < 6; ++i) {
      scene.model.emplace_back(0.03 * i, 0.03 * j, 0.0);
      const Eigen::Vector2d error{noise(rng), noise(rng)};  // braced: drawn left to right
      scene.image.push_back(ProjectToPixel(scene.intrinsics, scene.cMo * scene.model.back()) +
                            error);
    }
  }
  return scene;
}

TEST(PlanarTargetPoseTest, RecoversThePoseOfCleanPoints) {
  std::mt19937 rng(1);
  const Scene scene = GridScene(rng);
  const TargetObservation observation =
      EstimatePlanarTargetPose(scene.intrinsics, scene.model, scene.image, "grid");
  ASSERT_TRUE(observation.detected) << observation.reason;
  EXPECT_TRUE(PosesNear(observation.cMo, scene.cMo, 0.25 * kDegree, 6e-4));
  EXPECT_LT(observation.reprojection_rms_px, 0.2);
  EXPECT_EQ(observation.rejected_points, 0);
}

TEST(PlanarTargetPoseTest, LeavesOutMisplacedPointsAndSolvesFromTheRest) {
  std::mt19937 rng(2);
  Scene scene = GridScene(rng);
  scene.image[7] += Eigen::Vector2d(6.0, -3.0);  // a corner placed a few pixels off
  scene.image[22] += Eigen::Vector2d(-2.5, 2.0);
  const TargetObservation plain =
      EstimatePlanarTargetPose(scene.intrinsics, scene.model, scene.image, "grid");
  ASSERT_TRUE(plain.detected);
  EXPECT_GT(plain.reprojection_rms_px, 0.8);  // the outliers pull the plain fit

  const TargetObservation robust =
      EstimatePlanarTargetPose(scene.intrinsics, scene.model, scene.image, "grid", {});
  ASSERT_TRUE(robust.detected) << robust.reason;
  EXPECT_EQ(robust.rejected_points, 2);
  EXPECT_EQ(robust.image_points_px.size(), 28u);
  EXPECT_TRUE(PosesNear(robust.cMo, scene.cMo, 0.25 * kDegree, 6e-4));
  EXPECT_LT(robust.reprojection_rms_px, 0.2);
}

TEST(PlanarTargetPoseTest, TooFewPointsLeftIsNotDetected) {
  std::mt19937 rng(3);
  Scene scene = GridScene(rng);
  scene.image[3] += Eigen::Vector2d(8.0, 0.0);
  OutlierRejection rejection;
  rejection.min_points = 30;  // every point needed
  const TargetObservation observation =
      EstimatePlanarTargetPose(scene.intrinsics, scene.model, scene.image, "grid", rejection);
  EXPECT_FALSE(observation.detected);
  EXPECT_NE(observation.reason.find("only 29 of the 30 grid points fit one pose"),
            std::string::npos)
      << observation.reason;
}

TEST(PlanarTargetPoseTest, FewerThanFourPointsOrUnmatchedListsAreNotDetected) {
  std::mt19937 rng(4);
  const Scene scene = GridScene(rng);
  const std::vector<Eigen::Vector3d> three(scene.model.begin(), scene.model.begin() + 3);
  const std::vector<Eigen::Vector2d> three_px(scene.image.begin(), scene.image.begin() + 3);
  EXPECT_FALSE(EstimatePlanarTargetPose(scene.intrinsics, three, three_px, "grid").detected);
  EXPECT_FALSE(
      EstimatePlanarTargetPose(scene.intrinsics, scene.model, three_px, "grid", {}).detected);
}

}  // namespace
}  // namespace eyeloop::vision
