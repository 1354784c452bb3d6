#include "vision/aruco_grid_estimator.h"

#include "core/input_error.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"
#include "vision/aruco_textures.h"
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

ArucoGridOptions Board() {
  ArucoGridOptions options;
  options.markers_x = 5;
  options.markers_y = 4;
  options.marker_m = 0.03;
  options.separation_m = 0.008;
  options.dictionary = "6X6_50";
  return options;
}

Eigen::Vector3d BoardCentre(const ArucoGridOptions& options) {
  const double pitch = options.marker_m + options.separation_m;
  return {(options.markers_x * pitch - options.separation_m) / 2.0,
          (options.markers_y * pitch - options.separation_m) / 2.0, 0.0};
}

std::vector<Eigen::Vector3d> BoardOutline(const ArucoGridOptions& options) {
  const double pitch = options.marker_m + options.separation_m;
  const double x = options.markers_x * pitch;
  const double y = options.markers_y * pitch;
  return {{0, 0, 0}, {x, 0, 0}, {x, y, 0}, {0, y, 0}};
}

// cMo with the board centre `offset` from the optical axis at `depth`, turned by `spin` in its
// plane and tilted by `tilt` about a random in-plane axis.
Eigen::Isometry3d BoardPose(std::mt19937& rng, const ArucoGridOptions& options, double depth,
                            Eigen::Vector2d offset, double spin, double tilt) {
  return test::PlanePose(rng, BoardCentre(options), depth, offset, spin, tilt);
}

TEST(ArucoGridEstimatorTest, FrontalBoardHasOpenCvsFrameAndCornerOrder) {
  std::mt19937 rng(1);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const ArucoGridOptions options = Board();
  const Eigen::Isometry3d cMo = BoardPose(rng, options, 0.45, {0.0, 0.0}, 0.0, 0.0);
  const GrayImage image =
      test::RenderPlane(intrinsics, kWidth, kHeight, cMo, test::ArucoGridTexture(options), &rng);
  const TargetObservation observation = EstimateArucoGridPose(image, intrinsics, options);
  ASSERT_TRUE(observation.detected) << observation.reason;
  EXPECT_EQ(observation.image_points_px.size(), 80u);  // 20 markers x 4 corners
  // Marker corners are less sharp than a chessboard's saddles (0.22 px RMS here, against 0.05 px
  // for a ChArUco board's), and a frontal view is the weakest for the rotation.
  EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.3 * kDegree, 3e-4));
  // Marker 0's corners first: top-left at the origin, then top-right.
  EXPECT_LT(observation.model_points_o[0].norm(), 1e-12);
  EXPECT_LT((observation.model_points_o[1] - Eigen::Vector3d(0.03, 0.0, 0.0)).norm(), 1e-12);
  for (size_t k = 0; k < observation.image_points_px.size(); ++k) {
    EXPECT_LT((observation.image_points_px[k] -
               ProjectToPixel(intrinsics, cMo * observation.model_points_o[k]))
                  .norm(),
              0.5)
        << k;
  }
}

TEST(ArucoGridEstimatorTest, RecoversPosesAtAnyTurnAndFromAPartialView) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> spin(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, 45.0 * kDegree);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const ArucoGridOptions options = Board();
  for (int trial = 0; trial < 6;) {
    // Drawn one by one: the order of a call's arguments is unspecified (gcc and clang differ).
    const double turn = spin(rng);
    const double lean = tilt(rng);
    const Eigen::Isometry3d cMo = BoardPose(rng, options, 0.45, {0.0, 0.0}, turn, lean);
    if (!test::AllInImage(intrinsics, kWidth, kHeight, cMo, BoardOutline(options), 3.0)) continue;
    const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                              test::ArucoGridTexture(options), &rng, 2.0, 0.7, 2);
    const TargetObservation observation = EstimateArucoGridPose(image, intrinsics, options);
    ASSERT_TRUE(observation.detected) << "trial " << trial << ": " << observation.reason;
    EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.35 * kDegree, 1e-3)) << "trial " << trial;
    EXPECT_LT(observation.reprojection_rms_px, 0.6) << "trial " << trial;
    ++trial;
  }
  // Half the board out of the image.
  const Eigen::Isometry3d cMo = BoardPose(rng, options, 0.35, {0.1, 0.02}, 0.3, 0.3);
  const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                            test::ArucoGridTexture(options), &rng, 2.0, 0.7, 2);
  const TargetObservation partial = EstimateArucoGridPose(image, intrinsics, options);
  ASSERT_TRUE(partial.detected) << partial.reason;
  EXPECT_LT(partial.image_points_px.size(), 80u);
  EXPECT_TRUE(PosesNear(partial.cMo, cMo, 0.3 * kDegree, 1e-3));
}

TEST(ArucoGridEstimatorTest, ABoardFromAnotherFirstMarkerIsNotThisOne) {
  std::mt19937 rng(2);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  ArucoGridOptions other = Board();
  other.first_marker = 20;  // ids 20..39 printed
  const Eigen::Isometry3d cMo = BoardPose(rng, other, 0.45, {0.0, 0.0}, 0.2, 0.2);
  const GrayImage image =
      test::RenderPlane(intrinsics, kWidth, kHeight, cMo, test::ArucoGridTexture(other), &rng);
  const TargetObservation wrong = EstimateArucoGridPose(image, intrinsics, Board());
  EXPECT_FALSE(wrong.detected);
  EXPECT_NE(wrong.reason.find("0 markers of the 5x4 ArUco grid"), std::string::npos)
      << wrong.reason;
  const TargetObservation right = EstimateArucoGridPose(image, intrinsics, other);
  ASSERT_TRUE(right.detected) << right.reason;
  EXPECT_TRUE(PosesNear(right.cMo, cMo, 0.2 * kDegree, 1e-3));
}

TEST(ArucoGridEstimatorTest, BadOptionsThrow) {
  ArucoGridOptions options = Board();
  options.dictionary = "nope";
  EXPECT_THROW(CheckArucoGridOptions(options), InputError);
  options = Board();
  options.first_marker = 40;  // 40..59 of a 50-marker dictionary
  EXPECT_THROW(CheckArucoGridOptions(options), InputError);
  options = Board();
  options.separation_m = 0.0;
  EXPECT_THROW(CheckArucoGridOptions(options), InputError);
  options = Board();
  options.markers_x = 1;
  options.markers_y = 1;
  EXPECT_THROW(CheckArucoGridOptions(options), InputError);
  options = Board();
  options.min_markers = 0;
  EXPECT_THROW(CheckArucoGridOptions(options), InputError);
  EXPECT_NO_THROW(CheckArucoGridOptions(Board()));
}

}  // namespace
}  // namespace eyeloop::vision
