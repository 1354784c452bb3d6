// Target-free hand-eye calibration end to end: keypoints of a simulated scene (noisy, with
// wrong matches) or rendered images, through the reconstruction up to scale and calib's
// scale-aware solver, against the truth.
#include "autocalib/autocalibration.h"

#include "core/input_error.h"
#include "core/rotation.h"
#include "core/units.h"
#include "sim/feature_simulator.h"
#include "sim/scene_camera.h"
#include "sim/scene_stations.h"
#include "sim/station_simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace eyeloop::autocalib {
namespace {

struct Truth {
  sim::SceneStations stations;
};

Truth MakeTruth(const sim::SceneStationOptions& options) {
  Truth truth;
  truth.stations = sim::SimulateSceneStations(options);
  return truth;
}

// Metres per reconstruction unit: the distance between the centres of the first segment's
// first two cameras (its start image and the next).
double TrueLambda(const Truth& truth, const SceneReconstruction& reconstruction) {
  const int origin = reconstruction.segment_origin.at(0);
  return sim::DistanceBetweenCameras(truth.stations, origin, origin + 1);
}

// e^T C^-1 e for eMc's error e = (dt, dtheta) under the estimate's covariance C: chi-square
// with 6 degrees of freedom when C is right (99.9 % below 22.5).
double NormalizedError(const calib::HandEyeEstimate& estimate, const Eigen::Isometry3d& eMc) {
  Eigen::Matrix<double, 6, 1> error;
  error.head<3>() = estimate.eMc.translation() - eMc.translation();
  error.tail<3>() = eyeloop::RotationLog(estimate.eMc.linear() * eMc.linear().transpose());
  return error.dot(estimate.covariance->ldlt().solve(error));
}

// Noisy keypoints (0.5 px, 10 % wrong matches) of 3000 layered scene points seen from the
// truth's stations.
vision::FeatureSequence LayeredSequence(const Truth& truth, std::uint32_t seed) {
  sim::FeatureSimulationOptions features;
  features.seed = seed;
  return sim::SimulateFeatureSequence(truth.stations.cMw, sim::LayeredScenePoints(3000, seed),
                                      features);
}

double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle() / kDegree;
}

double TranslationErrorMm(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() * 1e3;
}

TEST(AutocalibrationTest, NoisyKeypointsWithWrongMatchesGiveEmcAndLambda) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    sim::SceneStationOptions station_options;
    station_options.seed = seed;
    const Truth truth = MakeTruth(station_options);
    const vision::FeatureSequence sequence = LayeredSequence(truth, seed);
    const AutocalibrationResult result = AutocalibrateFromFeatures(truth.stations.fMe, sequence);
    ASSERT_EQ(result.estimate.observability, calib::Observability::kFull)
        << result.estimate.message;
    EXPECT_EQ(result.scale_model, calib::ScaleModel::kCommon);
    EXPECT_TRUE(result.reconstruction.IsOneSegment()) << result.notes;
    ASSERT_TRUE(result.estimate.scale.has_value());
    const double rotation = RotationErrorDeg(result.estimate.eMc, truth.stations.eMc);
    const double translation = TranslationErrorMm(result.estimate.eMc, truth.stations.eMc);
    const double lambda_error =
        std::abs(*result.estimate.scale / TrueLambda(truth, result.reconstruction) - 1.0);
    EXPECT_LT(rotation, 0.5) << "seed " << seed;
    EXPECT_LT(translation, 3.0) << "seed " << seed;
    EXPECT_LT(lambda_error, 0.01) << "seed " << seed;
    EXPECT_LT(result.reconstruction.rms_px, 0.7) << "seed " << seed;
    // The covariance comes from the bundle adjustment's: neither over- nor far under-confident.
    ASSERT_TRUE(result.estimate.covariance.has_value());
    const double normalized = NormalizedError(result.estimate, truth.stations.eMc);
    EXPECT_LT(normalized, 22.5) << "seed " << seed;
    EXPECT_GT(normalized, 0.2) << "seed " << seed;
    for (const PairReport& pair : result.reconstruction.pairs) {
      EXPECT_EQ(pair.motion.model, TwoViewModel::kEssential) << pair.motion.reason;
    }
    std::cout << "seed " << seed << ": eMc off by " << rotation << " deg, " << translation
              << " mm; lambda off by " << 100 * lambda_error << " %; reprojection RMS "
              << result.reconstruction.rms_px << " px\n";
  }
}

