#include "calib/refinement.h"

#include "calib/kronecker.h"
#include "core/input_error.h"
#include "core/units.h"
#include "sim/station_simulator.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"
#include "test_utilities/station_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace eyeloop::calib {
namespace {

using test::Pose;
using test::Rot;

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using test::MatricesNear;
using test::PosesNear;

Eigen::Vector3d Log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd angle_axis(R);
  return angle_axis.angle() * angle_axis.axis();
}

// `truth` moved by `angle` about a fixed oblique axis and by `distance` along another.
Eigen::Isometry3d Perturbed(const Eigen::Isometry3d& truth, double angle, double distance) {
  Eigen::Isometry3d start = truth;
  start.linear() = Rot(angle, {1, -2, 0.5}) * truth.linear();
  start.translation() += distance * Eigen::Vector3d(0.3, 0.5, -0.8).normalized();
  return start;
}

// Error of an estimate in the covariance's parameterisation: t_true = t_est + dt,
// R_true = exp([dtheta]x) R_est, both in the end-effector frame.
Vector6d ErrorVector(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  Vector6d error;
  error << truth.translation() - estimate.translation(),
      Log(truth.linear() * estimate.linear().transpose());
  return error;
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

::testing::AssertionResult WithinFactor(double value, double reference, double factor) {
  if (value <= factor * reference && value * factor >= reference) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << value << " is not within a factor " << factor << " of "
                                       << reference << " (ratio " << value / reference << ")";
}

sim::StationSimulationOptions Simulation(int station_count, std::uint32_t seed) {
  sim::StationSimulationOptions options;
  options.station_count = station_count;
  options.seed = seed;
  return options;
}

class RefinementTest : public test::StationFixture {
 protected:
  RefinementTest()
      : StationFixture(77, Pose(Rot(1.3, {0.2, -0.4, 0.9}), {0.04, -0.03, 0.09}),
                       Pose(Rot(0.8, {1, 0, 1}), {0.7, -0.2, 0.1})) {}
};

TEST_F(RefinementTest, ExactStationsRecoverTheTruthFromAPerturbedStart) {
  for (int count : {3, 5, 10, 50, 120}) {  // each noise model of kAuto
    const std::vector<Station> stations = RandomStations(count);
    const RefinementResult result =
        RefineMaximumLikelihood(stations, Perturbed(eMc_, 2.0 * kDegree, 0.01));
    ASSERT_TRUE(result.converged) << count << " stations: " << result.message;
    EXPECT_TRUE(PosesNear(result.eMc, eMc_, 1e-9, 1e-9)) << count << " stations";
    EXPECT_TRUE(PosesNear(result.fMo, fMo_, 1e-9, 1e-9)) << count << " stations";
    EXPECT_DOUBLE_EQ(result.scale, 1.0);
    ASSERT_EQ(result.residuals.size(), stations.size());
    for (const Vector6d& r : result.residuals) EXPECT_LT(r.norm(), 1e-9);
  }
}

TEST_F(RefinementTest, ExactStationsWithScaleRecoverTheScale) {
  std::vector<Station> stations = RandomStations(8);
  for (Station& station : stations) station.cMo.translation() /= 2.5;  // metric = 2.5 * given
  RefinementOptions options;
  options.estimate_scale = true;
  const RefinementResult result =
      RefineMaximumLikelihood(stations, Perturbed(eMc_, 2.0 * kDegree, 0.01), 2.3, options);
  ASSERT_TRUE(result.converged) << result.message;
  EXPECT_NEAR(result.scale, 2.5, 1e-9);
  EXPECT_TRUE(PosesNear(result.eMc, eMc_, 1e-9, 1e-9));
  EXPECT_TRUE(PosesNear(result.fMo, fMo_, 1e-9, 1e-9));
}

TEST_F(RefinementTest, FewerThanThreeStationsDoNotConverge) {
  for (int count : {0, 1, 2}) {
    const RefinementResult result = RefineMaximumLikelihood(RandomStations(count), eMc_);
    EXPECT_FALSE(result.converged) << count << " stations";
    EXPECT_FALSE(result.message.empty()) << count << " stations";
  }
}

TEST_F(RefinementTest, StationsThatDoNotDetermineEMcDoNotConverge) {
  // The robot never rotates: eMc's rotation and fMo's trade off.
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> translations;
  for (const Eigen::Vector3d& t : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0),
                                   Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d(0, 0.05, 0.1)}) {
    translations.push_back(start * Pose(Eigen::Matrix3d::Identity(), t));
  }
  // The robot rotates about one axis only: eMc's translation along it is free.
  std::vector<Eigen::Isometry3d> one_axis;
  for (int i = 0; i < 5; ++i) {
    one_axis.push_back(Pose(Rot(0.3 * i - 0.4, {0, 0, 1}), {0.5 + 0.03 * i, 0.1 * (i % 2), 0.4}));
  }
  for (const auto& fMe : {translations, one_axis}) {
    const RefinementResult result =
        RefineMaximumLikelihood(test::StationsFromRobotPoses(fMe, eMc_, fMo_), eMc_);
    EXPECT_FALSE(result.converged);
    EXPECT_FALSE(result.message.empty());
  }
}

