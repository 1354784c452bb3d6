#include "vision/apriltag_estimator.h"

#include "core/input_error.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"
#include "vision/synthetic_camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <string>

namespace eyeloop::vision {
namespace {

using test::kHeight;
using test::kWidth;
using test::PosesNear;
using test::TestIntrinsics;

// Looking straight at an upright tag: x_o -> x_c, y_o (up on the tag) -> -y_c, z_o -> -z_c.
Eigen::Matrix3d FrontalTagRotation() { return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal(); }

// cMo with the tag centre near the image centre at depth 0.45..0.55 m, tilted up to
// `max_tilt` rad and turned by any angle in its plane; the tag and its card inside the image.
Eigen::Isometry3d RandomTagPose(std::mt19937& rng, const CameraIntrinsics& intrinsics,
                                double tag_size, double max_tilt) {
  std::uniform_real_distribution<double> depth(0.45, 0.55);
  std::uniform_real_distribution<double> offset_px(-80.0, 80.0);
  std::uniform_real_distribution<double> spin(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, max_tilt);
  const double card = tag_size / 2.0 * (14.0 / 8.0);  // black border + white cells + card
  const std::vector<Eigen::Vector3d> outline = {
      {-card, -card, 0}, {card, -card, 0}, {card, card, 0}, {-card, card, 0}};
  for (;;) {
    Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
    const Eigen::Matrix3d spun =
        FrontalTagRotation() *
        Eigen::AngleAxisd(spin(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    cMo.linear() = spun * test::TiltAboutRandomInPlaneAxis(rng, tilt(rng));
    const double z = depth(rng);
    cMo.translation() =
        z * Eigen::Vector3d{offset_px(rng) / intrinsics.px, offset_px(rng) / intrinsics.py, 1.0};
    if (test::AllInImage(intrinsics, kWidth, kHeight, cMo, outline, 5.0)) return cMo;
  }
}

TEST(AprilTagEstimatorTest, FrontalTagHasTheDocumentedFrameAndCornerOrder) {
  std::mt19937 rng(7);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const double tag_size = 0.1;
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = FrontalTagRotation();
  cMo.translation() = Eigen::Vector3d(0.01, -0.02, 0.5);
  const GrayImage image =
      test::RenderPlane(intrinsics, kWidth, kHeight, cMo, test::AprilTagTexture(3, tag_size), &rng);
  AprilTagOptions options;
  options.tag_size_m = tag_size;
  const TargetObservation observation = EstimateAprilTagPose(image, intrinsics, options);
  ASSERT_TRUE(observation.detected) << observation.reason;
  EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.2 * kDegree, 1e-3));
  // Corner 0 is the bottom-left corner of the upright tag: left of and below the centre.
  ASSERT_EQ(observation.image_points_px.size(), 4u);
  const Eigen::Vector2d centre = ProjectToPixel(intrinsics, cMo.translation());
  EXPECT_LT(observation.image_points_px[0].x(), centre.x());
  EXPECT_GT(observation.image_points_px[0].y(), centre.y());
  EXPECT_GT(observation.image_points_px[2].x(), centre.x());
  EXPECT_LT(observation.image_points_px[2].y(), centre.y());
}

// RMS distance (px) of the observation's corners from the true projections.
double CornerErrorPx(const TargetObservation& observation, const CameraIntrinsics& intrinsics,
                     const Eigen::Isometry3d& cMo) {
  double sum_squared = 0.0;
  for (size_t k = 0; k < observation.image_points_px.size(); ++k) {
    sum_squared += (observation.image_points_px[k] -
                    ProjectToPixel(intrinsics, cMo * observation.model_points_o[k]))
                       .squaredNorm();
  }
  return std::sqrt(sum_squared / observation.image_points_px.size());
}

struct Accuracy {
  double angle = 0.0, distance = 0.0, rms = 0.0, corner = 0.0;
  void Add(const TargetObservation& observation, const Eigen::Isometry3d& cMo,
           const CameraIntrinsics& intrinsics) {
    angle = std::max(angle, test::RotationErrorRad(observation.cMo.linear(), cMo.linear()));
    distance = std::max(distance, (observation.cMo.translation() - cMo.translation()).norm());
    rms = std::max(rms, observation.reprojection_rms_px);
    corner = std::max(corner, CornerErrorPx(observation, intrinsics, cMo));
  }
  void Print(const std::string& what) const {
    std::cout << what << ": worst rotation error " << angle / kDegree
              << " deg, worst translation error " << distance * 1e3
              << " mm, worst reprojection RMS " << rms << " px, worst corner error " << corner
              << " px\n";
  }
};

// 12 seeded poses (the first two frontal, edges along the pixel grid), noise of 2 grey levels,
// a lens blur of 0.7 px.
TEST(AprilTagEstimatorTest, RecoversSyntheticPosesWithinAMillimetreAndAFifthOfADegree) {
  std::mt19937 rng(20240611);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const double tag_size = 0.12;
  AprilTagOptions options;
  options.tag_size_m = tag_size;
  options.tag_id = 11;
  Accuracy accuracy;
  for (int trial = 0; trial < 12; ++trial) {
    Eigen::Isometry3d cMo = RandomTagPose(rng, intrinsics, tag_size, 40.0 * kDegree);
    if (trial < 2) {
      cMo.linear() = FrontalTagRotation();
      cMo.translation() = Eigen::Vector3d(0.013 * trial, -0.007, 0.5);
    }
    const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                              test::AprilTagTexture(11, tag_size), &rng, 2.0, 0.7);
    const TargetObservation observation = EstimateAprilTagPose(image, intrinsics, options);
    ASSERT_TRUE(observation.detected) << "trial " << trial << ": " << observation.reason;
    EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.2 * kDegree, 1e-3)) << "trial " << trial;
    EXPECT_LT(observation.reprojection_rms_px, 0.1) << "trial " << trial;
    EXPECT_LT(CornerErrorPx(observation, intrinsics, cMo), 0.05) << "trial " << trial;
    accuracy.Add(observation, cMo, intrinsics);
  }
  accuracy.Print("AprilTag 0.12 m at 0.45-0.55 m, tilt <= 40 deg, 12 poses");
}