TEST(AutocalibrationTest, PureRobotRotationsLeaveTheScaleUnobservableButTheRotationRight) {
  // Seed 101 started from its first pair, a 2 cm baseline, before segments started at the
  // pair with the most parallax: a 1 deg bas-relief error there gave eMc 3.4 deg off.
  for (std::uint32_t seed : {5u, 101u, 115u}) {
    sim::SceneStationOptions station_options;
    station_options.pure_rotations = true;
    station_options.seed = seed;
    const Truth truth = MakeTruth(station_options);
    const vision::FeatureSequence sequence = LayeredSequence(truth, seed);
    const AutocalibrationResult result = AutocalibrateFromFeatures(truth.stations.fMe, sequence);
    EXPECT_FALSE(result.estimate.scale_observable) << result.estimate.message;
    EXPECT_FALSE(result.estimate.scale.has_value());
    EXPECT_TRUE(result.reconstruction.IsOneSegment()) << "seed " << seed << ": " << result.notes;
    ASSERT_TRUE(result.estimate.IsRotationUsable()) << result.estimate.message;
    EXPECT_LT(RotationErrorDeg(result.estimate.eMc, truth.stations.eMc), 0.2) << "seed " << seed;
    EXPECT_NE(result.estimate.message.find("scale"), std::string::npos) << result.estimate.message;
  }
}

// Robot poses that never rotate while the camera turns between the images: no rigid eMc relates
// them, and autocalibration says so instead of giving a rotation.
TEST(AutocalibrationTest, ARobotThatNeverRotatesWhileTheCameraDoesIsInconsistent) {
  const Truth truth = MakeTruth(sim::SceneStationOptions{});
  const vision::FeatureSequence sequence = LayeredSequence(truth, 3);
  std::vector<Eigen::Isometry3d> fMe = truth.stations.fMe;
  for (Eigen::Isometry3d& pose : fMe) pose.linear() = fMe.front().linear();
  const AutocalibrationResult result = AutocalibrateFromFeatures(fMe, sequence);
  EXPECT_EQ(result.estimate.observability, calib::Observability::kInconsistent)
      << result.estimate.message;
  EXPECT_FALSE(result.estimate.IsRotationUsable());
  // Control: the robot's own poses are determined.
  EXPECT_EQ(AutocalibrateFromFeatures(truth.stations.fMe, sequence).estimate.observability,
            calib::Observability::kFull);
}

TEST(AutocalibrationTest, PlanarSceneTakesTheHomographyPathAndStaysRight) {
  sim::SceneStationOptions station_options;
  station_options.seed = 4;
  const Truth truth = MakeTruth(station_options);
  const vision::FeatureSequence sequence = sim::SimulateFeatureSequence(
      truth.stations.cMw, sim::PlanarScenePoints(2000, 4), sim::FeatureSimulationOptions{});
  const AutocalibrationResult result = AutocalibrateFromFeatures(truth.stations.fMe, sequence);
  for (const PairReport& pair : result.reconstruction.pairs) {
    EXPECT_EQ(pair.motion.model, TwoViewModel::kHomographyPlane) << pair.motion.reason;
  }
  ASSERT_EQ(result.estimate.observability, calib::Observability::kFull) << result.estimate.message;
  ASSERT_TRUE(result.estimate.scale.has_value());
  EXPECT_LT(RotationErrorDeg(result.estimate.eMc, truth.stations.eMc), 0.5);
  EXPECT_LT(TranslationErrorMm(result.estimate.eMc, truth.stations.eMc), 3.0);
  EXPECT_LT(std::abs(*result.estimate.scale / TrueLambda(truth, result.reconstruction) - 1.0),
            0.01);
}

