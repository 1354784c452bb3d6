#include "vision/charuco_estimator.h"

#include "core/input_error.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"
#include "vision/aruco_textures.h"
#include "vision/synthetic_camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

namespace eyeloop::vision {
namespace {

using test::CharucoLayout;
using test::CharucoTexture;
using test::kHeight;
using test::kWidth;
using test::PosesNear;
using test::TestIntrinsics;

CharucoOptions Board() { return test::SevenByFiveCharuco(); }

Eigen::Vector3d BoardCentre(const CharucoOptions& options) {
  return {options.squares_x * options.square_m / 2.0, options.squares_y * options.square_m / 2.0,
          0.0};
}

std::vector<Eigen::Vector3d> BoardOutline(const CharucoOptions& options) {
  const double x = options.squares_x * options.square_m;
  const double y = options.squares_y * options.square_m;
  return {{0, 0, 0}, {x, 0, 0}, {x, y, 0}, {0, y, 0}};
}

// cMo with the board centre `offset` from the optical axis at `depth`, turned by `spin` in its
// plane and tilted by `tilt` about a random in-plane axis.
Eigen::Isometry3d BoardPose(std::mt19937& rng, const CharucoOptions& options, double depth,
                            Eigen::Vector2d offset, double spin, double tilt) {
  return test::PlanePose(rng, BoardCentre(options), depth, offset, spin, tilt);
}

TEST(CharucoEstimatorTest, FrontalBoardHasOpenCvsFrame) {
  std::mt19937 rng(1);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const CharucoOptions options = Board();
  // Frame o with z into the board, seen frontally: x along the image's u, y along v.
  const Eigen::Isometry3d cMo = BoardPose(rng, options, 0.45, {0.0, 0.0}, 0.0, 0.0);
  const GrayImage image =
      test::RenderPlane(intrinsics, kWidth, kHeight, cMo, CharucoTexture(options), &rng);
  const TargetObservation observation = EstimateCharucoPose(image, intrinsics, options);
  ASSERT_TRUE(observation.detected) << observation.reason;
  EXPECT_EQ(observation.image_points_px.size(), 24u);  // all (7 - 1) x (5 - 1) inner corners
  EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.2 * kDegree, 3e-4));
  // The first corner, id 0, is the inner corner nearest the board's top-left outer corner.
  EXPECT_LT((observation.model_points_o[0] - Eigen::Vector3d(0.03, 0.03, 0.0)).norm(), 1e-12);
  EXPECT_LT((observation.image_points_px[0] -
             ProjectToPixel(intrinsics, cMo * Eigen::Vector3d(0.03, 0.03, 0.0)))
                .norm(),
            0.1);
}

// The markers fix the board's frame whatever its turn in the image: any spin, tilts to 45 deg.
TEST(CharucoEstimatorTest, RecoversPosesAtAnyTurnWithinAMillimetreAndAThirdOfADegree) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> spin(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, 45.0 * kDegree);
  std::uniform_real_distribution<double> depth(0.4, 0.55);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const CharucoOptions options = Board();
  for (int trial = 0; trial < 8;) {
    // Drawn one by one: the order of a call's arguments is unspecified (gcc and clang differ).
    const double z = depth(rng);
    const double turn = spin(rng);
    const double lean = tilt(rng);
    const Eigen::Isometry3d cMo = BoardPose(rng, options, z, {0.0, 0.0}, turn, lean);
    if (!test::AllInImage(intrinsics, kWidth, kHeight, cMo, BoardOutline(options), 3.0)) continue;
    const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                              CharucoTexture(options), &rng, 2.0, 0.7, 2);
    const TargetObservation observation = EstimateCharucoPose(image, intrinsics, options);
    ASSERT_TRUE(observation.detected) << "trial " << trial << ": " << observation.reason;
    EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.35 * kDegree, 1e-3)) << "trial " << trial;
    EXPECT_LT(observation.reprojection_rms_px, 0.25) << "trial " << trial;
    // OpenCV 4.6's ChArUco corners lie 0.5 px right of and below the truth; eyeloop's do not.
    Eigen::Vector2d mean_offset = Eigen::Vector2d::Zero();
    for (size_t k = 0; k < observation.image_points_px.size(); ++k) {
      mean_offset += observation.image_points_px[k] -
                     ProjectToPixel(intrinsics, cMo * observation.model_points_o[k]);
    }
    mean_offset /= static_cast<double>(observation.image_points_px.size());
    EXPECT_LT(mean_offset.norm(), 0.15) << "trial " << trial;  // 0.5 with OpenCV's corners
    ++trial;
  }
}

// Half the board out of the image: a pose from the corners seen, in the same frame.
TEST(CharucoEstimatorTest, APartialViewGivesThePoseFromTheCornersSeen) {
  std::mt19937 rng(5);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const CharucoOptions options = Board();
  const Eigen::Isometry3d cMo = BoardPose(rng, options, 0.35, {0.12, 0.03}, 0.4, 20.0 * kDegree);
  const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                            CharucoTexture(options), &rng, 2.0, 0.7, 2);
  const TargetObservation observation = EstimateCharucoPose(image, intrinsics, options);
  ASSERT_TRUE(observation.detected) << observation.reason;
  EXPECT_LT(observation.image_points_px.size(), 20u);
  EXPECT_GE(observation.image_points_px.size(), 6u);
  EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.3 * kDegree, 1e-3));
  std::cout << "partial view: " << observation.image_points_px.size() << " of 24 corners\n";
}