// A tilted tag has two poses that fit its corners: the estimator keeps the better one and reports
// the other, distinct, with its (larger) reprojection error, for a tracker to choose over time.
TEST(AprilTagEstimatorTest, ReportsTheSecondPoseOfTheMirrorAmbiguity) {
  std::mt19937 rng(7);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const double tag_size = 0.08;
  AprilTagOptions options;
  options.tag_size_m = tag_size;
  options.tag_id = 3;
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = FrontalTagRotation() *
                 Eigen::AngleAxisd(25.0 * kDegree, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cMo.translation() = Eigen::Vector3d(0.02, -0.01, 0.6);
  const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                            test::AprilTagTexture(3, tag_size), &rng, 2.0, 0.7);
  const TargetObservation observation = EstimateAprilTagPose(image, intrinsics, options);
  ASSERT_TRUE(observation.detected) << observation.reason;
  EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.3 * kDegree, 1e-3));
  ASSERT_TRUE(observation.alternative_cMo.has_value());
  EXPECT_GE(observation.alternative_reprojection_rms_px, observation.reprojection_rms_px);
  EXPECT_GT(test::RotationErrorRad(observation.alternative_cMo->rotation(), cMo.rotation()),
            5.0 * kDegree);
}

// Without the edge refinement (ViSP's corners, moved by -0.5 px) the frontal tag of the test
// above tilts by more than the tolerance; this documents why the refinement is on by default.
TEST(AprilTagEstimatorTest, EdgeRefinementBeatsTheDetectorCornersOnAFrontalTag) {
  std::mt19937 rng(8);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const double tag_size = 0.12;
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = FrontalTagRotation();
  cMo.translation() = Eigen::Vector3d(0.0, -0.007, 0.5);
  const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                            test::AprilTagTexture(11, tag_size), &rng, 2.0, 0.7);
  AprilTagOptions options;
  options.tag_size_m = tag_size;
  const TargetObservation refined = EstimateAprilTagPose(image, intrinsics, options);
  options.refine_corners = false;
  const TargetObservation raw = EstimateAprilTagPose(image, intrinsics, options);
  ASSERT_TRUE(refined.detected && raw.detected);
  std::cout << "frontal tag corner error: ViSP " << CornerErrorPx(raw, intrinsics, cMo)
            << " px, refined " << CornerErrorPx(refined, intrinsics, cMo) << " px\n";
  EXPECT_LT(CornerErrorPx(refined, intrinsics, cMo), 0.5 * CornerErrorPx(raw, intrinsics, cMo));
  // ViSP's corners moved to this project's pixel convention; unmoved they are 0.5 px off.
  EXPECT_LT(CornerErrorPx(raw, intrinsics, cMo), 0.3);
  EXPECT_LT(test::RotationErrorRad(refined.cMo.linear(), cMo.linear()),
            test::RotationErrorRad(raw.cMo.linear(), cMo.linear()));
}

