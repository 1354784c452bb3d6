#include "vision/apriltag_grid_estimator.h"

#include "core/input_error.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"
#include "vision/synthetic_camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace eyeloop::vision {
namespace {

using test::kHeight;
using test::kWidth;
using test::PosesNear;
using test::TestIntrinsics;

AprilTagGridOptions Grid() {
  AprilTagGridOptions options;
  options.cols = 4;
  options.rows = 3;
  options.tag_size_m = 0.04;
  options.spacing_m = 0.06;
  options.first_id = 5;
  return options;
}

// The grid as printed (sim::PrintedAprilTagGrid).
test::PlaneTexture GridTexture(const AprilTagGridOptions& grid) {
  return test::TextureOf(sim::PrintedAprilTagGrid(grid));
}

// cMo with the grid's centre `offset` from the optical axis at `depth`, seen from the front
// (o's x along the image's u, y up, z towards the camera), turned by `spin` and tilted by `tilt`.
Eigen::Isometry3d GridPose(std::mt19937& rng, const AprilTagGridOptions& grid, double depth,
                           Eigen::Vector2d offset, double spin, double tilt) {
  const Eigen::Vector3d o_centre((grid.cols - 1) * grid.spacing_m / 2.0,
                                 -(grid.rows - 1) * grid.spacing_m / 2.0, 0.0);
  return test::PlanePose(rng, o_centre, depth, offset, spin, tilt,
                         Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal());
}

std::vector<Eigen::Vector3d> GridOutline(const AprilTagGridOptions& grid) {
  const double s = grid.spacing_m;
  return {{-s / 2, s / 2, 0},
          {(grid.cols - 0.5) * s, s / 2, 0},
          {(grid.cols - 0.5) * s, -(grid.rows - 0.5) * s, 0},
          {-s / 2, -(grid.rows - 0.5) * s, 0}};
}

TEST(AprilTagGridEstimatorTest, OnePoseFromEveryTagInTheFirstTagsFrame) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> spin(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, 45.0 * kDegree);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const AprilTagGridOptions grid = Grid();
  AprilTagGridEstimator estimator(grid);
  for (int trial = 0; trial < 5;) {
    // Drawn one by one: the order of a call's arguments is unspecified (gcc and clang differ).
    const double turn = spin(rng);
    const double lean = tilt(rng);
    const Eigen::Isometry3d cMo = GridPose(rng, grid, 0.5, {0.0, 0.0}, turn, lean);
    if (!test::AllInImage(intrinsics, kWidth, kHeight, cMo, GridOutline(grid), 3.0)) continue;
    const GrayImage image =
        test::RenderPlane(intrinsics, kWidth, kHeight, cMo, GridTexture(grid), &rng, 2.0, 0.7, 2);
    const TargetObservation observation = estimator.Estimate(image, intrinsics);
    ASSERT_TRUE(observation.detected) << "trial " << trial << ": " << observation.reason;
    EXPECT_EQ(observation.image_points_px.size(), 48u) << "trial " << trial;
    EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.15 * kDegree, 1e-3)) << "trial " << trial;
    EXPECT_LT(observation.reprojection_rms_px, 0.3) << "trial " << trial;
    ++trial;
  }
}

TEST(AprilTagGridEstimatorTest, APartialViewAndForeignTags) {
  std::mt19937 rng(4);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const AprilTagGridOptions grid = Grid();
  // The grid's right half out of the image, and a tag of another id on the page.
  const Eigen::Isometry3d cMo = GridPose(rng, grid, 0.4, {0.12, 0.0}, 0.2, 0.3);
  const test::PlaneTexture texture = test::AprilTagTexture(100, grid.tag_size_m, -grid.spacing_m,
                                                           -grid.spacing_m, 1, GridTexture(grid));
  const GrayImage image =
      test::RenderPlane(intrinsics, kWidth, kHeight, cMo, texture, &rng, 2.0, 0.7, 2);
  AprilTagGridEstimator estimator(grid);
  const TargetObservation observation = estimator.Estimate(image, intrinsics);
  ASSERT_TRUE(observation.detected) << observation.reason;
  EXPECT_LT(observation.image_points_px.size(), 48u);
  EXPECT_GE(observation.image_points_px.size(), 8u);
  EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.3 * kDegree, 1e-3));

  AprilTagGridOptions other = grid;
  other.first_id = 200;  // no tag of this grid printed
  AprilTagGridEstimator wrong(other);
  const TargetObservation none = wrong.Estimate(image, intrinsics);
  EXPECT_FALSE(none.detected);
  EXPECT_NE(none.reason.find("0 tags of the 4x3 AprilTag grid (ids 200..211)"), std::string::npos)
      << none.reason;
}

TEST(AprilTagGridEstimatorTest, BadOptionsThrow) {
  AprilTagGridOptions options = Grid();
  options.spacing_m = 0.03;  // smaller than a tag
  EXPECT_THROW(CheckAprilTagGridOptions(options), InputError);
  options = Grid();
  options.first_id = 580;  // 580..591
  EXPECT_THROW(CheckAprilTagGridOptions(options), InputError);
  options = Grid();
  options.cols = options.rows = 1;
  EXPECT_THROW(CheckAprilTagGridOptions(options), InputError);
  options = Grid();
  options.tag_size_m = 1e-300;
  EXPECT_THROW(AprilTagGridEstimator{options}, InputError);
  EXPECT_NO_THROW(CheckAprilTagGridOptions(Grid()));
}

}  // namespace
}  // namespace eyeloop::vision
