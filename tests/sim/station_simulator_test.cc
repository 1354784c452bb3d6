#include "sim/station_simulator.h"

#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace eyeloop::sim {
namespace {

using test::MatricesNear;
using test::PosesNear;

Eigen::Vector3d Log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd angle_axis(R);
  return angle_axis.angle() * angle_axis.axis();
}

StationSimulationOptions NoiseFree(int station_count, std::uint32_t seed) {
  StationSimulationOptions options;
  options.station_count = station_count;
  options.camera_translation_noise_m = 0.0;
  options.camera_rotation_noise_rad = 0.0;
  options.robot_translation_noise_m = 0.0;
  options.robot_rotation_noise_rad = 0.0;
  options.seed = seed;
  return options;
}

// The true camera pose of station i: cMo_true = inv(eMc) * inv(fMe_i) * fMo (exact robot).
Eigen::Isometry3d TrueCMo(const SimulatedStations& simulated, int i) {
  return simulated.eMc.inverse() * simulated.stations[i].fMe.inverse() * simulated.fMo;
}

// Sample standard deviation of each column of `samples` (zero-mean model: the mean is not
// subtracted, so a bias also shows up as a larger spread).
Eigen::VectorXd RootMeanSquare(const std::vector<Eigen::VectorXd>& samples) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(samples.front().size());
  for (const Eigen::VectorXd& sample : samples) sum += sample.cwiseAbs2();
  return (sum / static_cast<double>(samples.size())).cwiseSqrt();
}