TEST(AprilTagEstimatorTest, RecoversPosesThroughRadialDistortion) {
  std::mt19937 rng(99);
  CameraIntrinsics intrinsics = TestIntrinsics();
  intrinsics.distortion =
      VispDistortion(-0.12, 0.125);  // ViSP's fitted inverse; the estimator inverts kud itself
  const double tag_size = 0.12;
  AprilTagOptions options;
  options.tag_size_m = tag_size;
  Accuracy accuracy;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Isometry3d cMo = RandomTagPose(rng, intrinsics, tag_size, 35.0 * kDegree);
    const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                              test::AprilTagTexture(0, tag_size), &rng, 2.0, 0.7);
    const TargetObservation observation = EstimateAprilTagPose(image, intrinsics, options);
    ASSERT_TRUE(observation.detected) << "trial " << trial << ": " << observation.reason;
    EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.2 * kDegree, 1e-3)) << "trial " << trial;
    accuracy.Add(observation, cMo, intrinsics);
  }
  accuracy.Print("AprilTag with kud = -0.12, 6 poses");
}

class TwoTagsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(5);
    cMo_.linear() = FrontalTagRotation();
    cMo_.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
    // Tag 5 centred at x = -0.07 m, tag 8 at x = +0.07 m in the frame o of the picture.
    const test::PlaneTexture tags = test::AprilTagTexture(
        5, kTagSize, -0.07, 0.0, 1, test::AprilTagTexture(8, kTagSize, 0.07, 0.0, 1));
    image_ = test::RenderPlane(intrinsics_, kWidth, kHeight, cMo_, tags, &rng);
    image_.name = "two-tags.png";
  }
  static constexpr double kTagSize = 0.08;
  const CameraIntrinsics intrinsics_ = TestIntrinsics();
  Eigen::Isometry3d cMo_ = Eigen::Isometry3d::Identity();
  GrayImage image_;
};

TEST_F(TwoTagsTest, TagIdSelectsTheTag) {
  AprilTagOptions options;
  options.tag_size_m = kTagSize;
  options.tag_id = 8;
  const TargetObservation observation = EstimateAprilTagPose(image_, intrinsics_, options);
  ASSERT_TRUE(observation.detected) << observation.reason;
  Eigen::Isometry3d cMo8 = cMo_;
  cMo8.translation() = cMo_ * Eigen::Vector3d(0.07, 0.0, 0.0);
  EXPECT_TRUE(PosesNear(observation.cMo, cMo8, 0.3 * kDegree, 1e-3));
}

TEST_F(TwoTagsTest, SeveralTagsWithoutAnIdIsAnErrorNamingTheIds) {
  AprilTagOptions options;
  options.tag_size_m = kTagSize;
  try {
    EstimateAprilTagPose(image_, intrinsics_, options);
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("two-tags.png"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("ids 5, 8"), std::string::npos) << error.what();
  }
}