TEST(ChordalMeanTest, IdenticalPosesAreTheirOwnMean) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Isometry3d pose = test::RandomPose(rng, 3.0, 1.0);
    for (size_t count : {1u, 2u, 7u}) {
      const std::vector<Eigen::Isometry3d> poses(count, pose);
      EXPECT_TRUE(MatricesNear(ChordalMean(poses).matrix(), pose.matrix(), 16 * test::kEpsilon));
    }
  }
}

TEST(ChordalMeanTest, SymmetricRotationsAverageToTheMiddle) {
  const Eigen::Isometry3d middle = Pose(Rot(0.9, {1, 1, 0}), {0.1, 0.2, 0.3});
  std::vector<Eigen::Isometry3d> poses;
  for (const Eigen::Vector3d axis : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()}) {
    for (double sign : {-1.0, 1.0}) {
      poses.push_back(
          Pose(middle.linear() * Rot(sign * 0.2, axis), middle.translation() + sign * 0.05 * axis));
    }
  }
  EXPECT_TRUE(PosesNear(ChordalMean(poses), middle, 1e-12, 1e-15));
}

// Trials on simulated data with the simulator's default (anisotropic) camera noise, started
// from the linear estimate as the pipeline does.
struct NoisyTrial {
  sim::SimulatedStations simulated;
  Eigen::Isometry3d linear_eMc;
};

NoisyTrial MakeTrial(int station_count, std::uint32_t seed) {
  NoisyTrial trial{sim::SimulateStations(Simulation(station_count, seed)), {}};
  const HandEyeEstimate linear = SolveLinear(trial.simulated.stations);
  EXPECT_EQ(linear.observability, Observability::kFull)
      << "seed " << seed << ": " << linear.message;
  trial.linear_eMc = linear.eMc;
  return trial;
}

TEST(RefinementNoiseTest, EstimatedNoiseIsNearlyAsAccurateAsKnownNoise) {
  std::vector<double> estimated_angle, estimated_distance, known_angle, known_distance;
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    const NoisyTrial trial = MakeTrial(20, seed);
    const RefinementResult estimated =
        RefineMaximumLikelihood(trial.simulated.stations, trial.linear_eMc);
    RefinementOptions options;
    options.known_noise_covariance = trial.simulated.camera_noise_covariance;
    const RefinementResult known =
        RefineMaximumLikelihood(trial.simulated.stations, trial.linear_eMc, 1.0, options);
    ASSERT_TRUE(estimated.converged) << "seed " << seed << ": " << estimated.message;
    ASSERT_TRUE(known.converged) << "seed " << seed << ": " << known.message;
    EXPECT_TRUE(MatricesNear(known.noise_covariance, trial.simulated.camera_noise_covariance, 0.0));
    const Eigen::Isometry3d& truth = trial.simulated.eMc;
    estimated_angle.push_back(test::RotationErrorRad(estimated.eMc.linear(), truth.linear()));
    estimated_distance.push_back((estimated.eMc.translation() - truth.translation()).norm());
    known_angle.push_back(test::RotationErrorRad(known.eMc.linear(), truth.linear()));
    known_distance.push_back((known.eMc.translation() - truth.translation()).norm());
  }
  EXPECT_LE(Median(estimated_angle), 1.15 * Median(known_angle))
      << "median rotation error: estimated noise " << Median(estimated_angle)
      << " rad, known noise " << Median(known_angle) << " rad";
  EXPECT_LE(Median(estimated_distance), 1.15 * Median(known_distance))
      << "median translation error: estimated noise " << Median(estimated_distance)
      << " m, known noise " << Median(known_distance) << " m";
  // The errors themselves are physical: about a milliradian and a millimetre for this noise.
  EXPECT_LT(Median(known_angle), 2e-3);
  EXPECT_LT(Median(known_distance), 2e-3);
}

