#include "calib/pipeline.h"
#include "core/random_draws.h"
#include "core/rotation.h"

#include "sim/station_simulator.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

namespace eyeloop::calib {
namespace {

using test::Pose;
using test::Rot;

using test::MatricesNear;
using test::PosesNear;

std::vector<int> AllIndices(int count) {
  std::vector<int> indices(count);
  std::iota(indices.begin(), indices.end(), 0);
  return indices;
}

std::vector<Station> Select(const std::vector<Station>& stations, const std::vector<int>& indices) {
  std::vector<Station> selected;
  for (int index : indices) selected.push_back(stations[index]);
  return selected;
}

// Every station is an inlier or an outlier, never both.
::testing::AssertionResult PartitionsTheStations(const HandEyeEstimate& estimate, int count) {
  std::vector<int> all = estimate.inliers;
  all.insert(all.end(), estimate.outliers.begin(), estimate.outliers.end());
  std::sort(all.begin(), all.end());
  if (all == AllIndices(count)) return ::testing::AssertionSuccess();
  ::testing::AssertionResult failure = ::testing::AssertionFailure();
  failure << "inliers and outliers do not partition 0.." << count - 1 << ": inliers";
  for (int i : estimate.inliers) failure << " " << i;
  failure << "; outliers";
  for (int i : estimate.outliers) failure << " " << i;
  return failure;
}

class PipelineTest : public ::testing::Test {
 protected:
  PipelineTest() : rng_(314) {
    eMc_ = Pose(Rot(1.7, {-0.3, 0.6, 0.7}), {0.06, 0.01, 0.08});
    fMo_ = Pose(Rot(0.5, {0, 1, 1}), {0.5, 0.3, -0.2});
  }
  std::vector<Station> Stations(const std::vector<Eigen::Isometry3d>& fMe) const {
    return test::StationsFromRobotPoses(fMe, eMc_, fMo_);
  }
  std::vector<Station> RandomStations(int count) {
    std::vector<Eigen::Isometry3d> fMe;
    for (int i = 0; i < count; ++i) fMe.push_back(test::RandomPose(rng_, 1.0, 0.5));
    return Stations(fMe);
  }
  std::mt19937 rng_;
  Eigen::Isometry3d eMc_, fMo_;
};

TEST_F(PipelineTest, ExactStationsAreRecoveredWithEveryStationAnInlier) {
  for (int count : {6, 12, 40}) {
    const HandEyeEstimate estimate = Calibrate(RandomStations(count));
    ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
    EXPECT_EQ(estimate.method, "eyeloop");
    EXPECT_TRUE(PosesNear(estimate.eMc, eMc_, 1e-9, 1e-9)) << count << " stations";
    ASSERT_TRUE(estimate.has_fMo);
    EXPECT_TRUE(PosesNear(estimate.fMo, fMo_, 1e-9, 1e-9)) << count << " stations";
    EXPECT_EQ(estimate.inliers, AllIndices(count));
    EXPECT_TRUE(estimate.outliers.empty());
    EXPECT_TRUE(estimate.covariance.has_value());
    EXPECT_TRUE(estimate.noise_covariance.has_value());
    EXPECT_GT(estimate.motion_count, 0);
    EXPECT_LT(estimate.rotation_residual_rms, 1e-9);
    EXPECT_LT(estimate.translation_residual_rms, 1e-9);
    ASSERT_TRUE(estimate.station_rotation_rms.has_value());
    EXPECT_LT(*estimate.station_rotation_rms, 1e-9);
    EXPECT_LT(*estimate.station_translation_rms, 1e-9);
  }
}

TEST_F(PipelineTest, ThreeStationsAreEnough) {
  const std::vector<Station> stations = RandomStations(3);
  const HandEyeEstimate estimate = Calibrate(stations);
  ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  EXPECT_TRUE(PosesNear(estimate.eMc, eMc_, 1e-9, 1e-9));
  EXPECT_TRUE(estimate.has_fMo);
  EXPECT_TRUE(PosesNear(estimate.fMo, fMo_, 1e-9, 1e-9));
  EXPECT_TRUE(estimate.covariance.has_value());
  EXPECT_EQ(estimate.inliers, AllIndices(3));

  // Noisy too: three simulated stations still give a usable, refined answer.
  sim::StationSimulationOptions simulation;
  simulation.station_count = 3;
  simulation.seed = 8;
  const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
  const HandEyeEstimate noisy = Calibrate(simulated.stations);
  ASSERT_EQ(noisy.observability, Observability::kFull) << noisy.message;
  EXPECT_TRUE(noisy.covariance.has_value()) << noisy.message;
  EXPECT_TRUE(PosesNear(noisy.eMc, simulated.eMc, 0.02, 0.02));
}

// What the motions do not determine is answered as the linear method found it: same verdict,
// nothing refined.
TEST_F(PipelineTest, DegenerateStationsGetTheLinearVerdictAndNoRefinement) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> translations, one_axis, still;
  for (int i = 0; i < 8; ++i) {
    translations.push_back(start * Pose(Eigen::Matrix3d::Identity(),
                                        {0.05 * (i % 3), 0.04 * (i % 2), 0.03 * (i % 4)}));
    one_axis.push_back(Pose(Rot(0.25 * i - 0.8, {0, 0, 1}), {0.5 + 0.03 * i, 0.1 * (i % 3), 0.4}));
    still.push_back(start);
  }
  const struct {
    const char* name;
    std::vector<Eigen::Isometry3d> fMe;
    Observability expected;
  } cases[] = {{"pure translations", translations, Observability::kRotationOnly},
               {"one rotation axis", one_axis, Observability::kTranslationUpToLine},
               {"no motion", still, Observability::kUnobservable}};
  for (const auto& c : cases) {
    const std::vector<Station> stations = Stations(c.fMe);
    const HandEyeEstimate linear = SolveLinear(stations);
    const HandEyeEstimate estimate = Calibrate(stations);
    EXPECT_EQ(linear.observability, c.expected) << c.name << ": " << linear.message;
    EXPECT_EQ(estimate.observability, linear.observability) << c.name << ": " << estimate.message;
    EXPECT_FALSE(estimate.message.empty()) << c.name;
    EXPECT_FALSE(estimate.covariance.has_value()) << c.name;
    EXPECT_FALSE(estimate.noise_covariance.has_value()) << c.name;
    EXPECT_FALSE(estimate.station_rotation_rms.has_value()) << c.name;
    EXPECT_FALSE(estimate.has_fMo) << c.name;
    EXPECT_TRUE(MatricesNear(estimate.eMc.matrix(), linear.eMc.matrix(), 1e-12)) << c.name;
    if (estimate.IsRotationUsable()) {
      EXPECT_TRUE(MatricesNear(estimate.eMc.linear(), eMc_.linear(), 1e-9)) << c.name;
    }
  }
}

// A robot turning about one axis leaves the translation along it free, whatever the camera's
// noise does to the camera axes. Before the linear method judged the robot's own axes, about one
// set in ten took the kernel of (3.13) from that noise and was called full, with a rotation wrong
// about the axis and eMc up to 33 m off along it.
TEST_F(PipelineTest, OneRobotAxisUnderCameraNoiseIsNeverCalledFull) {
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Eigen::Isometry3d> one_axis;
    for (int i = 0; i < 8; ++i) {
      one_axis.push_back(Pose(Rot(0.4 * (i % 3) - 0.3 * (i % 2), {0, 0, 1}),
                              {0.5 + 0.05 * i, 0.1 * (i % 3), 0.4}));
    }
    std::vector<Station> stations = Stations(one_axis);
    for (Station& station : stations) {
      const Eigen::Vector3d rotation_error = DrawVector3(noise, rng_);
      station.cMo.linear() = station.cMo.linear() * RotationExp(rotation_error);
      station.cMo.translation() += DrawVector3(noise, rng_);
    }
    const HandEyeEstimate estimate = Calibrate(stations);
    ASSERT_EQ(estimate.observability, Observability::kTranslationUpToLine)
        << "trial " << trial << ": " << estimate.message;
    // The rotation about the axis comes from the translations (RR-3507 3.2.2): 0.7 deg at worst
    // in these 200 sets.
    EXPECT_LT(RotationAngle(estimate.eMc.linear().transpose() * eMc_.linear()), 0.02)
        << "trial " << trial;
    // The determined part of the translation: perpendicular to the free axis.
    const Eigen::Vector3d n = estimate.free_translation_axis.value();
    const Eigen::Vector3d error = estimate.eMc.translation() - eMc_.translation();
    EXPECT_LT((error - error.dot(n) * n).norm(), 0.01) << "trial " << trial;
  }
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// 20% wrong stations (pose flips and gross errors): every one found, and the answer as good as
// a refinement that knows both the clean stations and the noise. Single trials are compared
// through their medians: two efficient estimates on the same data differ by chance (seed 8:
// 0.47 mm against the known-noise 0.27 mm), while over 30 seeds the medians agree within 2%.
TEST(PipelineOutlierTest, SimulatedOutliersAreRejected) {
  std::vector<double> angles, distances, reference_angles, reference_distances;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    sim::StationSimulationOptions simulation;
    simulation.station_count = 20;
    simulation.outlier_fraction = 0.2;
    simulation.seed = seed;
    const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
    ASSERT_EQ(simulated.outliers.size(), 4u);
    const HandEyeEstimate estimate = Calibrate(simulated.stations);
    ASSERT_EQ(estimate.observability, Observability::kFull)
        << "seed " << seed << ": " << estimate.message;
    ASSERT_TRUE(estimate.covariance.has_value()) << "seed " << seed << ": " << estimate.message;
    EXPECT_TRUE(PartitionsTheStations(estimate, simulation.station_count)) << "seed " << seed;

    std::vector<int> missed, false_alarms;
    std::set_difference(simulated.outliers.begin(), simulated.outliers.end(),
                        estimate.outliers.begin(), estimate.outliers.end(),
                        std::back_inserter(missed));
    std::set_difference(estimate.outliers.begin(), estimate.outliers.end(),
                        simulated.outliers.begin(), simulated.outliers.end(),
                        std::back_inserter(false_alarms));
    EXPECT_TRUE(missed.empty()) << "seed " << seed << ": " << missed.size()
                                << " true outliers missed";
    EXPECT_LE(false_alarms.size(), 1u) << "seed " << seed;

    const std::vector<int> all = AllIndices(simulation.station_count);
    std::vector<int> clean;
    std::set_difference(all.begin(), all.end(), simulated.outliers.begin(),
                        simulated.outliers.end(), std::back_inserter(clean));
    const std::vector<Station> clean_stations = Select(simulated.stations, clean);
    RefinementOptions known;
    known.known_noise_covariance = simulated.camera_noise_covariance;
    const RefinementResult reference =
        RefineMaximumLikelihood(clean_stations, simulated.eMc, 1.0, known);
    ASSERT_TRUE(reference.converged) << reference.message;
    if (estimate.outliers == simulated.outliers) {
      // Then the pipeline's answer is the estimated-noise maximum likelihood on the clean
      // stations. The noise estimate alternates with the poses for a fixed number of rounds,
      // so the start (linear here, the truth there) still shows at 1e-7: a ten-thousandth of
      // the error.
      const RefinementResult clean_estimate =
          RefineMaximumLikelihood(clean_stations, simulated.eMc);
      EXPECT_TRUE(PosesNear(estimate.eMc, clean_estimate.eMc, 1e-6, 1e-6)) << "seed " << seed;
    }
    angles.push_back(test::RotationErrorRad(estimate.eMc.linear(), simulated.eMc.linear()));
    distances.push_back((estimate.eMc.translation() - simulated.eMc.translation()).norm());
    reference_angles.push_back(
        test::RotationErrorRad(reference.eMc.linear(), simulated.eMc.linear()));
    reference_distances.push_back(
        (reference.eMc.translation() - simulated.eMc.translation()).norm());
    // Physical bound on every trial: a few times the typical 1 mrad and 0.6 mm.
    EXPECT_TRUE(PosesNear(estimate.eMc, simulated.eMc, 5e-3, 3e-3)) << "seed " << seed;
  }
  EXPECT_LE(Median(angles), 1.5 * Median(reference_angles))
      << Median(angles) << " rad vs " << Median(reference_angles) << " rad";
  EXPECT_LE(Median(distances), 1.5 * Median(reference_distances))
      << Median(distances) << " m vs " << Median(reference_distances) << " m";
}