TEST(AutocalibrationTest, ABrokenChainFallsBackToOneScalePerMotion) {
  sim::SceneStationOptions station_options;
  station_options.station_count = 12;
  station_options.seed = 6;
  const Truth truth = MakeTruth(station_options);
  vision::FeatureSequence sequence = sim::SimulateFeatureSequence(
      truth.stations.cMw, sim::LayeredScenePoints(3000, 6), sim::FeatureSimulationOptions{});
  // Images 5 and 6 share no features: the chain breaks between them.
  sequence.matches[5].clear();
  const AutocalibrationResult result = AutocalibrateFromFeatures(truth.stations.fMe, sequence);
  EXPECT_EQ(result.reconstruction.segment_count, 2);
  EXPECT_EQ(result.scale_model, calib::ScaleModel::kPerMotion);
  EXPECT_EQ(result.reconstruction.pairs[5].motion.model, TwoViewModel::kUnusable);
  EXPECT_FALSE(result.reconstruction.pairs[5].chained);
  ASSERT_EQ(result.estimate.observability, calib::Observability::kFull) << result.estimate.message;
  EXPECT_LT(RotationErrorDeg(result.estimate.eMc, truth.stations.eMc), 0.5);
  EXPECT_LT(TranslationErrorMm(result.estimate.eMc, truth.stations.eMc), 3.0);
  ASSERT_EQ(result.estimate.scales.size(), result.scaled_motions.size());
  ASSERT_FALSE(result.estimate.scales.empty());
  // Each motion's scale is its segment's unit in metres, or, for the link read alone, the
  // metric length of that motion.
  for (size_t k = 0; k < result.scaled_motions.size(); ++k) {
    const auto [from, to] = result.scaled_motions[k];
    const Eigen::Isometry3d A_unit =
        result.reconstruction.pairs[from].chained
            ? *result.reconstruction.cMw[from] * result.reconstruction.cMw[to]->inverse()
            : result.reconstruction.pairs[from].motion.c1Mc2;
    const double metric = sim::DistanceBetweenCameras(truth.stations, from, to);
    EXPECT_NEAR(result.estimate.scales[k] * A_unit.translation().norm() / metric, 1.0, 0.05)
        << "motion " << from << "-" << to;
  }
  EXPECT_NE(result.notes.find("2 segments"), std::string::npos) << result.notes;
}

TEST(AutocalibrationTest, AnImageThatCannotBePlacedIsLeftOutAndTheRestStayOneScale) {
  sim::SceneStationOptions station_options;
  station_options.seed = 8;
  const Truth truth = MakeTruth(station_options);
  vision::FeatureSequence sequence = sim::SimulateFeatureSequence(
      truth.stations.cMw, sim::LayeredScenePoints(3000, 8), sim::FeatureSimulationOptions{});
  sequence.matches[0].clear();  // image 0 matches nothing: the segment starts at image 1
  const AutocalibrationResult result = AutocalibrateFromFeatures(truth.stations.fMe, sequence);
  EXPECT_FALSE(result.reconstruction.cMw[0].has_value());
  EXPECT_EQ(result.reconstruction.segment_count, 1);
  EXPECT_EQ(result.scale_model, calib::ScaleModel::kCommon);
  std::vector<int> expected_images;
  for (int i = 1; i < static_cast<int>(truth.stations.fMe.size()); ++i)
    expected_images.push_back(i);
  EXPECT_EQ(result.images_used, expected_images);
  EXPECT_EQ(result.estimate.inliers, expected_images);  // calib's indices, remapped to images
  ASSERT_EQ(result.estimate.observability, calib::Observability::kFull) << result.estimate.message;
  ASSERT_TRUE(result.estimate.scale.has_value());
  EXPECT_LT(std::abs(*result.estimate.scale / TrueLambda(truth, result.reconstruction) - 1.0),
            0.01);
  EXPECT_LT(RotationErrorDeg(result.estimate.eMc, truth.stations.eMc), 0.5);
  EXPECT_LT(TranslationErrorMm(result.estimate.eMc, truth.stations.eMc), 3.0);
  EXPECT_NE(result.notes.find("image 0"), std::string::npos) << result.notes;
}

// Autocalibration from the layered scene (seed 7) rendered at 10 stations by a camera of
// `camera_options`, given that camera's own model; the errors against the truth.
struct RenderedOutcome {
  Truth truth;
  AutocalibrationResult result;
  double rotation_deg = 0.0;
  double translation_mm = 0.0;
  double lambda_error = 0.0;
  std::map<std::string, long> progress_calls;  ///< by stage
};

RenderedOutcome AutocalibrateRendered(const sim::SceneCameraOptions& camera_options) {
  sim::SceneStationOptions station_options;
  station_options.station_count = 10;
  station_options.seed = 7;
  RenderedOutcome outcome;
  outcome.truth = MakeTruth(station_options);
  const Truth& truth = outcome.truth;
  sim::SceneCamera camera(camera_options, sim::MakeLayeredScene(7));
  std::vector<vision::GrayImage> images;
  for (size_t i = 0; i < truth.stations.cMw.size(); ++i) {
    images.push_back(camera.Render(truth.stations.cMw[i]));
    images.back().name = "image-" + std::to_string(i) + ".png";
  }
  vision::CameraIntrinsics intrinsics = vision::MakeIntrinsicsWithoutDistortion(
      camera_options.px, camera_options.py, camera_options.u0, camera_options.v0);
  intrinsics.distortion = camera_options.distortion;
  AutocalibrationOptions options;
  options.progress = [&outcome](const std::string& stage, long, long) {
    ++outcome.progress_calls[stage];
  };
  outcome.result = Autocalibrate(truth.stations.fMe, images, intrinsics, options);
  const calib::HandEyeEstimate& estimate = outcome.result.estimate;
  outcome.rotation_deg = RotationErrorDeg(estimate.eMc, truth.stations.eMc);
  outcome.translation_mm = TranslationErrorMm(estimate.eMc, truth.stations.eMc);
  if (estimate.scale) {
    outcome.lambda_error =
        std::abs(*estimate.scale / TrueLambda(truth, outcome.result.reconstruction) - 1.0);
  }
  return outcome;
}