// kAuto's noise estimate, from 40 stations on. A variance estimated from N residuals has a
// relative standard deviation of sqrt(2 / N): 23% at 40 stations, so a factor
// 1.5 on a single trial is only a 2-sigma bound there (seeds 5 and 8 give ratios of 0.60 and
// 0.57). Hence: unbiased on average at 40 and 80 stations, and within a factor 1.5 on every
// trial at 200 stations (a 3.3-sigma bound).
TEST(RefinementNoiseTest, EstimatedNoiseCovarianceIsUnbiasedFromFortyStations) {
  constexpr int kTrials = 20;
  for (int count : {40, 80}) {
    Vector6d ratio_sum = Vector6d::Zero();
    for (std::uint32_t seed = 1; seed <= kTrials; ++seed) {
      const NoisyTrial trial = MakeTrial(count, seed);
      const RefinementResult result =
          RefineMaximumLikelihood(trial.simulated.stations, trial.linear_eMc);
      ASSERT_TRUE(result.converged) << result.message;
      // From 10 stations on, kAuto also estimates the robot's rotation noise, and with none in
      // the data takes a share of the rotation residuals for it: the camera's rotation variances
      // are compared with that share added (300 trials at 40 stations: 0.87 of the truth
      // without it, 1.03 with it).
      Vector6d found = result.noise_covariance.diagonal();
      found.tail<3>().array() += std::pow(result.robot_noise.rotation_rad, 2);
      ratio_sum += found.cwiseQuotient(trial.simulated.camera_noise_covariance.diagonal());
    }
    // The mean of 20 ratios has a standard deviation of 5% at 40 stations.
    EXPECT_TRUE(MatricesNear(ratio_sum / kTrials, Vector6d::Ones(), 0.15)) << count << " stations";
  }
}

TEST(RefinementNoiseTest, EstimatedNoiseCovarianceMatchesTheTruthOnEveryTrial) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const NoisyTrial trial = MakeTrial(200, seed);
    const RefinementResult result =
        RefineMaximumLikelihood(trial.simulated.stations, trial.linear_eMc);
    ASSERT_TRUE(result.converged) << result.message;
    const Matrix6d& estimated = result.noise_covariance;
    const Vector6d truth = trial.simulated.camera_noise_covariance.diagonal();
    for (int j = 0; j < 6; ++j) {
      EXPECT_TRUE(WithinFactor(estimated(j, j), truth(j), 1.5))
          << "seed " << seed << ", variance " << j;
      // The simulated noise is uncorrelated: sample correlations of 200 residuals are about
      // 0.07 (1 / sqrt(200)).
      for (int k = 0; k < j; ++k) {
        EXPECT_LT(std::abs(estimated(j, k)) / std::sqrt(estimated(j, j) * estimated(k, k)), 0.3)
            << "seed " << seed << ", correlation (" << j << ", " << k << ")";
      }
    }
  }
}

// The reported covariance says how far eMc is from the truth: the normalised squared error
// (6-dof Mahalanobis distance) averages 6 when it is right.
TEST(RefinementNoiseTest, ReportedCovarianceIsConsistentWithTheErrors) {
  constexpr int kTrials = 200;
  double sum = 0.0;
  for (std::uint32_t seed = 1; seed <= kTrials; ++seed) {
    const NoisyTrial trial = MakeTrial(20, 1000 + seed);
    const RefinementResult result =
        RefineMaximumLikelihood(trial.simulated.stations, trial.linear_eMc);
    ASSERT_TRUE(result.converged) << result.message;
    const Matrix6d& covariance = result.eMc_covariance;
    ASSERT_TRUE(MatricesNear(covariance, covariance.transpose(), 1e-20));
    const Vector6d error = ErrorVector(result.eMc, trial.simulated.eMc);
    sum += error.dot(covariance.ldlt().solve(error));
  }
  const double mean = sum / kTrials;
  // With the true covariance the mean of a chi-square(6) over 200 trials is 6 +- 0.24; estimated
  // noise levels make it somewhat larger.
  EXPECT_GE(mean, 4.0);
  EXPECT_LE(mean, 9.0);
}