TEST(PipelineScaleTest, CommonScaleIsRecovered) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    sim::StationSimulationOptions simulation;
    simulation.station_count = 40;  // the scale is the least determined parameter (refinement_test)
    simulation.scale = 2.0;
    simulation.seed = seed;
    const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
    PipelineOptions options;
    options.scale = ScaleModel::kCommon;
    const HandEyeEstimate estimate = Calibrate(simulated.stations, options);
    ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
    ASSERT_TRUE(estimate.scale.has_value());
    EXPECT_NEAR(*estimate.scale, 2.0, 0.02) << "seed " << seed;
    EXPECT_TRUE(estimate.covariance.has_value());
    EXPECT_TRUE(PosesNear(estimate.eMc, simulated.eMc, 5e-3, 5e-3)) << "seed " << seed;
  }
}

// RR-3507 eq. 4.4: one scale per motion is the linear method's; nothing is refined.
TEST(PipelineScaleTest, PerMotionScalesGiveTheLinearAnswer) {
  sim::StationSimulationOptions simulation;
  simulation.station_count = 10;
  simulation.scale = 2.0;
  simulation.camera_translation_noise_m = 0.0;
  simulation.camera_rotation_noise_rad = 0.0;
  simulation.seed = 4;
  const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
  PipelineOptions options;
  options.scale = ScaleModel::kPerMotion;
  LinearOptions linear_options;
  linear_options.scale = ScaleModel::kPerMotion;
  const HandEyeEstimate linear = SolveLinear(simulated.stations, linear_options);
  const HandEyeEstimate estimate = Calibrate(simulated.stations, options);
  ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  EXPECT_FALSE(estimate.covariance.has_value());
  EXPECT_FALSE(estimate.has_fMo);
  EXPECT_TRUE(MatricesNear(estimate.eMc.matrix(), linear.eMc.matrix(), 1e-12));
  EXPECT_TRUE(PosesNear(estimate.eMc, simulated.eMc, 1e-9, 1e-9));
  ASSERT_EQ(estimate.scales.size(), static_cast<size_t>(simulation.station_count - 1));
  for (double scale : estimate.scales) EXPECT_NEAR(scale, 2.0, 1e-9);
  EXPECT_TRUE(estimate.outliers.empty());
}

