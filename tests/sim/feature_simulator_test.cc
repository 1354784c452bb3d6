#include "sim/feature_simulator.h"

#include "sim/scene_stations.h"
#include "test_utilities/input_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <vector>

namespace eyeloop::sim {
namespace {

using test::ThrowsInputErrorMentioning;

FeatureSimulationOptions Exact(std::uint32_t seed) {
  FeatureSimulationOptions options;
  options.noise_px = 0.0;
  options.wrong_match_fraction = 0.0;
  options.seed = seed;
  return options;
}

// Without noise every keypoint is a point's exact projection: each keypoint's scene point.
std::vector<std::vector<int>> PointOfKeypoints(const vision::FeatureSequence& sequence,
                                               const std::vector<Eigen::Isometry3d>& cMw,
                                               const std::vector<Eigen::Vector3d>& w_points) {
  std::vector<std::vector<int>> point_of(sequence.normalized.size());
  for (size_t i = 0; i < sequence.normalized.size(); ++i) {
    for (const Eigen::Vector2d& keypoint : sequence.normalized[i]) {
      int found = -1;
      for (int j = 0; j < static_cast<int>(w_points.size()); ++j) {
        const Eigen::Vector3d c_p = cMw[i] * w_points[j];
        if (c_p.z() > 0.0 && (c_p.hnormalized() - keypoint).norm() < 1e-12) found = j;
      }
      point_of[i].push_back(found);
    }
  }
  return point_of;
}

TEST(FeatureSimulatorTest, ClusteredPointsLieInSmallDiscsOnTheLayers) {
  const std::vector<Eigen::Vector3d> points = ClusteredScenePoints(6, 25, 0.03, 4);
  ASSERT_EQ(points.size(), 150u);
  for (int cluster = 0; cluster < 6; ++cluster) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 25; ++k) centroid += points[25 * cluster + k] / 25.0;
    const double z = points[25 * cluster].z();
    const double layer = (z + 0.2) / 0.1;
    EXPECT_NEAR(layer, std::round(layer), 1e-12) << "cluster " << cluster;
    for (int k = 0; k < 25; ++k) {
      const Eigen::Vector3d& w_p = points[25 * cluster + k];
      EXPECT_EQ(w_p.z(), z) << "cluster " << cluster << ", point " << k;
      // Within the disc of radius 0.03 about the (unknown) centre: within 0.06 of the centroid.
      EXPECT_LE((w_p - centroid).norm(), 0.06) << "cluster " << cluster << ", point " << k;
    }
  }
  EXPECT_EQ(ClusteredScenePoints(6, 25, 0.03, 4), points);
  EXPECT_NE(ClusteredScenePoints(6, 25, 0.03, 5), points);
  EXPECT_TRUE(
      ThrowsInputErrorMentioning([] { ClusteredScenePoints(0, 25, 0.03, 1); }, "cluster_count"));
  EXPECT_TRUE(
      ThrowsInputErrorMentioning([] { ClusteredScenePoints(6, 25, 0.0, 1); }, "cluster_radius_m"));
}

TEST(FeatureSimulatorTest, GridLookAlikesAreTheNeighboursOnePeriodAway) {
  const RepetitiveScene grid = GridScenePoints(5, 4, 0.04);
  ASSERT_EQ(grid.points.size(), 20u);
  ASSERT_EQ(grid.look_alikes.size(), 4u);
  EXPECT_NEAR(grid.points[0].x(), -0.08, 1e-15);
  EXPECT_NEAR(grid.points[0].y(), -0.06, 1e-15);
  const std::vector<Eigen::Vector3d> shifts = {
      {0.04, 0.0, 0.0}, {-0.04, 0.0, 0.0}, {0.0, 0.04, 0.0}, {0.0, -0.04, 0.0}};
  for (int d = 0; d < 4; ++d) {
    int past_the_edge = 0;
    for (int j = 0; j < 20; ++j) {
      const int look_alike = grid.look_alikes[d][j];
      if (look_alike < 0) {
        ++past_the_edge;
        // No grid point one period away in that direction.
        for (const Eigen::Vector3d& w_p : grid.points) {
          EXPECT_GT((w_p - grid.points[j] - shifts[d]).norm(), 1e-9);
        }
        continue;
      }
      EXPECT_LT((grid.points[look_alike] - grid.points[j] - shifts[d]).norm(), 1e-15)
          << "direction " << d << ", point " << j;
    }
    EXPECT_EQ(past_the_edge, d < 2 ? 4 : 5) << "direction " << d;  // one column or one row
  }
  EXPECT_TRUE(ThrowsInputErrorMentioning([] { GridScenePoints(1, 4, 0.04); }, "columns"));
  EXPECT_TRUE(ThrowsInputErrorMentioning([] { GridScenePoints(5, 4, -1.0); }, "period_m"));
}