// The scale is told apart from eMc's and fMo's translations only by the spread of the viewing
// distances, so it is the least determined parameter: with the default noise its error is 0.8%
// RMS at 20 stations and 0.6% at 40 (over 50 seeds).
TEST(RefinementNoiseTest, CommonScaleIsRecovered) {
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    sim::StationSimulationOptions simulation = Simulation(40, seed);
    simulation.scale = 2.0;  // camera translations reported halved
    const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
    RefinementOptions options;
    options.estimate_scale = true;
    const RefinementResult result = RefineMaximumLikelihood(
        simulated.stations, Perturbed(simulated.eMc, 2.0 * kDegree, 0.01), 1.8, options);
    ASSERT_TRUE(result.converged) << result.message;
    EXPECT_NEAR(result.scale, 2.0, 0.02) << "seed " << seed;
    // eMc's translation moves with the scale: a relative scale error e shifts it by about
    // e times the viewing distance (0.5 m here, up to 0.6 m), on top of the metric noise.
    const double scale_error = std::abs(result.scale - 2.0) / 2.0;
    EXPECT_TRUE(PosesNear(result.eMc, simulated.eMc, 5e-3, 0.6 * scale_error + 2e-3))
        << "seed " << seed;
  }
}

// The scale multiplies the camera translations; a residual in metric units, predicted_cto - scale *
// t_meas, with the noise covariance held fixed would reward a smaller scale (bias about -0.3%
// with the simulator's default noise, growing with sigma_t^2 whatever N). The residual in the
// measured units, predicted_cto / scale - t_meas, is unbiased: this test holds it to that.
TEST(RefinementNoiseTest, CommonScaleIsUnbiasedWithManyStations) {
  constexpr int kTrials = 20;
  double relative_error_sum = 0.0;
  for (std::uint32_t seed = 1; seed <= kTrials; ++seed) {
    sim::StationSimulationOptions simulation = Simulation(320, seed);
    simulation.scale = 2.0;
    const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
    RefinementOptions options;
    options.estimate_scale = true;
    const RefinementResult result =
        RefineMaximumLikelihood(simulated.stations, simulated.eMc, 2.0, options);
    ASSERT_TRUE(result.converged) << result.message;
    relative_error_sum += result.scale / 2.0 - 1.0;
  }
  EXPECT_NEAR(relative_error_sum / kTrials, 0.0, 1e-3)
      << "the scale estimate is biased (see the comment above the test)";
}

// RobotNoiseMap is the derivative of the residual with respect to robot pose noise
// fMe_meas = fMe * exp(xi), xi = (translation, rotation) in the end-effector frame.
TEST(RobotNoiseMapTest, IsTheResidualsDerivativeWithRespectToTheRobotsPoseNoise) {
  // Exact stations: the residual is zero there, where its derivative is G exactly.
  sim::StationSimulationOptions exact = Simulation(5, 3);
  exact.camera_translation_noise_m = 0.0;
  exact.camera_rotation_noise_rad = 0.0;
  const sim::SimulatedStations simulated = sim::SimulateStations(exact);
  for (double scale : {1.0, 2.5}) {
    for (const Station& measured : simulated.stations) {
      Station station = measured;
      station.cMo.translation() /= scale;
      const Matrix6d G = RobotNoiseMap(station, simulated.eMc, simulated.fMo, scale);
      constexpr double kStep = 1e-6;
      for (int k = 0; k < 6; ++k) {
        Station moved = station;
        Eigen::Isometry3d noise = Eigen::Isometry3d::Identity();
        if (k < 3) {
          noise.translation()(k) = kStep;
        } else {
          noise.linear() = Eigen::AngleAxisd(kStep, Eigen::Vector3d::Unit(k - 3)).toRotationMatrix();
        }
        moved.fMe = station.fMe * noise;
        const Vector6d difference =
            (PoseResidual(moved, simulated.eMc, simulated.fMo, scale) -
             PoseResidual(station, simulated.eMc, simulated.fMo, scale)) /
            kStep;
        // Only the sign is a convention: the covariance G S G^T does not see it.
        EXPECT_TRUE(MatricesNear(-difference, G.col(k), 1e-6))
            << "scale " << scale << ", column " << k << ": " << difference.transpose() << " vs "
            << G.col(k).transpose();
      }
    }
  }
}