TEST(AutocalibrationTest, RenderedImagesOfTheLayeredSceneGiveEmcAndLambda) {
  const RenderedOutcome outcome = AutocalibrateRendered(sim::SceneCameraOptions());
  const Truth& truth = outcome.truth;
  const AutocalibrationResult& result = outcome.result;
  ASSERT_EQ(result.estimate.observability, calib::Observability::kFull) << result.estimate.message;
  ASSERT_TRUE(result.estimate.scale.has_value());
  const double rotation = outcome.rotation_deg;
  const double translation = outcome.translation_mm;
  const double lambda_error = outcome.lambda_error;
  // SIFT on rendered images: the error is within the reported uncertainty, which assumes at
  // least the declared 0.5 px keypoint noise (the residuals show less).
  ASSERT_TRUE(result.estimate.covariance.has_value());
  EXPECT_LT(NormalizedError(result.estimate, truth.stations.eMc), 22.5);
  EXPECT_LT(rotation, 0.5);
  EXPECT_LT(translation, 3.0);
  EXPECT_LT(lambda_error, 0.01);
  // Its progress, stage by stage: each image, each pair, and the bundle adjustments' iterations.
  EXPECT_EQ(outcome.progress_calls.at("features"), 10);
  EXPECT_EQ(outcome.progress_calls.at("matching"), 9);
  EXPECT_EQ(outcome.progress_calls.at("two-view motions"), 9);
  EXPECT_GT(outcome.progress_calls.at("placement"), 0);
  EXPECT_GT(outcome.progress_calls.at("bundle adjustment"), 0);
  std::cout << "rendered: eMc off by " << rotation << " deg, " << translation
            << " mm; lambda off by " << 100 * lambda_error << " %; reprojection RMS "
            << result.reconstruction.rms_px << " px, " << result.reconstruction.points.size()
            << " points\n";
}

// Through a strongly distorted lens (k1 = -0.3) and with its model, the rendered images give
// eMc and lambda as through a pinhole: the keypoints are undistorted by the lens model
// (vision::PixelToNormalized) before the geometry.
TEST(AutocalibrationTest, RenderedImagesThroughADistortedLensGiveEmcAndLambdaWithItsModel) {
  sim::SceneCameraOptions camera_options;
  camera_options.distortion.model = vision::DistortionModel::kRadialTangential;
  camera_options.distortion.coefficients = {-0.3, 0.08, 0.001, -0.0005, 0.0};
  const RenderedOutcome outcome = AutocalibrateRendered(camera_options);
  const AutocalibrationResult& result = outcome.result;
  ASSERT_EQ(result.estimate.observability, calib::Observability::kFull) << result.estimate.message;
  ASSERT_TRUE(result.estimate.scale.has_value());
  const double rotation = outcome.rotation_deg;
  const double translation = outcome.translation_mm;
  const double lambda_error = outcome.lambda_error;
  EXPECT_LT(rotation, 0.5);
  EXPECT_LT(translation, 3.0);
  EXPECT_LT(lambda_error, 0.01);
  std::cout << "through the lens: eMc off by " << rotation << " deg, " << translation
            << " mm; lambda off by " << 100 * lambda_error << " %; reprojection RMS "
            << result.reconstruction.rms_px << " px\n";
}

// Every motion about one axis, every camera translation across it: (Rot(n, pi) X, -lambda)
// fits as well as the truth, and the rotation about the axis is fixed only with lambda. Over
// seeds, whatever is called determined is within 3 sigma of the truth (one seed came out
// 180 deg off, called determined, before the verdicts refused the mirror).
TEST(AutocalibrationTest, OneRotationAxisIsNeverClaimedWrong) {
  for (std::uint32_t seed = 100; seed < 106; ++seed) {
    sim::SceneStationOptions station_options;
    station_options.seed = seed;
    station_options.dominant_axis = true;
    station_options.off_axis_rad = 0.0;
    const Truth truth = MakeTruth(station_options);
    sim::FeatureSimulationOptions features;
    features.seed = seed;
    const AutocalibrationResult result = AutocalibrateFromFeatures(
        truth.stations.fMe, sim::SimulateFeatureSequence(
                                truth.stations.cMw, sim::LayeredScenePoints(3000, seed), features));
    EXPECT_FALSE(result.translation.determined) << "seed " << seed;
    if (result.rotation.determined) {
      EXPECT_LT(RotationErrorDeg(result.estimate.eMc, truth.stations.eMc),
                3.0 * result.rotation.sigma / kDegree)
          << "seed " << seed;
    } else {
      EXPECT_FALSE(result.rotation.reason.empty());
      EXPECT_EQ(result.estimate.observability, calib::Observability::kUnobservable);
    }
    if (result.scale.determined) {
      ASSERT_TRUE(result.estimate.scale);
      EXPECT_GT(*result.estimate.scale, 0.0) << "seed " << seed;
    }
  }
}

