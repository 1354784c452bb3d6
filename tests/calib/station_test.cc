#include "calib/station.h"

#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>

namespace eyeloop::calib {
namespace {

using test::MatricesNear;

// The mapping the header states: with A = cMo_i inv(cMo_j), B = inv(fMe_i) fMe_j and X = cMe,
// A X = X B holds exactly for every pair.
TEST(StationTest, MotionsSatisfyAXEqualsXBWithXEqualCMe) {
  std::mt19937 rng(7);
  const Eigen::Isometry3d eMc = test::RandomPose(rng, 3.0, 0.2);
  const Eigen::Isometry3d fMo = test::RandomPose(rng, 3.0, 1.0);
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 6; ++i) fMe.push_back(test::RandomPose(rng, 3.0, 1.0));
  const auto stations = test::StationsFromRobotPoses(fMe, eMc, fMo);
  const Eigen::Isometry3d X = eMc.inverse();
  for (const Motion& motion : MotionsFromStations(stations, PairSelection::kConsecutiveAndLong)) {
    EXPECT_TRUE(MatricesNear((motion.A * X).matrix(), (X * motion.B).matrix(), 1e-12));
  }
}

TEST(StationTest, PairSelectionIsLinearInTheNumberOfStations) {
  std::vector<Station> stations(100);
  EXPECT_EQ(MotionsFromStations(stations, PairSelection::kConsecutive).size(), 99u);
  const auto motions = MotionsFromStations(stations, PairSelection::kConsecutiveAndLong);
  EXPECT_EQ(motions.size(), 99u + 50u);
  EXPECT_LT(motions.size(), 2 * stations.size());
  // Three stations give every pair.
  std::vector<Station> three(3);
  EXPECT_EQ(MotionsFromStations(three, PairSelection::kConsecutiveAndLong).size(), 3u);
}

TEST(StationTest, EyeToHandFormSolvesForFMc) {
  std::mt19937 rng(11);
  const Eigen::Isometry3d fMc = test::RandomPose(rng, 3.0, 1.0);
  const Eigen::Isometry3d eMo = test::RandomPose(rng, 3.0, 0.1);
  std::vector<Station> stations;
  for (int i = 0; i < 4; ++i) {
    Station station;
    station.fMe = test::RandomPose(rng, 3.0, 1.0);
    station.cMo = fMc.inverse() * station.fMe * eMo;
    stations.push_back(station);
  }
  // In eye-in-hand form the invariant eMf_i * fMc * cMo_i = eMo must hold.
  for (const Station& station : ToEyeInHandForm(stations)) {
    EXPECT_TRUE(MatricesNear((station.fMe * fMc * station.cMo).matrix(), eMo.matrix(), 1e-12));
  }
}

}  // namespace
}  // namespace eyeloop::calib