TEST(RobotNoiseMapTest, ResidualCovarianceAddsTheMappedRobotNoise) {
  const sim::SimulatedStations simulated = sim::SimulateStations(Simulation(3, 4));
  const Station& station = simulated.stations[1];
  const Matrix6d camera = simulated.camera_noise_covariance;
  EXPECT_TRUE(MatricesNear(
      ResidualCovariance(station, simulated.eMc, simulated.fMo, 1.0, camera, {}), camera, 0.0));
  const Matrix6d G = RobotNoiseMap(station, simulated.eMc, simulated.fMo, 2.0);
  Vector6d robot_variances;
  robot_variances << 4e-6, 4e-6, 4e-6, 9e-6, 9e-6, 9e-6;
  const Matrix6d expected = camera + G * robot_variances.asDiagonal() * G.transpose();
  EXPECT_TRUE(MatricesNear(
      ResidualCovariance(station, simulated.eMc, simulated.fMo, 2.0, camera, {2e-3, 3e-3}),
      expected, 1e-18));
}

sim::StationSimulationOptions WithRobotNoise(int station_count, std::uint32_t seed,
                                             double rotation_rad) {
  sim::StationSimulationOptions options = Simulation(station_count, seed);
  options.robot_rotation_noise_rad = rotation_rad;
  options.robot_translation_noise_m = rotation_rad;  // 1 mm per mrad
  return options;
}

// kCameraAndRobot finds the robot's rotation noise from the coupling of r_t and r_R it makes,
// and finds none where there is none. The robot's translation noise is isotropic, so it is
// counted in the camera's translation variances.
TEST(RefinementNoiseTest, CameraAndRobotModelFindsTheRobotsRotationNoise) {
  RefinementOptions options;
  options.noise_model = NoiseModel::kCameraAndRobot;
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    for (double robot_rad : {0.0, 1e-3}) {
      const sim::SimulatedStations simulated =
          sim::SimulateStations(WithRobotNoise(200, seed, robot_rad));
      const RefinementResult result =
          RefineMaximumLikelihood(simulated.stations, simulated.eMc, 1.0, options);
      ASSERT_TRUE(result.converged) << result.message;
      // 600 rotation residuals: the level found scatters by 7 % (seeds 1-60: 0.81 to 1.15 of
      // the truth), hence a factor 1.3, a 4-sigma bound. With none, the variance sits on its
      // boundary and what is found (at most 0.36 mrad in seeds 1-60) stays under a fifth of the
      // camera's rotation variance.
      if (robot_rad > 0.0) {
        EXPECT_TRUE(WithinFactor(result.robot_noise.rotation_rad, robot_rad, 1.3))
            << "seed " << seed;
      } else {
        EXPECT_LT(result.robot_noise.rotation_rad, 0.45e-3) << "seed " << seed;
      }
      // A variance from 200 residuals scatters by 10 %; seed 4 drew depth noise whose mean
      // square at the truth is 0.69 of the nominal one, hence the factor 1.6.
      Vector6d camera = simulated.camera_noise_covariance.diagonal();
      camera.head<3>().array() += robot_rad * robot_rad;
      for (int j = 0; j < 6; ++j) {
        EXPECT_TRUE(WithinFactor(result.noise_covariance(j, j), camera(j), 1.6))
            << "seed " << seed << ", robot noise " << robot_rad << ", variance " << j;
      }
      ASSERT_EQ(result.squared_mahalanobis.size(), simulated.stations.size());
      double mean = 0.0;
      for (double d : result.squared_mahalanobis) mean += d / result.squared_mahalanobis.size();
      // 6 per station, less the 12 parameters' share.
      EXPECT_NEAR(mean, 6.0 * (1.0 - 12.0 / (6.0 * 200)), 0.6) << "seed " << seed;
    }
  }
}

