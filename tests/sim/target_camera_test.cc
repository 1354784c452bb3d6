#include "sim/target_camera.h"

#include "core/input_error.h"
#include "core/units.h"
#include "vision/apriltag_estimator.h"
#include "vision/camera_intrinsics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace eyeloop::sim {
namespace {

// A camera at distance `distance_m` in front of the tag centre offset by (x, y) in the image,
// looking at an upright tag (cRo = diag(1, -1, -1)) tilted by `tilt_rad` about the in-plane
// axis of o at angle `azimuth_rad` from x.
Eigen::Isometry3d PoseFacingTag(double x, double y, double distance_m, double tilt_rad,
                                double azimuth_rad) {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.translation() = Eigen::Vector3d(x, y, distance_m);
  cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal().toDenseMatrix() *
                 Eigen::AngleAxisd(
                     tilt_rad, Eigen::Vector3d(std::cos(azimuth_rad), std::sin(azimuth_rad), 0.0))
                     .toRotationMatrix();
  return cMo;
}

vision::AprilTagOptions EstimatorOptions(const TargetCameraOptions& camera) {
  vision::AprilTagOptions options;
  options.tag_size_m = camera.tag_size_m;
  return options;
}

vision::CameraIntrinsics Intrinsics(const TargetCameraOptions& camera) {
  return vision::MakeIntrinsicsWithoutDistortion(camera.px, camera.py, camera.u0, camera.v0);
}

TEST(TargetCameraTest, EstimatorRecoversTheRenderedPose) {
  TargetCameraOptions options;
  options.tag_id = 7;
  TargetCamera camera(options);
  const std::vector<Eigen::Isometry3d> poses = {
      PoseFacingTag(0.00, 0.00, 0.30, 0.0, 0.0),
      PoseFacingTag(0.03, -0.02, 0.40, 20.0 * kDegree, 0.7),
      PoseFacingTag(-0.04, 0.03, 0.50, 30.0 * kDegree, 2.1),
      PoseFacingTag(0.02, 0.04, 0.60, 30.0 * kDegree, -1.2),
  };
  for (size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Isometry3d& cMo = poses[k];
    const vision::TargetObservation observation = vision::EstimateAprilTagPose(
        camera.Render(cMo), Intrinsics(options), EstimatorOptions(options));
    ASSERT_TRUE(observation.detected) << "pose " << k << ": " << observation.reason;
    const double translation_error_m = (observation.cMo.translation() - cMo.translation()).norm();
    const double rotation_error_rad =
        Eigen::AngleAxisd(observation.cMo.linear() * cMo.linear().transpose()).angle();
    std::printf("pose %zu: translation error %.3f mm, rotation error %.3f deg, rms %.3f px\n", k,
                1e3 * translation_error_m, rotation_error_rad / kDegree,
                observation.reprojection_rms_px);
    EXPECT_LT(translation_error_m, 1e-3) << "pose " << k;
    EXPECT_LT(rotation_error_rad, 0.3 * kDegree) << "pose " << k;
  }
}

// A strong barrel lens of the kind OpenCV calibrates (k1 = -0.3).
vision::LensDistortion BarrelLens() {
  vision::LensDistortion lens;
  lens.model = vision::DistortionModel::kRadialTangential;
  lens.coefficients = {-0.3, 0.08, 0.001, -0.0005, 0.0};
  return lens;
}

double TranslationErrorM(const vision::TargetObservation& observation,
                         const Eigen::Isometry3d& cMo) {
  return (observation.cMo.translation() - cMo.translation()).norm();
}

// Through a distorted lens the tag's rays are cast one by one. A lens too weak to move an edge
// renders what vpImageSimulator renders through the pinhole: the same pose is estimated from
// both, and only a few pixels differ (along the card's outer edge, which vpImageSimulator draws
// up to a texel short).
TEST(TargetCameraTest, ANegligibleLensRendersWhatThePinholeRenders) {
  TargetCameraOptions pinhole;
  pinhole.noise_grey_levels = 0.0;
  TargetCameraOptions lens = pinhole;
  lens.distortion.model = vision::DistortionModel::kRadialTangential;
  lens.distortion.coefficients[0] = 1e-12;
  TargetCamera a(pinhole), b(lens);
  const Eigen::Isometry3d cMo = PoseFacingTag(0.02, -0.01, 0.4, 25.0 * kDegree, 0.8);
  const vision::GrayImage first = a.Render(cMo), second = b.Render(cMo);
  double sum = 0.0;
  int differing = 0;
  for (size_t i = 0; i < first.pixels.size(); ++i) {
    const int difference = std::abs(first.pixels[i] - second.pixels[i]);
    sum += difference;
    differing += difference > 14;  // more than one ray of 16 from dark to light
  }
  EXPECT_LT(sum / first.pixels.size(), 0.05);
  EXPECT_LT(differing, 60);
  const vision::TargetObservation from_first =
      vision::EstimateAprilTagPose(first, Intrinsics(pinhole), EstimatorOptions(pinhole));
  const vision::TargetObservation from_second =
      vision::EstimateAprilTagPose(second, Intrinsics(pinhole), EstimatorOptions(pinhole));
  ASSERT_TRUE(from_first.detected && from_second.detected);
  EXPECT_LT((from_first.cMo.translation() - from_second.cMo.translation()).norm(), 0.05e-3);
  EXPECT_LT(
      Eigen::AngleAxisd(from_first.cMo.linear() * from_second.cMo.linear().transpose()).angle(),
      0.01 * kDegree);
}

// Through a strongly distorted lens, the estimator with the lens's model recovers the pose as
// through a pinhole; with the pinhole alone (the distortion dropped) it misses by millimetres
// at the image centre and by centimetres off it.
TEST(TargetCameraTest, ThroughADistortedLensTheModelRecoversThePose) {
  TargetCameraOptions options;
  options.distortion = BarrelLens();
  TargetCamera camera(options);
  vision::CameraIntrinsics with_model = Intrinsics(options);
  with_model.distortion = options.distortion;
  const std::vector<Eigen::Isometry3d> poses = {
      PoseFacingTag(0.00, 0.00, 0.30, 0.0, 0.0),
      PoseFacingTag(0.08, -0.06, 0.40, 20.0 * kDegree, 0.7),
      PoseFacingTag(-0.12, 0.08, 0.50, 30.0 * kDegree, 2.1),
  };
  for (size_t k = 0; k < poses.size(); ++k) {
    const vision::GrayImage image = camera.Render(poses[k]);
    const vision::TargetObservation modelled =
        vision::EstimateAprilTagPose(image, with_model, EstimatorOptions(options));
    ASSERT_TRUE(modelled.detected) << "pose " << k << ": " << modelled.reason;
    const double rotation_error_rad =
        Eigen::AngleAxisd(modelled.cMo.linear() * poses[k].linear().transpose()).angle();
    const vision::TargetObservation pinhole =
        vision::EstimateAprilTagPose(image, Intrinsics(options), EstimatorOptions(options));
    std::printf("pose %zu: with the lens model %.3f mm, %.3f deg, rms %.3f px; without %.2f mm\n",
                k, 1e3 * TranslationErrorM(modelled, poses[k]), rotation_error_rad / kDegree,
                modelled.reprojection_rms_px,
                pinhole.detected ? 1e3 * TranslationErrorM(pinhole, poses[k]) : NAN);
    EXPECT_LT(TranslationErrorM(modelled, poses[k]), 1e-3) << "pose " << k;
    EXPECT_LT(rotation_error_rad, 0.3 * kDegree) << "pose " << k;
    EXPECT_LT(modelled.reprojection_rms_px, 0.3) << "pose " << k;
    if (pinhole.detected) {
      EXPECT_GT(TranslationErrorM(pinhole, poses[k]), 1.5e-3) << "pose " << k;
    }
  }
}

TEST(TargetCameraTest, TheRenderedIdIsTheOneDetected) {
  TargetCameraOptions options;
  options.tag_id = 42;
  TargetCamera camera(options);
  const Eigen::Isometry3d cMo = PoseFacingTag(0.01, 0.0, 0.4, 10.0 * kDegree, 0.3);
  vision::AprilTagOptions estimator = EstimatorOptions(options);
  estimator.tag_id = 42;
  EXPECT_TRUE(
      vision::EstimateAprilTagPose(camera.Render(cMo), Intrinsics(options), estimator).detected);
  estimator.tag_id = 7;
  EXPECT_FALSE(
      vision::EstimateAprilTagPose(camera.Render(cMo), Intrinsics(options), estimator).detected);
}

TEST(TargetCameraTest, TagBehindOrOutOfViewIsNotDetected) {
  TargetCameraOptions options;
  TargetCamera camera(options);
  const vision::CameraIntrinsics intrinsics = Intrinsics(options);
  const vision::AprilTagOptions estimator = EstimatorOptions(options);
  const std::vector<Eigen::Isometry3d> poses = {
      PoseFacingTag(0.0, 0.0, -0.4, 0.0, 0.0),  // behind the camera
      PoseFacingTag(0.5, 0.0, 0.4, 0.0, 0.0),   // far to the right
      PoseFacingTag(0.0, -0.5, 0.4, 0.0, 0.0),  // far above
  };
  for (size_t k = 0; k < poses.size(); ++k) {
    const vision::GrayImage image = camera.Render(poses[k]);
    EXPECT_FALSE(vision::EstimateAprilTagPose(image, intrinsics, estimator).detected)
        << "pose " << k;
  }
  // A card cut by the plane z = 0 of the camera: the part in front is drawn, no whole tag.
  EXPECT_FALSE(
      vision::EstimateAprilTagPose(
          camera.Render(PoseFacingTag(0.0, 0.0, 0.01, 80.0 * kDegree, 0.0)), intrinsics, estimator)
          .detected);
  // The back of the card, seen from behind the tag plane, shows no tag either.
  Eigen::Isometry3d back = PoseFacingTag(0.0, 0.0, 0.4, 0.0, 0.0);
  back.linear() = Eigen::Matrix3d::Identity();
  EXPECT_FALSE(vision::EstimateAprilTagPose(camera.Render(back), intrinsics, estimator).detected);
}

TEST(TargetCameraTest, NoiseIsSeeded) {
  TargetCameraOptions options;
  options.width = 160;
  options.height = 120;
  options.u0 = 80.0;
  options.v0 = 60.0;
  const Eigen::Isometry3d cMo = PoseFacingTag(0.0, 0.0, 0.5, 0.0, 0.0);
  TargetCamera first(options);
  TargetCamera same(options);
  options.seed = 2;
  TargetCamera other(options);
  const vision::GrayImage image = first.Render(cMo);
  EXPECT_EQ(image.pixels, same.Render(cMo).pixels);
  const vision::GrayImage other_image = other.Render(cMo);
  ASSERT_EQ(image.pixels.size(), other_image.pixels.size());
  double mean_square_difference = 0.0;
  for (size_t k = 0; k < image.pixels.size(); ++k) {
    const double difference = double(image.pixels[k]) - double(other_image.pixels[k]);
    mean_square_difference += difference * difference / image.pixels.size();
  }
  // Two independent noises of sigma 2 differ by sigma 2 sqrt(2): mean square 8 (minus rounding).
  EXPECT_GT(mean_square_difference, 4.0);
  EXPECT_LT(mean_square_difference, 12.0);
  // Without noise, images depend on the pose only.
  options.noise_grey_levels = 0.0;
  TargetCamera noiseless(options);
  options.seed = 3;
  TargetCamera noiseless_other(options);
  EXPECT_EQ(noiseless.Render(cMo).pixels, noiseless_other.Render(cMo).pixels);
}

TEST(TargetCameraTest, RejectsBadOptions) {
  TargetCameraOptions options;
  options.tag_id = 587;
  EXPECT_THROW(TargetCamera{options}, InputError);
  options = TargetCameraOptions();
  options.tag_size_m = 0.0;
  EXPECT_THROW(TargetCamera{options}, InputError);
  options = TargetCameraOptions();
  options.px = -1.0;
  EXPECT_THROW(TargetCamera{options}, InputError);
}

}  // namespace
}  // namespace eyeloop::sim
