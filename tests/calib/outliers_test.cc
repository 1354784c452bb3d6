#include "calib/outliers.h"

#include "core/units.h"
#include "sim/station_simulator.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"
#include "test_utilities/station_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace eyeloop::calib {
namespace {

using test::Pose;
using test::Rot;

::testing::AssertionResult AllBelow(const std::vector<double>& values, double limit) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (!(values[i] <= limit)) {
      return ::testing::AssertionFailure()
             << "element " << i << " is " << values[i] << " > " << limit;
    }
  }
  return ::testing::AssertionSuccess();
}

class OutliersTest : public test::StationFixture {
 protected:
  OutliersTest()
      : StationFixture(555, Pose(Rot(1.2, {0.5, 0.5, -1.0}), {0.03, 0.06, 0.1}),
                       Pose(Rot(2.1, {0.2, 1.0, 0.1}), {0.4, -0.5, 0.2})) {}
};

TEST_F(OutliersTest, ExactStationsWithTheTrueEMcDoNotDeviate) {
  const std::vector<Station> stations = RandomStations(12);
  const StationDeviations deviations = DeviationsOfStations(stations, eMc_);
  ASSERT_EQ(deviations.angles.size(), stations.size());
  ASSERT_EQ(deviations.distances.size(), stations.size());
  EXPECT_TRUE(AllBelow(deviations.angles, 1e-12));
  EXPECT_TRUE(AllBelow(deviations.distances, 1e-12));
  EXPECT_LE(deviations.median_angle, 1e-12);
  EXPECT_LE(deviations.median_distance, 1e-12);
  EXPECT_TRUE(OutlyingStations(deviations).empty());
}

TEST_F(OutliersTest, ScaleMultipliesTheCameraTranslations) {
  std::vector<Station> stations = RandomStations(8);
  for (Station& station : stations) station.cMo.translation() /= 3.0;
  EXPECT_TRUE(AllBelow(DeviationsOfStations(stations, eMc_, 3.0).distances, 1e-12));
  // Without the scale the implied targets spread by tens of centimetres.
  EXPECT_GT(DeviationsOfStations(stations, eMc_).median_distance, 0.01);
}

TEST_F(OutliersTest, AWrongEMcMakesTheStationsDeviate) {
  const std::vector<Station> stations = RandomStations(12);
  Eigen::Isometry3d wrong = eMc_;
  wrong.linear() = Rot(5.0 * kDegree, {1, 0, 0}) * eMc_.linear();
  // The implied targets turn by up to 10 degrees (twice the error, depending on the robot's
  // rotation); their median deviation is about 1 degree here, against 1e-15 with the truth.
  EXPECT_GT(DeviationsOfStations(stations, wrong).median_angle, 0.5 * kDegree);
}

TEST_F(OutliersTest, OnlyTheStationWithARotatedTargetIsFlagged) {
  for (int wrong : {0, 5, 11}) {
    std::vector<Station> stations = RandomStations(12);
    // Rotated about the camera (the target moves too) and about the target origin (it only
    // turns, as a planar target's pose flip does).
    for (bool about_camera : {true, false}) {
      std::vector<Station> with_wrong = stations;
      const Eigen::Matrix3d rotation = Rot(30.0 * kDegree, {1, 2, 0});
      if (about_camera) {
        with_wrong[wrong].cMo = Pose(rotation, Eigen::Vector3d::Zero()) * stations[wrong].cMo;
      } else {
        with_wrong[wrong].cMo = stations[wrong].cMo * Pose(rotation, Eigen::Vector3d::Zero());
      }
      const StationDeviations deviations = DeviationsOfStations(with_wrong, eMc_);
      EXPECT_NEAR(deviations.angles[wrong], 30.0 * kDegree, 1e-9);
      EXPECT_EQ(OutlyingStations(deviations), std::vector<int>{wrong})
          << "station " << wrong << (about_camera ? ", about the camera" : ", about the target");
    }
  }
}

// With noise the median-based threshold still singles out the wrong station only, when the
// deviations are chi-distributed with 3 degrees of freedom as outliers.h assumes (isotropic
// camera translation noise: factor 3.5 is about 5.4 sigma).
TEST(OutliersNoiseTest, OnlyTheRotatedStationIsFlaggedAmongNoisyOnes) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    sim::StationSimulationOptions simulation;
    simulation.station_count = 20;
    simulation.depth_noise_factor = 1.0;
    simulation.seed = seed;
    sim::SimulatedStations simulated = sim::SimulateStations(simulation);
    const int wrong = static_cast<int>(seed % 20);
    simulated.stations[wrong].cMo = simulated.stations[wrong].cMo *
                                    Pose(Rot(30.0 * kDegree, {0, 1, 0}), Eigen::Vector3d::Zero());
    const StationDeviations deviations = DeviationsOfStations(simulated.stations, simulated.eMc);
    EXPECT_EQ(OutlyingStations(deviations), std::vector<int>{wrong}) << "seed " << seed;
    // And the noise itself: the implied targets scatter by about a milliradian and a millimetre.
    EXPECT_LT(deviations.median_angle, 5e-3) << "seed " << seed;
    EXPECT_LT(deviations.median_distance, 5e-3) << "seed " << seed;
  }
}

// With the simulator's default noise the depth (3x the lateral noise) dominates the distances,
// which are then nearly chi with 1 degree of freedom: 3.5 times their median is only about
// 2.4 sigma, and clean stations are flagged (seed 7: station 19 at 4.8 mm against a median of
// 1.3 mm, a limit of 4.5 mm). Measured: 26 of 4000 clean stations (0.65%) in 200 sets of 20,
// at least one in 24 of the sets; with isotropic noise none. This bounds the rate so that it
// cannot silently grow; the pipeline's refinement decides on such stations afterwards.
TEST(OutliersNoiseTest, DepthDominatedNoiseFlagsFewCleanStations) {
  int flagged = 0, stations = 0;
  for (std::uint32_t seed = 1; seed <= 200; ++seed) {
    sim::StationSimulationOptions simulation;
    simulation.station_count = 20;
    simulation.seed = seed;
    const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
    flagged += static_cast<int>(
        OutlyingStations(DeviationsOfStations(simulated.stations, simulated.eMc)).size());
    stations += simulation.station_count;
  }
  EXPECT_LT(flagged, stations / 100) << flagged << " of " << stations << " clean stations flagged";
}

TEST(OutlyingStationsTest, ThresholdIsTheFactorTimesTheMedian) {
  StationDeviations deviations;
  deviations.angles = {0.01, 0.012, 0.009, 0.011, 0.0349, 0.0351, 0.010};
  deviations.distances = {0.001, 0.001, 0.001, 0.001, 0.001, 0.001, 0.0036};
  deviations.median_angle = 0.010;
  deviations.median_distance = 0.001;
  // Limits 0.035 rad and 0.0035 m: station 5 by its angle, station 6 by its distance.
  EXPECT_EQ(OutlyingStations(deviations, 3.5), (std::vector<int>{5, 6}));
  EXPECT_EQ(OutlyingStations(deviations, 4.0), (std::vector<int>{}));
  EXPECT_EQ(OutlyingStations(StationDeviations{}), (std::vector<int>{}));
}

}  // namespace
}  // namespace eyeloop::calib