// With robot noise, modelling it brings the estimate to the one that knows every noise level.
TEST(RefinementNoiseTest, CameraAndRobotModelIsNearlyAsAccurateAsKnownNoise) {
  std::vector<double> estimated_angle, estimated_distance, known_angle, known_distance;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    const sim::SimulatedStations simulated =
        sim::SimulateStations(WithRobotNoise(20, 500 + seed, 1e-3));
    RefinementOptions model;
    model.noise_model = NoiseModel::kCameraAndRobot;
    const RefinementResult estimated =
        RefineMaximumLikelihood(simulated.stations, simulated.eMc, 1.0, model);
    RefinementOptions known;
    known.known_noise_covariance = simulated.camera_noise_covariance;
    known.known_robot_noise = {1e-3, 1e-3};
    const RefinementResult oracle =
        RefineMaximumLikelihood(simulated.stations, simulated.eMc, 1.0, known);
    ASSERT_TRUE(estimated.converged) << estimated.message;
    ASSERT_TRUE(oracle.converged) << oracle.message;
    EXPECT_NEAR(oracle.robot_noise.rotation_rad, 1e-3, 1e-15);
    const Eigen::Isometry3d& truth = simulated.eMc;
    estimated_angle.push_back(test::RotationErrorRad(estimated.eMc.linear(), truth.linear()));
    estimated_distance.push_back((estimated.eMc.translation() - truth.translation()).norm());
    known_angle.push_back(test::RotationErrorRad(oracle.eMc.linear(), truth.linear()));
    known_distance.push_back((oracle.eMc.translation() - truth.translation()).norm());
  }
  EXPECT_LE(Median(estimated_angle), 1.15 * Median(known_angle));
  EXPECT_LE(Median(estimated_distance), 1.15 * Median(known_distance));
}

// The marginalized prior: stations absorbed at a point carry their information into a later
// refinement, so that refining the rest with the prior is refining everything at once.
class RefinementPriorTest : public ::testing::Test {
 protected:
  RefinementPriorTest() : simulated_(sim::SimulateStations(WithRobotNoise(60, 901, 1e-3))) {
    known_.known_noise_covariance = simulated_.camera_noise_covariance;
    known_.known_robot_noise = {1e-3, 1e-3};
    old_.assign(simulated_.stations.begin(), simulated_.stations.begin() + 40);
    recent_.assign(simulated_.stations.begin() + 40, simulated_.stations.end());
  }
  RefinementPrior PriorOf(const std::vector<Station>& stations, const Eigen::Isometry3d& eMc,
                          const Eigen::Isometry3d& fMo) const {
    RefinementPrior prior;
    Relinearize(eMc, fMo, 1.0, &prior);
    for (const Station& station : stations) {
      Absorb(station, *known_.known_noise_covariance, known_.known_robot_noise, 1.0, &prior);
    }
    return prior;
  }
  sim::SimulatedStations simulated_;
  RefinementOptions known_;
  std::vector<Station> old_, recent_;
};