// Eye-to-hand: camera fixed in the base (fMc), target on the flange (eMo):
// cMo_i = inv(fMc) * fMe_i * eMo. In eye-in-hand form the pipeline returns fMc and eMo.
TEST(PipelineEyeToHandTest, EyeToHandStationsGiveFMcAndEMo) {
  std::mt19937 rng(99);
  const Eigen::Isometry3d fMc = Pose(Rot(2.4, {1, 0.2, -0.5}), {1.2, -0.4, 0.9});
  const Eigen::Isometry3d eMo = Pose(Rot(0.3, {0, 1, 0}), {0.0, 0.02, 0.12});
  std::vector<Station> eye_to_hand;
  for (int i = 0; i < 10; ++i) {
    Station station;
    station.fMe = test::RandomPose(rng, 1.0, 0.5);
    station.cMo = fMc.inverse() * station.fMe * eMo;
    eye_to_hand.push_back(station);
  }
  const std::vector<Station> stations = ToEyeInHandForm(eye_to_hand);
  for (size_t i = 0; i < stations.size(); ++i) {
    EXPECT_TRUE(
        MatricesNear(stations[i].fMe.matrix(), eye_to_hand[i].fMe.inverse().matrix(), 1e-15));
    EXPECT_TRUE(MatricesNear(stations[i].cMo.matrix(), eye_to_hand[i].cMo.matrix(), 0.0));
  }
  const HandEyeEstimate estimate = Calibrate(stations);
  ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  EXPECT_TRUE(PosesNear(estimate.eMc, fMc, 1e-9, 1e-9));  // fMc in eMc
  ASSERT_TRUE(estimate.has_fMo);
  EXPECT_TRUE(PosesNear(estimate.fMo, eMo, 1e-9, 1e-9));  // eMo in fMo
  EXPECT_TRUE(estimate.outliers.empty());
}

}  // namespace
}  // namespace eyeloop::calib