TEST(CharucoEstimatorTest, RecoversPosesThroughRadialTangentialDistortion) {
  std::mt19937 rng(21);
  CameraIntrinsics intrinsics = TestIntrinsics();
  intrinsics.distortion.model = DistortionModel::kRadialTangential;
  intrinsics.distortion.coefficients = {-0.3, 0.1, 0.001, -0.0005, 0.0};
  const CharucoOptions options = Board();
  for (const double spin : {0.3, 2.0}) {
    const Eigen::Isometry3d cMo = BoardPose(rng, options, 0.5, {0.0, 0.0}, spin, 30.0 * kDegree);
    const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                              CharucoTexture(options), &rng, 2.0, 0.7, 2);
    const TargetObservation observation = EstimateCharucoPose(image, intrinsics, options);
    ASSERT_TRUE(observation.detected) << observation.reason;
    EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.2 * kDegree, 1e-3)) << spin;
  }
}

// A board with an even number of rows in OpenCV 4.5's layout (the top-left square light): with
// the default layout its corners do not fit and no pose is claimed; with legacy_layout the pose
// is right. A board with an odd number of rows is the same in both layouts.
TEST(CharucoEstimatorTest, TheLegacyLayoutIsReadWithItsOptionAndRefusedWithout) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> spin(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, 40.0 * kDegree);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  CharucoOptions options = Board();
  options.squares_y = 6;
  CharucoOptions legacy = options;
  legacy.legacy_layout = true;
  for (int trial = 0; trial < 4;) {
    const double turn = spin(rng);
    const double lean = tilt(rng);
    const Eigen::Isometry3d cMo = BoardPose(rng, options, 0.5, {0.0, 0.0}, turn, lean);
    if (!test::AllInImage(intrinsics, kWidth, kHeight, cMo, BoardOutline(options), 3.0)) continue;
    ++trial;
    const GrayImage old_board =
        test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                          CharucoTexture(options, CharucoLayout::kLegacy), &rng, 2.0, 0.7, 2);
    const TargetObservation refused = EstimateCharucoPose(old_board, intrinsics, options);
    EXPECT_FALSE(refused.detected) << "trial " << trial;
    EXPECT_NE(refused.reason.find("legacy layout"), std::string::npos) << refused.reason;
    const TargetObservation read = EstimateCharucoPose(old_board, intrinsics, legacy);
    ASSERT_TRUE(read.detected) << "trial " << trial << ": " << read.reason;
    EXPECT_TRUE(PosesNear(read.cMo, cMo, 0.35 * kDegree, 1e-3)) << "trial " << trial;
    EXPECT_EQ(read.image_points_px.size(), 30u);
  }
  // Odd rows: one layout.
  const Eigen::Isometry3d cMo = BoardPose(rng, Board(), 0.45, {0.0, 0.0}, 0.5, 0.2);
  CharucoOptions odd_legacy = Board();
  odd_legacy.legacy_layout = true;
  const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                            CharucoTexture(Board(), CharucoLayout::kLegacy), &rng);
  const TargetObservation odd = EstimateCharucoPose(image, intrinsics, odd_legacy);
  ASSERT_TRUE(odd.detected) << odd.reason;
  EXPECT_TRUE(PosesNear(odd.cMo, cMo, 0.35 * kDegree, 1e-3));
}

TEST(CharucoEstimatorTest, TooFewCornersOrNoBoardIsNotDetectedWithAReason) {
  std::mt19937 rng(3);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const GrayImage blank = test::RenderPlane(
      intrinsics, kWidth, kHeight, Eigen::Isometry3d::Identity(),
      [](double, double) { return test::kLight; }, &rng);
  const TargetObservation none = EstimateCharucoPose(blank, intrinsics, Board());
  EXPECT_FALSE(none.detected);
  EXPECT_NE(none.reason.find("no marker"), std::string::npos) << none.reason;

  CharucoOptions demanding = Board();
  demanding.min_corners = 25;  // more than the board has
  const Eigen::Isometry3d cMo = BoardPose(rng, demanding, 0.45, {0.0, 0.0}, 0.0, 0.0);
  const GrayImage image =
      test::RenderPlane(intrinsics, kWidth, kHeight, cMo, CharucoTexture(demanding), &rng);
  const TargetObservation few = EstimateCharucoPose(image, intrinsics, demanding);
  EXPECT_FALSE(few.detected);
  EXPECT_NE(few.reason.find("fewer than 25"), std::string::npos) << few.reason;
}

TEST(CharucoEstimatorTest, BadOptionsThrowNamingTheProblem) {
  std::mt19937 rng(4);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const GrayImage blank = test::RenderPlane(
      intrinsics, kWidth, kHeight, Eigen::Isometry3d::Identity(),
      [](double, double) { return test::kLight; }, &rng);
  const auto message = [&](CharucoOptions options) {
    try {
      EstimateCharucoPose(blank, intrinsics, options);
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  CharucoOptions options = Board();
  options.dictionary = "6x6_12";
  EXPECT_NE(message(options).find("unknown ArUco dictionary '6x6_12'"), std::string::npos);
  options = Board();
  options.marker_m = 0.03;
  EXPECT_NE(message(options).find("0 < marker size < square size"), std::string::npos);
  options = Board();
  options.squares_x = 20;
  options.squares_y = 20;  // 200 markers
  EXPECT_NE(message(options).find("more than the 100 of ArUco dictionary 5X5_100"),
            std::string::npos);
  options = Board();
  options.min_corners = 3;
  EXPECT_NE(message(options).find("at least 4 corners"), std::string::npos);
  options = Board();
  options.dictionary = "DICT_apriltag_36h11";
  EXPECT_EQ(message(options), "no error");
}

}  // namespace
}  // namespace eyeloop::vision