TEST_F(RefinementPriorTest, TheRecentStationsWithTheOldOnesPriorAreAllStationsAtOnce) {
  const RefinementResult all =
      RefineMaximumLikelihood(simulated_.stations, simulated_.eMc, 1.0, known_);
  ASSERT_TRUE(all.converged) << all.message;
  // Absorbed at the joint optimum, and at the old stations' own optimum (a point off by their
  // error): the same answer to first order, and the joint covariance.
  const RefinementResult old_only = RefineMaximumLikelihood(old_, simulated_.eMc, 1.0, known_);
  ASSERT_TRUE(old_only.converged) << old_only.message;
  for (const RefinementResult* point : {&all, &old_only}) {
    RefinementOptions options = known_;
    options.prior = PriorOf(old_, point->eMc, point->fMo);
    const RefinementResult with_prior =
        RefineMaximumLikelihood(recent_, simulated_.eMc, 1.0, options);
    ASSERT_TRUE(with_prior.converged) << with_prior.message;
    // To the convergence of the two fits (clang's build stops 2e-7 m apart); without the prior
    // the recent stations' answer is some 1e-3 off.
    EXPECT_TRUE(PosesNear(with_prior.eMc, all.eMc, 2e-6, 1e-6));
    EXPECT_TRUE(PosesNear(with_prior.fMo, all.fMo, 2e-6, 1e-6));
    EXPECT_TRUE(MatricesNear(with_prior.eMc_covariance, all.eMc_covariance,
                             0.02 * all.eMc_covariance.cwiseAbs().maxCoeff()));
  }
  // Without the prior the recent stations alone are less certain.
  const RefinementResult recent_only =
      RefineMaximumLikelihood(recent_, simulated_.eMc, 1.0, known_);
  ASSERT_TRUE(recent_only.converged);
  EXPECT_GT(recent_only.eMc_covariance.trace(), 1.5 * all.eMc_covariance.trace());
}

TEST_F(RefinementPriorTest, RelinearizingKeepsTheCostAndForgettingScalesIt) {
  RefinementPrior prior = PriorOf(old_, simulated_.eMc, simulated_.fMo);
  const Eigen::Isometry3d eMc = Perturbed(simulated_.eMc, 2e-3, 3e-3);
  const Eigen::Isometry3d fMo = Perturbed(simulated_.fMo, -1e-3, 2e-3);
  // The prior's cost at a third point, before and after moving its point there.
  RefinementOptions options = known_;
  const auto cost_at = [&](const RefinementPrior& p, const Eigen::Isometry3d& at_eMc,
                           const Eigen::Isometry3d& at_fMo) {
    RefinementPrior moved = p;
    Relinearize(at_eMc, at_fMo, 1.0, &moved);
    return moved.cost;
  };
  const Eigen::Isometry3d third_eMc = Perturbed(simulated_.eMc, -1e-3, 1e-3);
  const double direct = cost_at(prior, third_eMc, simulated_.fMo);
  RefinementPrior moved = prior;
  Relinearize(eMc, fMo, 1.0, &moved);
  EXPECT_NEAR(cost_at(moved, third_eMc, simulated_.fMo), direct, 1e-3 * direct);
  EXPECT_GE(moved.cost, 0.0);
  EXPECT_DOUBLE_EQ(prior.stations, 40.0);
  Forget(0.5, &prior);
  EXPECT_DOUBLE_EQ(prior.stations, 20.0);
  EXPECT_NEAR(cost_at(prior, third_eMc, simulated_.fMo), 0.5 * direct, 1e-9 * direct);
  // An empty prior changes nothing.
  options.prior = RefinementPrior{};
  const RefinementResult plain = RefineMaximumLikelihood(recent_, simulated_.eMc, 1.0, known_);
  const RefinementResult empty = RefineMaximumLikelihood(recent_, simulated_.eMc, 1.0, options);
  EXPECT_TRUE(PosesNear(plain.eMc, empty.eMc, 0.0, 0.0));
}

// A mount that creeps: the stations of a fixed-mount simulation, seen through eMc moved by
// tau_i * rate (rate: translation m/s, rotation rad/s, the perturbation of RefinementOptions).
struct DriftTrial {
  std::vector<Station> stations;
  std::vector<double> times_s;  // from -20 s to 0, oldest first
  Eigen::Isometry3d eMc_now;    // at time 0
};

DriftTrial MakeDriftTrial(std::uint32_t seed, const Vector6d& rate) {
  const sim::SimulatedStations simulated = sim::SimulateStations(Simulation(40, seed));
  DriftTrial trial;
  const auto count = static_cast<double>(simulated.stations.size());
  for (size_t i = 0; i < simulated.stations.size(); ++i) {
    const double tau = -20.0 * (count - 1.0 - static_cast<double>(i)) / (count - 1.0);
    Eigen::Isometry3d eMc = simulated.eMc;
    eMc.translation() += tau * rate.head<3>();
    eMc.linear() = Rot(tau * rate.tail<3>().norm(), rate.tail<3>()) * eMc.linear();
    Station station = simulated.stations[i];
    station.cMo = eMc.inverse() * simulated.eMc * station.cMo;
    trial.stations.push_back(station);
    trial.times_s.push_back(tau);
  }
  trial.eMc_now = simulated.eMc;
  return trial;
}