TEST_F(TwoTagsTest, AnAbsentTagIdIsNotDetectedWithTheIdsSeen) {
  AprilTagOptions options;
  options.tag_size_m = kTagSize;
  options.tag_id = 7;
  const TargetObservation observation = EstimateAprilTagPose(image_, intrinsics_, options);
  EXPECT_FALSE(observation.detected);
  EXPECT_NE(observation.reason.find("7 not found (tags seen: 5, 8)"), std::string::npos)
      << observation.reason;
}

TEST(AprilTagEstimatorTest, AnImageWithoutATagIsNotDetectedWithAReason) {
  std::mt19937 rng(3);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.translation() = Eigen::Vector3d(-0.1, -0.08, 0.5);
  const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                            test::ChessboardTexture(5, 4, 0.03), &rng);
  AprilTagOptions options;
  options.tag_size_m = 0.1;
  const TargetObservation observation = EstimateAprilTagPose(image, intrinsics, options);
  EXPECT_FALSE(observation.detected);
  EXPECT_EQ(observation.reason, "no AprilTag 36h11 found");
  EXPECT_TRUE(std::isnan(observation.reprojection_rms_px));
}

// The same tag seen twice (a reflection, a second print): which one is the target is not known,
// so there is no detection, and the reason says so (the servo then commands zero velocity).
TEST(AprilTagEstimatorTest, TheChosenTagSeenTwiceIsNotDetected) {
  std::mt19937 rng(11);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  const double tag_size = 0.06;
  Eigen::Isometry3d left = Eigen::Isometry3d::Identity(), right = left;
  left.linear() = right.linear() = FrontalTagRotation();
  left.translation() = Eigen::Vector3d(-0.09, 0.0, 0.5);
  right.translation() = Eigen::Vector3d(0.09, 0.0, 0.5);
  GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, left,
                                      test::AprilTagTexture(5, tag_size), &rng, 2.0, 0.7);
  const GrayImage other = test::RenderPlane(intrinsics, kWidth, kHeight, right,
                                            test::AprilTagTexture(5, tag_size), &rng, 2.0, 0.7);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = kWidth / 2; u < kWidth; ++u)
      image.pixels[v * kWidth + u] = other.pixels[v * kWidth + u];
  }
  AprilTagOptions options;
  options.tag_size_m = tag_size;
  options.tag_id = 5;
  const TargetObservation observation = EstimateAprilTagPose(image, intrinsics, options);
  EXPECT_FALSE(observation.detected);
  EXPECT_NE(observation.reason.find("seen 2 times"), std::string::npos) << observation.reason;
}

TEST(AprilTagEstimatorTest, BadInputThrows) {
  GrayImage image;
  image.width = kWidth;
  image.height = kHeight;
  image.pixels.assign(static_cast<size_t>(kWidth * kHeight), 128);
  image.name = "grey.png";
  const CameraIntrinsics intrinsics = TestIntrinsics();
  AprilTagOptions options;
  options.tag_size_m = 0.0;
  EXPECT_THROW(EstimateAprilTagPose(image, intrinsics, options), InputError);
  options.tag_size_m = 0.1;
  options.tag_id = -1;
  EXPECT_THROW(EstimateAprilTagPose(image, intrinsics, options), InputError);
  options.tag_id = 587;
  EXPECT_THROW(EstimateAprilTagPose(image, intrinsics, options), InputError);
  options.tag_id.reset();
  CameraIntrinsics sized = intrinsics;
  sized.image_width = 1280;
  sized.image_height = 960;
  try {
    EstimateAprilTagPose(image, sized, options);
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(),
                 "grey.png: image is 640x480 but the camera intrinsics are for 1280x960");
  }
  GrayImage truncated = image;
  truncated.pixels.resize(10);
  EXPECT_THROW(EstimateAprilTagPose(truncated, intrinsics, options), InputError);
}

}  // namespace
}  // namespace eyeloop::vision