// Motions a tenth of the usual: the components are determined with wider bounds, right within
// them, and the reason for one not determined names the small rotations. The error is a 3-vector
// and its norm is compared with 3 of its largest sigma, which a right covariance exceeds in up
// to 3 % of draws (chi-square, 3 degrees of freedom, beyond 9): one of these four seeds is 3.1
// sigma off in both,
// so the bound is 4 sigma (0.1 %).
TEST(AutocalibrationTest, SmallMotionsAreClaimedOnlyWithinTheirSigma) {
  for (std::uint32_t seed = 110; seed < 114; ++seed) {
    sim::SceneStationOptions station_options;
    station_options.seed = seed;
    station_options.motion_scale = 0.1;
    const Truth truth = MakeTruth(station_options);
    const AutocalibrationResult result =
        AutocalibrateFromFeatures(truth.stations.fMe, LayeredSequence(truth, seed));
    if (result.rotation.determined) {
      EXPECT_LT(RotationErrorDeg(result.estimate.eMc, truth.stations.eMc),
                4.0 * result.rotation.sigma / kDegree)
          << "seed " << seed;
    }
    if (result.translation.determined) {
      EXPECT_LT(TranslationErrorMm(result.estimate.eMc, truth.stations.eMc),
                4e3 * result.translation.sigma)
          << "seed " << seed;
    } else {
      EXPECT_NE(result.translation.reason.find("small rotations"), std::string::npos)
          << result.translation.reason;
    }
  }
}

// The robot reports one pose 3 deg off where it was: that image's motions to both neighbours turn
// by other angles than the robot's, and it is left out and said so; the rest stays right.
TEST(AutocalibrationTest, AnImageWhoseRobotPoseIsWrongIsLeftOutAndSaidSo) {
  sim::SceneStationOptions station_options;
  station_options.seed = 3;
  const Truth truth = MakeTruth(station_options);
  std::vector<Eigen::Isometry3d> fMe = truth.stations.fMe;
  fMe[6].linear() = fMe[6].linear() * RotationExp(Eigen::Vector3d(0.0, 3.0 * kDegree, 0.0));
  const AutocalibrationResult result = AutocalibrateFromFeatures(fMe, LayeredSequence(truth, 3));
  ASSERT_EQ(result.reconstruction.segment_count, 1);
  ASSERT_FALSE(result.rejected_motions.empty());
  EXPECT_NE(result.rejected_motions.front().find("left out"), std::string::npos)
      << result.rejected_motions.front();
  EXPECT_EQ(std::count(result.images_used.begin(), result.images_used.end(), 6), 0);
  ASSERT_TRUE(result.rotation.determined) << result.rotation.reason;
  ASSERT_TRUE(result.translation.determined) << result.translation.reason;
  EXPECT_LT(RotationErrorDeg(result.estimate.eMc, truth.stations.eMc), 0.1);
  EXPECT_LT(TranslationErrorMm(result.estimate.eMc, truth.stations.eMc), 2.0);
}

TEST(AutocalibrationTest, BadInputIsNamed) {
  const Truth truth = MakeTruth(sim::SceneStationOptions{});
  const vision::CameraIntrinsics intrinsics =
      vision::MakeIntrinsicsWithoutDistortion(600, 600, 320, 240);
  vision::GrayImage flat{640, 480, std::vector<std::uint8_t>(640 * 480, 128), "flat.png"};
  std::vector<vision::GrayImage> images(truth.stations.fMe.size(), flat);
  try {
    Autocalibrate(truth.stations.fMe, images, intrinsics);
    FAIL() << "a textureless image was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("flat.png: 0 SIFT keypoints"), std::string::npos)
        << error.what();
  }
  images.pop_back();
  EXPECT_THROW(Autocalibrate(truth.stations.fMe, images, intrinsics), InputError);
}

}  // namespace
}  // namespace eyeloop::autocalib