// One degree and one millimetre a minute, about and along oblique directions.
Vector6d CreepRate() {
  Vector6d rate;
  rate << 1e-3 / 60.0 * Eigen::Vector3d(1, 2, -1).normalized(),
      kDegree / 60.0 * Eigen::Vector3d(-2, 1, 1).normalized();
  return rate;
}

TEST(RefinementDriftTest, AFixedMountPassesTheDriftTest) {
  std::vector<double> statistics;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    const DriftTrial trial = MakeDriftTrial(seed, Vector6d::Zero());
    RefinementOptions options;
    options.station_times_s = trial.times_s;
    const RefinementResult result = RefineMaximumLikelihood(
        trial.stations, Perturbed(trial.eMc_now, 0.01, 0.005), 1.0, options);
    ASSERT_TRUE(result.converged) << "seed " << seed << ": " << result.message;
    statistics.push_back(result.drift_statistic);
  }
  // Chi-square with 6 degrees of freedom: median 5.3; 40 is passed once in 2.7 million.
  EXPECT_GT(Median(statistics), 3.0);
  EXPECT_LT(Median(statistics), 9.0);
  EXPECT_LT(*std::max_element(statistics.begin(), statistics.end()), 40.0);
}

TEST(RefinementDriftTest, ADriftingMountIsFoundAndFollowed) {
  std::vector<double> rate_nees, eMc_nees;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    const DriftTrial trial = MakeDriftTrial(seed, CreepRate());
    RefinementOptions options;
    options.station_times_s = trial.times_s;
    const Eigen::Isometry3d start = Perturbed(trial.eMc_now, 0.01, 0.005);
    const RefinementResult fixed = RefineMaximumLikelihood(trial.stations, start, 1.0, options);
    ASSERT_TRUE(fixed.converged) << "seed " << seed << ": " << fixed.message;
    EXPECT_GT(fixed.drift_statistic, 40.0) << "seed " << seed;
    options.estimate_drift = true;
    const RefinementResult drift = RefineMaximumLikelihood(trial.stations, start, 1.0, options);
    ASSERT_TRUE(drift.converged) << "seed " << seed << ": " << drift.message;
    EXPECT_GT(drift.drift_statistic, 40.0) << "seed " << seed;
    const Vector6d rate_error = drift.drift_rate - CreepRate();
    rate_nees.push_back(rate_error.dot(drift.drift_covariance.ldlt().solve(rate_error)));
    const Vector6d eMc_error = ErrorVector(drift.eMc, trial.eMc_now);
    eMc_nees.push_back(eMc_error.dot(drift.eMc_covariance.ldlt().solve(eMc_error)));
    // The fixed-mount fit lags: it answers the mount of the stations' mean time, 10 s ago.
    EXPECT_LT(test::RotationErrorRad(drift.eMc.linear(), trial.eMc_now.linear()),
              test::RotationErrorRad(fixed.eMc.linear(), trial.eMc_now.linear()))
        << "seed " << seed;
  }
  // Consistent covariances: the median NEES of a 6-vector is 5.3.
  EXPECT_LT(Median(rate_nees), 9.0);
  EXPECT_LT(Median(eMc_nees), 9.0);
}

TEST(RefinementDriftTest, StationTimesMustMatchTheStations) {
  const DriftTrial trial = MakeDriftTrial(1, Vector6d::Zero());
  RefinementOptions options;
  options.station_times_s = {0.0, -1.0};
  EXPECT_THROW(RefineMaximumLikelihood(trial.stations, trial.eMc_now, 1.0, options), InputError);
  options.station_times_s = trial.times_s;
  options.station_times_s[3] = std::nan("");
  EXPECT_THROW(RefineMaximumLikelihood(trial.stations, trial.eMc_now, 1.0, options), InputError);
  options.station_times_s.clear();
  options.estimate_drift = true;
  EXPECT_THROW(RefineMaximumLikelihood(trial.stations, trial.eMc_now, 1.0, options), InputError);
}

}  // namespace
}  // namespace eyeloop::calib