::testing::AssertionResult WithinRelative(const Eigen::VectorXd& measured,
                                          const Eigen::VectorXd& expected, double relative) {
  for (Eigen::Index i = 0; i < expected.size(); ++i) {
    if (!(std::abs(measured(i) - expected(i)) <= relative * expected(i))) {
      return ::testing::AssertionFailure()
             << "component " << i << ": measured " << measured(i) << ", expected " << expected(i)
             << " (relative difference " << std::abs(measured(i) - expected(i)) / expected(i)
             << " > " << relative << ")\nmeasured: " << measured.transpose()
             << "\nexpected: " << expected.transpose();
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(StationSimulatorTest, NoiseFreeStationsSatisfyTheEyeInHandEquation) {
  const SimulatedStations simulated = SimulateStations(NoiseFree(30, 7));
  ASSERT_EQ(simulated.stations.size(), 30u);
  EXPECT_TRUE(simulated.outliers.empty());
  for (size_t i = 0; i < simulated.stations.size(); ++i) {
    const calib::Station& station = simulated.stations[i];
    // fMe_i * eMc * cMo_i = fMo, to round-off (poses of about 1 m: a few eps).
    EXPECT_TRUE(PosesNear(station.fMe * simulated.eMc * station.cMo, simulated.fMo, 1e-13, 1e-13))
        << "station " << i;
  }
  EXPECT_TRUE(
      MatricesNear(simulated.camera_noise_covariance, Eigen::Matrix<double, 6, 6>::Zero(), 0.0));
}

TEST(StationSimulatorTest, GivenTruthIsUsed) {
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();
  eMc.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  eMc.translation() << 0.02, 0.03, -0.1;
  Eigen::Isometry3d fMo = Eigen::Isometry3d::Identity();
  fMo.linear() = Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  fMo.translation() << 0.4, -0.3, 0.05;
  const SimulatedStations simulated = SimulateStations(NoiseFree(10, 3), eMc, fMo);
  EXPECT_TRUE(MatricesNear(simulated.eMc.matrix(), eMc.matrix(), 0.0));
  EXPECT_TRUE(MatricesNear(simulated.fMo.matrix(), fMo.matrix(), 0.0));
  for (const calib::Station& station : simulated.stations) {
    EXPECT_TRUE(PosesNear(station.fMe * eMc * station.cMo, fMo, 1e-13, 1e-13));
  }
}

TEST(StationSimulatorTest, StationsLookAtTheTargetFromTheRequestedDistance) {
  StationSimulationOptions options = NoiseFree(200, 11);
  for (const calib::Station& station : SimulateStations(options).stations) {
    const double distance = station.cMo.translation().norm();
    EXPECT_GE(distance, options.viewing_distance_m - options.distance_spread_m - 1e-12);
    EXPECT_LE(distance, options.viewing_distance_m + options.distance_spread_m + 1e-12);
    // The target is in front of the camera, on its optical axis.
    EXPECT_NEAR(station.cMo.translation().normalized().z(), 1.0, 1e-12);
  }
}

TEST(StationSimulatorTest, DefaultHandEyeIsAboutAQuarterTurnAFewCentimetresOff) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const Eigen::Isometry3d eMc = DefaultHandEye(seed);
    EXPECT_TRUE(
        MatricesNear(eMc.linear().transpose() * eMc.linear(), Eigen::Matrix3d::Identity(), 1e-15));
    EXPECT_NEAR(Eigen::AngleAxisd(eMc.linear()).angle(), M_PI / 2, 0.2) << "seed " << seed;
    EXPECT_GT(eMc.translation().norm(), 0.03) << "seed " << seed;
    EXPECT_LT(eMc.translation().norm(), 0.13) << "seed " << seed;
  }
  EXPECT_FALSE(DefaultHandEye(1).isApprox(DefaultHandEye(2)));
}

TEST(StationSimulatorTest, CameraNoiseHasTheRequestedStandardDeviations) {
  StationSimulationOptions options = NoiseFree(2000, 5);
  options.camera_translation_noise_m = 4e-4;
  options.depth_noise_factor = 3.0;
  options.camera_rotation_noise_rad = 2e-3;
  const SimulatedStations simulated = SimulateStations(options);
  std::vector<Eigen::VectorXd> noise;
  for (int i = 0; i < options.station_count; ++i) {
    const Eigen::Isometry3d truth = TrueCMo(simulated, i);
    const calib::Station& station = simulated.stations[i];
    Eigen::VectorXd n(6);
    // t_meas = t_true + n_t and R_meas = exp([n_R]x) R_true, both in the camera frame.
    n << station.cMo.translation() - truth.translation(),
        Log(station.cMo.linear() * truth.linear().transpose());
    noise.push_back(n);
  }
  Eigen::VectorXd expected(6);
  expected << 4e-4, 4e-4, 12e-4, 2e-3, 2e-3, 2e-3;
  // 2000 samples: a standard deviation is estimated to 1.6%; 10% is 6 of those.
  EXPECT_TRUE(WithinRelative(RootMeanSquare(noise), expected, 0.10));
  // The reported covariance is the truth the noise was drawn from.
  const Eigen::VectorXd expected_variances = expected.cwiseAbs2();
  EXPECT_TRUE(
      MatricesNear(simulated.camera_noise_covariance.diagonal(), expected_variances, 1e-18));
  Eigen::Matrix<double, 6, 6> off_diagonal = simulated.camera_noise_covariance;
  off_diagonal.diagonal().setZero();
  EXPECT_TRUE(MatricesNear(off_diagonal, Eigen::Matrix<double, 6, 6>::Zero(), 0.0));
}

TEST(StationSimulatorTest, RobotNoiseHasTheRequestedStandardDeviations) {
  StationSimulationOptions options = NoiseFree(2000, 6);
  options.robot_translation_noise_m = 3e-4;
  options.robot_rotation_noise_rad = 5e-4;
  const SimulatedStations simulated = SimulateStations(options);
  std::vector<Eigen::VectorXd> noise;
  for (const calib::Station& station : simulated.stations) {
    // The camera is exact here, so the true flange pose follows from it.
    const Eigen::Isometry3d fMe_true =
        simulated.fMo * station.cMo.inverse() * simulated.eMc.inverse();
    // fMe_meas = fMe_true * (exp(n_R), n_t), the noise in the end-effector frame.
    const Eigen::Isometry3d delta = fMe_true.inverse() * station.fMe;
    Eigen::VectorXd n(6);
    n << delta.translation(), Log(delta.linear());
    noise.push_back(n);
  }
  Eigen::VectorXd expected(6);
  expected << 3e-4, 3e-4, 3e-4, 5e-4, 5e-4, 5e-4;
  EXPECT_TRUE(WithinRelative(RootMeanSquare(noise), expected, 0.10));
}

TEST(StationSimulatorTest, OutliersHaveTheRequestedCountAndBreakTheInvariant) {
  for (const auto& [count, fraction] : {std::pair{20, 0.2}, std::pair{20, 0.12}, std::pair{7, 0.3},
                                        std::pair{50, 0.5}, std::pair{10, 0.0}}) {
    StationSimulationOptions options = NoiseFree(count, 9);
    options.outlier_fraction = fraction;
    const SimulatedStations simulated = SimulateStations(options);
    const std::vector<int>& outliers = simulated.outliers;
    EXPECT_EQ(static_cast<int>(outliers.size()), static_cast<int>(std::lround(fraction * count)))
        << count << " stations, fraction " << fraction;
    EXPECT_TRUE(std::is_sorted(outliers.begin(), outliers.end()));
    EXPECT_EQ(std::adjacent_find(outliers.begin(), outliers.end()), outliers.end());
    for (int i = 0; i < count; ++i) {
      const calib::Station& station = simulated.stations[i];
      const Eigen::Isometry3d implied = station.fMe * simulated.eMc * station.cMo;
      const double angle = test::RotationErrorRad(implied.linear(), simulated.fMo.linear());
      const double distance = (implied.translation() - simulated.fMo.translation()).norm();
      if (std::binary_search(outliers.begin(), outliers.end(), i)) {
        // A wrong detection: far from the truth (the flips turn by at least 0.4 rad).
        EXPECT_TRUE(angle > 1e-2 || distance > 1e-2)
            << "outlier " << i << " is only " << angle << " rad and " << distance << " m off";
      } else {
        EXPECT_TRUE(PosesNear(implied, simulated.fMo, 1e-13, 1e-13)) << "station " << i;
      }
    }
  }
}

TEST(StationSimulatorTest, ScaleDividesTheCameraTranslations) {
  StationSimulationOptions options;  // with noise: the same draws must be made at any scale
  options.seed = 21;
  const SimulatedStations metric = SimulateStations(options);
  options.scale = 2.0;
  const SimulatedStations scaled = SimulateStations(options);
  ASSERT_EQ(metric.stations.size(), scaled.stations.size());
  for (size_t i = 0; i < metric.stations.size(); ++i) {
    EXPECT_TRUE(
        MatricesNear(scaled.stations[i].fMe.matrix(), metric.stations[i].fMe.matrix(), 0.0));
    EXPECT_TRUE(
        MatricesNear(scaled.stations[i].cMo.linear(), metric.stations[i].cMo.linear(), 0.0));
    EXPECT_TRUE(MatricesNear(2.0 * scaled.stations[i].cMo.translation(),
                             metric.stations[i].cMo.translation(), 4 * test::kEpsilon));
  }
  EXPECT_TRUE(MatricesNear(scaled.eMc.matrix(), metric.eMc.matrix(), 0.0));
}

TEST(StationSimulatorTest, SameSeedSameStations) {
  StationSimulationOptions options;
  options.outlier_fraction = 0.2;
  options.robot_rotation_noise_rad = 1e-4;
  options.robot_translation_noise_m = 1e-4;
  options.seed = 42;
  const SimulatedStations first = SimulateStations(options);
  const SimulatedStations second = SimulateStations(options);
  ASSERT_EQ(first.stations.size(), second.stations.size());
  EXPECT_EQ(first.outliers, second.outliers);
  for (size_t i = 0; i < first.stations.size(); ++i) {
    EXPECT_TRUE(MatricesNear(first.stations[i].fMe.matrix(), second.stations[i].fMe.matrix(), 0.0));
    EXPECT_TRUE(MatricesNear(first.stations[i].cMo.matrix(), second.stations[i].cMo.matrix(), 0.0));
  }
  options.seed = 43;
  const SimulatedStations other = SimulateStations(options);
  EXPECT_FALSE(other.stations.front().cMo.isApprox(first.stations.front().cMo, 1e-6));
}

}  // namespace
}  // namespace eyeloop::sim