// Every match whose point has a look-alike in the second image slips to it, all in one pair
// the same way; the others stay right.
TEST(FeatureSimulatorTest, LookAlikeMatchesSlipConsistentlyWithinAPair) {
  SceneStationOptions station_options;
  station_options.seed = 2;
  const SceneStations stations = SimulateSceneStations(station_options);
  const RepetitiveScene grid = GridScenePoints(24, 18, 0.04);
  FeatureSimulationOptions options = Exact(2);
  options.look_alikes = grid.look_alikes;
  options.look_alike_match_fraction = 1.0;
  const vision::FeatureSequence sequence =
      SimulateFeatureSequence(stations.cMw, grid.points, options);
  const std::vector<std::vector<int>> point_of =
      PointOfKeypoints(sequence, stations.cMw, grid.points);
  std::set<int> shifts_seen;
  for (size_t i = 0; i < sequence.matches.size(); ++i) {
    ASSERT_FALSE(sequence.matches[i].empty()) << "pair " << i;
    std::set<int> shifts;  // index into look_alikes, or -1: not slipped
    for (const auto& [first, second] : sequence.matches[i]) {
      const int point = point_of[i][first];
      const int matched = point_of[i + 1][second];
      ASSERT_GE(point, 0);
      ASSERT_GE(matched, 0);
      int shift = -1;
      for (int d = 0; d < 4; ++d) {
        if (grid.look_alikes[d][point] == matched) shift = d;
      }
      if (shift < 0) {
        EXPECT_EQ(matched, point) << "pair " << i << ": neither right nor slipped";
      }
      shifts.insert(shift);
    }
    shifts.erase(-1);
    ASSERT_EQ(shifts.size(), 1u) << "pair " << i << ": slips in several directions";
    shifts_seen.insert(*shifts.begin());
  }
  EXPECT_GT(shifts_seen.size(), 1u);  // the direction is drawn per pair
}

TEST(FeatureSimulatorTest, WithoutLookAlikesEveryExactMatchIsRight) {
  SceneStationOptions station_options;
  station_options.seed = 3;
  const SceneStations stations = SimulateSceneStations(station_options);
  const std::vector<Eigen::Vector3d> points = ClusteredScenePoints(6, 25, 0.03, 3);
  const vision::FeatureSequence sequence = SimulateFeatureSequence(stations.cMw, points, Exact(3));
  const std::vector<std::vector<int>> point_of = PointOfKeypoints(sequence, stations.cMw, points);
  for (size_t i = 0; i < sequence.matches.size(); ++i) {
    for (const auto& [first, second] : sequence.matches[i]) {
      EXPECT_EQ(point_of[i][first], point_of[i + 1][second]) << "pair " << i;
    }
  }
}

TEST(FeatureSimulatorTest, ABrokenPairHasNoMatch) {
  SceneStationOptions station_options;
  station_options.seed = 4;
  const SceneStations stations = SimulateSceneStations(station_options);
  const std::vector<Eigen::Vector3d> points = LayeredScenePoints(500, 4);
  FeatureSimulationOptions options;
  options.seed = 4;
  options.broken_pairs = {5};
  const vision::FeatureSequence sequence = SimulateFeatureSequence(stations.cMw, points, options);
  ASSERT_EQ(sequence.matches.size(), 11u);
  for (size_t i = 0; i < sequence.matches.size(); ++i) {
    EXPECT_EQ(sequence.matches[i].empty(), i == 5) << "pair " << i;
  }
  // The images themselves are as without the break.
  options.broken_pairs.clear();
  EXPECT_EQ(SimulateFeatureSequence(stations.cMw, points, options).normalized, sequence.normalized);
  options.broken_pairs = {11};
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] { SimulateFeatureSequence(stations.cMw, points, options); }, "broken_pairs"));
}

TEST(FeatureSimulatorTest, MalformedLookAlikesAreRefused) {
  SceneStationOptions station_options;
  const SceneStations stations = SimulateSceneStations(station_options);
  const RepetitiveScene grid = GridScenePoints(4, 3, 0.04);
  FeatureSimulationOptions options;
  options.look_alikes = grid.look_alikes;
  options.look_alikes[2].pop_back();
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] { SimulateFeatureSequence(stations.cMw, grid.points, options); }, "look_alikes[2]"));
  options.look_alikes = grid.look_alikes;
  options.look_alikes[0][0] = 12;
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] { SimulateFeatureSequence(stations.cMw, grid.points, options); }, "look_alikes[0]"));
  options.look_alikes = grid.look_alikes;
  options.look_alike_match_fraction = 1.5;
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] { SimulateFeatureSequence(stations.cMw, grid.points, options); },
      "look_alike_match_fraction"));
}

}  // namespace
}  // namespace eyeloop::sim
