#include "calib/subset_estimates.h"

#include "sim/station_simulator.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"
#include "test_utilities/station_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

namespace eyeloop::calib {
namespace {

using test::Pose;
using test::Rot;

using test::PosesNear;

std::vector<std::vector<int>> SubsetsOf(const std::vector<SubsetEstimate>& estimates) {
  std::vector<std::vector<int>> subsets;
  for (const SubsetEstimate& estimate : estimates) subsets.push_back(estimate.stations);
  return subsets;
}

class SubsetEstimatesTest : public test::StationFixture {
 protected:
  SubsetEstimatesTest()
      : StationFixture(2718, Pose(Rot(1.5, {0.1, 0.2, 1.0}), {0.05, -0.01, 0.06}),
                       Pose(Rot(0.3, {0, 0, 1}), {0.6, 0.1, 0.0})) {}
};

TEST_F(SubsetEstimatesTest, SubsetsAreReproducibleDistinctSortedAndOfTheRequestedSize) {
  const std::vector<Station> stations = RandomStations(15);
  for (int size : {3, 4, 7}) {
    SubsetOptions options;
    options.subset_size = size;
    options.subset_count = 25;
    options.seed = 17;
    const std::vector<SubsetEstimate> first = EstimateOnRandomSubsets(stations, options);
    const std::vector<SubsetEstimate> second = EstimateOnRandomSubsets(stations, options);
    // General exact stations: every subset determines eMc, so all 25 are kept.
    ASSERT_EQ(first.size(), 25u) << "size " << size;
    EXPECT_EQ(SubsetsOf(first), SubsetsOf(second)) << "size " << size;
    for (size_t i = 0; i < first.size(); ++i) {
      EXPECT_TRUE(test::MatricesNear(first[i].eMc.matrix(), second[i].eMc.matrix(), 0.0));
    }
    const std::vector<std::vector<int>> subsets = SubsetsOf(first);
    EXPECT_EQ(std::set<std::vector<int>>(subsets.begin(), subsets.end()).size(), subsets.size())
        << "size " << size << ": a subset was drawn twice";
    for (const std::vector<int>& subset : subsets) {
      EXPECT_EQ(static_cast<int>(subset.size()), size);
      EXPECT_TRUE(std::is_sorted(subset.begin(), subset.end()));
      EXPECT_EQ(std::adjacent_find(subset.begin(), subset.end()), subset.end());
      EXPECT_GE(subset.front(), 0);
      EXPECT_LT(subset.back(), 15);
    }
    options.seed = 18;
    EXPECT_NE(SubsetsOf(EstimateOnRandomSubsets(stations, options)), subsets) << "size " << size;
  }
}

TEST_F(SubsetEstimatesTest, FewStationsGiveOnlyTheirDistinctSubsets) {
  SubsetOptions options;
  options.subset_count = 30;
  // 4 stations have 4 subsets of 3; 3 stations one; 2 stations none.
  const std::vector<SubsetEstimate> four = EstimateOnRandomSubsets(RandomStations(4), options);
  EXPECT_LE(four.size(), 4u);
  EXPECT_GE(four.size(), 1u);
  const std::vector<std::vector<int>> subsets = SubsetsOf(four);
  EXPECT_EQ(std::set<std::vector<int>>(subsets.begin(), subsets.end()).size(), subsets.size());
  const std::vector<SubsetEstimate> three = EstimateOnRandomSubsets(RandomStations(3), options);
  ASSERT_EQ(three.size(), 1u);
  EXPECT_EQ(three.front().stations, (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(EstimateOnRandomSubsets(RandomStations(2), options).empty());
}

TEST_F(SubsetEstimatesTest, EverySubsetEstimateOfExactStationsIsTheTruth) {
  const std::vector<Station> stations = RandomStations(12);
  SubsetOptions options;
  options.subset_count = 40;
  const std::vector<SubsetEstimate> estimates = EstimateOnRandomSubsets(stations, options);
  ASSERT_EQ(estimates.size(), 40u);
  for (const SubsetEstimate& estimate : estimates)
    EXPECT_TRUE(PosesNear(estimate.eMc, eMc_, 1e-9, 1e-9));
  const HandEyeEstimate mean = SubsetMean(stations, options, RobustMeanOptions{});
  ASSERT_EQ(mean.observability, Observability::kFull) << mean.message;
  EXPECT_TRUE(PosesNear(mean.eMc, eMc_, 1e-9, 1e-9));
  EXPECT_EQ(mean.method, "subset-mean");
  EXPECT_EQ(mean.inliers.size(), stations.size());
}

TEST_F(SubsetEstimatesTest, SubsetsThatDetermineNothingAreDropped) {
  // Pure translations: no subset is kFull, so no estimate and an unobservable mean.
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 8; ++i) {
    fMe.push_back(start *
                  Pose(Eigen::Matrix3d::Identity(), {0.04 * (i % 3), 0.05 * (i % 2), 0.02 * i}));
  }
  const std::vector<Station> stations = test::StationsFromRobotPoses(fMe, eMc_, fMo_);
  SubsetOptions options;
  EXPECT_TRUE(EstimateOnRandomSubsets(stations, options).empty());
  const HandEyeEstimate mean = SubsetMean(stations, options, RobustMeanOptions{});
  EXPECT_EQ(mean.observability, Observability::kUnobservable);
  EXPECT_FALSE(mean.message.empty());
}

// RR-3507 3.3: the robust mean of subset estimates resists wrong stations that spoil the linear
// method on all of them (here by 0.07 to 0.38 rad and 12 to 30 cm, against a few mrad and mm),
// or make it say that no rigid eMc explains all the motions (rigidity.h).
TEST(SubsetMeanTest, RobustMeanBeatsTheLinearMethodWithOutliers) {
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    sim::StationSimulationOptions simulation;
    simulation.station_count = 20;
    simulation.outlier_fraction = 0.2;
    simulation.seed = seed;
    const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
    SubsetOptions options;  // 30 subsets of 3, averaged by the default Huber M-estimator
    options.seed = seed;
    const HandEyeEstimate robust = SubsetMean(simulated.stations, options, RobustMeanOptions{});
    const HandEyeEstimate linear = SolveLinear(simulated.stations);
    ASSERT_EQ(robust.observability, Observability::kFull) << robust.message;
    const Eigen::Isometry3d& truth = simulated.eMc;
    EXPECT_TRUE(PosesNear(robust.eMc, truth, 0.01, 0.01)) << "seed " << seed;
    if (!linear.IsRotationUsable()) {
      EXPECT_EQ(linear.observability, Observability::kInconsistent) << linear.message;
      continue;
    }
    const double robust_angle = test::RotationErrorRad(robust.eMc.linear(), truth.linear());
    const double linear_angle = test::RotationErrorRad(linear.eMc.linear(), truth.linear());
    const double robust_distance = (robust.eMc.translation() - truth.translation()).norm();
    const double linear_distance = (linear.eMc.translation() - truth.translation()).norm();
    EXPECT_LT(10.0 * robust_angle, linear_angle) << "seed " << seed;
    EXPECT_LT(10.0 * robust_distance, linear_distance) << "seed " << seed;
  }
}

}  // namespace
}  // namespace eyeloop::calib
