// vision/apriltag_bundle_estimator.h: one pose from tags of several sizes, placed and turned
// anywhere on one plane, on rendered images; partial views; the layouts it refuses.
#include "vision/apriltag_bundle_estimator.h"

#include "core/input_error.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"
#include "vision/synthetic_camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace eyeloop::vision {
namespace {

using test::kHeight;
using test::kWidth;
using test::PosesNear;
using test::TestIntrinsics;

// Three tags of three sizes, turned by 0, 30 and -45 degrees.
AprilTagBundleOptions Bundle() {
  AprilTagBundleOptions options;
  options.tags = {{10, 0.05, {0.0, 0.0}, 0.0},
                  {20, 0.03, {0.09, 0.03}, 30.0 * kDegree},
                  {30, 0.04, {-0.02, -0.08}, -45.0 * kDegree}};
  return options;
}

// The bundle as printed (sim::PrintedAprilTagBundle).
test::PlaneTexture BundleTexture(const AprilTagBundleOptions& bundle) {
  return test::TextureOf(sim::PrintedAprilTagBundle(bundle));
}

// The bundle's middle 0.5 m ahead, seen from the front (o's x along u, y up, z towards the
// camera), turned by `spin` and tilted by `tilt`.
Eigen::Isometry3d BundlePose(std::mt19937& rng, double depth, double spin, double tilt) {
  return test::PlanePose(rng, Eigen::Vector3d(0.02, -0.02, 0.0), depth, {0.0, 0.0}, spin, tilt,
                         Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal());
}

TEST(AprilTagBundleEstimatorTest, OnePoseFromTagsOfSeveralSizesAndAngles) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> spin(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, 40.0 * kDegree);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const AprilTagBundleOptions bundle = Bundle();
  AprilTagBundleEstimator estimator(bundle);
  for (int trial = 0; trial < 4; ++trial) {
    // Drawn one by one: the order of a call's arguments is unspecified (gcc and clang differ).
    const double turn = spin(rng);
    const double lean = tilt(rng);
    const Eigen::Isometry3d cMo = BundlePose(rng, 0.45, turn, lean);
    const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                              BundleTexture(bundle), &rng, 2.0, 0.7, 2);
    const TargetObservation observation = estimator.Estimate(image, intrinsics);
    ASSERT_TRUE(observation.detected) << "trial " << trial << ": " << observation.reason;
    EXPECT_EQ(observation.image_points_px.size(), 12u) << "trial " << trial;
    // 12 corners over 0.2 m at 0.45 m, tilted up to 40 degrees (the 4x3 grid's 48 corners over
    // 0.24 m hold 0.15 degrees).
    EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.5 * kDegree, 1e-3)) << "trial " << trial;
    EXPECT_LT(observation.reprojection_rms_px, 0.3) << "trial " << trial;
  }
}

TEST(AprilTagBundleEstimatorTest, TwoTagsOfThreeGiveAPoseAndOneDoesNot) {
  std::mt19937 rng(6);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  AprilTagBundleOptions bundle = Bundle();
  // Tag 30 not printed: two of the bundle's three tags seen.
  AprilTagBundleOptions printed = bundle;
  printed.tags.pop_back();
  const Eigen::Isometry3d cMo = BundlePose(rng, 0.45, 0.3, 0.2);
  const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                            BundleTexture(printed), &rng, 2.0, 0.7, 2);
  AprilTagBundleEstimator estimator(bundle);
  const TargetObservation observation = estimator.Estimate(image, intrinsics);
  ASSERT_TRUE(observation.detected) << observation.reason;
  EXPECT_EQ(observation.image_points_px.size(), 8u);
  EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.5 * kDegree, 2e-3));
  bundle.min_tags = 3;
  AprilTagBundleEstimator strict(bundle);
  const TargetObservation none = strict.Estimate(image, intrinsics);
  EXPECT_FALSE(none.detected);
  EXPECT_THAT(none.reason, testing::HasSubstr("2 tags of the AprilTag bundle found, fewer than 3"));
}

TEST(AprilTagBundleEstimatorTest, LayoutsThatCannotBeAreRefusedNamingTheTag) {
  const auto refusal = [](const AprilTagBundleOptions& options) {
    try {
      CheckAprilTagBundleOptions(options);
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  AprilTagBundleOptions options = Bundle();
  EXPECT_EQ(refusal(options), "accepted");
  options.tags[1].id = 10;
  EXPECT_THAT(refusal(options), testing::HasSubstr("tag 10 is given twice"));
  options = Bundle();
  options.tags[2].centre_m = {0.01, 0.01};
  EXPECT_THAT(refusal(options), testing::HasSubstr("tag 10 and tag 30 overlap"));
  options = Bundle();
  options.tags[0].id = 587;
  EXPECT_THAT(refusal(options), testing::HasSubstr("tag 587 is beyond 36h11's 0..586"));
  options = Bundle();
  options.tags[1].size_m = 0.0;
  EXPECT_THAT(refusal(options), testing::HasSubstr("tag 20 has size 0 m"));
  options = Bundle();
  options.tags[1].angle_rad = NAN;
  EXPECT_THAT(refusal(options), testing::HasSubstr("tag 20 has a centre"));
  options = Bundle();
  options.tags.resize(1);
  EXPECT_THAT(refusal(options), testing::HasSubstr("at least 2 tags"));
}

}  // namespace
}  // namespace eyeloop::vision
