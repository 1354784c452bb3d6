// calib/rigidity.h, and what it makes of SolveLinear and Calibrate: data that no rigid eMc
// explains are called inconsistent, never determined; noisy rigid data are not.
#include "calib/rigidity.h"

#include "calib/kronecker.h"
#include "calib/pipeline.h"
#include "core/input_error.h"
#include "core/units.h"
#include "sim/station_simulator.h"
#include "test_utilities/random_poses.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace eyeloop::calib {
namespace {

using ::testing::HasSubstr;

sim::SimulatedStations NoisyStations(double rotation_noise_rad, std::uint32_t seed = 7) {
  sim::StationSimulationOptions options;
  options.camera_rotation_noise_rad = rotation_noise_rad;
  options.seed = seed;
  return sim::SimulateStations(options);
}

// The robot reports one orientation throughout while the camera turns: only the robot's
// translations are kept, and the camera's rotations are left unexplained.
std::vector<Station> RobotThatNeverRotates(std::vector<Station> stations) {
  for (Station& station : stations) station.fMe.linear() = stations.front().fMe.linear();
  return stations;
}

// Camera poses paired with the next station's robot pose.
std::vector<Station> ShiftedByOne(const std::vector<Station>& stations) {
  std::vector<Station> shifted;
  for (size_t i = 0; i + 1 < stations.size(); ++i) {
    shifted.push_back({stations[i].fMe, stations[i + 1].cMo});
  }
  return shifted;
}

TEST(RigidityTest, NoisyRigidDataKeepTheInvariantsAndAreDetermined) {
  // 0.5 deg per axis of camera rotation noise: several times what a calibration target gives.
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const sim::SimulatedStations data = NoisyStations(0.5 * kDegree, seed);
    const std::vector<Motion> motions =
        MotionsFromStations(data.stations, PairSelection::kConsecutiveAndLong);
    EXPECT_FALSE(RotationInvariantViolation(motions).has_value()) << "seed " << seed;
    EXPECT_FALSE(RotationResidualViolation(motions, data.eMc.linear().transpose()).has_value())
        << "seed " << seed;
    const HandEyeEstimate estimate = SolveLinear(data.stations);
    EXPECT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  }
}

TEST(RigidityTest, ARobotThatNeverRotatesWhileTheCameraDoesIsInconsistent) {
  const sim::SimulatedStations data = NoisyStations(1e-3);
  const std::vector<Station> stations = RobotThatNeverRotates(data.stations);
  const std::optional<std::string> violation = RotationInvariantViolation(
      MotionsFromStations(stations, PairSelection::kConsecutiveAndLong));
  ASSERT_TRUE(violation.has_value());
  EXPECT_THAT(*violation, HasSubstr("rotation angles differ"));

  for (const ScaleModel scale : {ScaleModel::kMetric, ScaleModel::kCommon}) {
    LinearOptions options;
    options.scale = scale;
    const HandEyeEstimate linear = SolveLinear(stations, options);
    EXPECT_EQ(linear.observability, Observability::kInconsistent) << ToString(scale);
    EXPECT_FALSE(linear.IsRotationUsable());
    EXPECT_THAT(linear.message, HasSubstr("no rigid eMc"));
  }
  PipelineOptions pipeline;
  const HandEyeEstimate calibrated = Calibrate(stations, pipeline);
  EXPECT_EQ(calibrated.observability, Observability::kInconsistent) << calibrated.message;

  // Control: the same stations with the robot's rotations are determined.
  EXPECT_EQ(Calibrate(data.stations, pipeline).observability, Observability::kFull);
}

TEST(RigidityTest, StationsPairedWithTheWrongRobotPoseAreInconsistent) {
  const sim::SimulatedStations data = NoisyStations(1e-3);
  const HandEyeEstimate linear = SolveLinear(ShiftedByOne(data.stations));
  EXPECT_EQ(linear.observability, Observability::kInconsistent) << linear.message;
  EXPECT_EQ(Calibrate(ShiftedByOne(data.stations)).observability, Observability::kInconsistent);

  // Control: the same 19 stations correctly paired.
  const std::vector<Station> paired(data.stations.begin(), data.stations.end() - 1);
  EXPECT_EQ(SolveLinear(paired).observability, Observability::kFull);
}

// Motions whose rotation angles agree but whose axes no single rotation maps onto each other:
// the invariant holds, the best-fitting rotation still leaves them unexplained.
TEST(RigidityTest, EqualAnglesAboutUnrelatedAxesLeaveAResidualNoRotationExplains) {
  std::mt19937 rng(3);
  std::vector<Motion> motions;
  for (int k = 0; k < 12; ++k) {
    const Eigen::Isometry3d B = test::RandomPose(rng, 1.0, 0.3);
    Eigen::Isometry3d A = test::RandomPose(rng, 1.0, 0.3);
    A.linear() = Eigen::AngleAxisd(Eigen::AngleAxisd(B.linear()).angle(),
                                   Eigen::AngleAxisd(A.linear()).axis())
                     .toRotationMatrix();
    motions.push_back({A, B, k, k + 1});
  }
  EXPECT_FALSE(RotationInvariantViolation(motions).has_value());
  const HandEyeEstimate estimate = SolveLinear(motions);
  EXPECT_EQ(estimate.observability, Observability::kInconsistent) << estimate.message;
  EXPECT_THAT(estimate.message, HasSubstr("rotation residual"));

  // Control: motions made rigid by one rotation X are determined.
  const Eigen::Matrix3d cRe = test::Rot(0.7, {1, 2, 3});
  for (Motion& motion : motions) motion.A.linear() = cRe * motion.B.linear() * cRe.transpose();
  EXPECT_FALSE(RotationResidualViolation(motions, cRe).has_value());
}

TEST(RigidityTest, NonFiniteOrHugePosesAreBadInputNamingTheStation) {
  std::vector<Station> stations = NoisyStations(1e-3).stations;
  stations[4].cMo.translation().x() = 1e200;
  try {
    SolveLinear(stations);
    FAIL() << "no InputError";
  } catch (const InputError& error) {
    EXPECT_THAT(error.what(), HasSubstr("station 4 (0-based): cMo: translation x: 1e+200 m is beyond"));
  }
  EXPECT_THROW(Calibrate(stations), InputError);
  stations[4].cMo.translation().x() = std::nan("");
  EXPECT_THROW(SolveLinear(stations), InputError);
  EXPECT_THROW(RefineMaximumLikelihood(stations, Eigen::Isometry3d::Identity()), InputError);
  // Control: the same stations with a plausible coordinate.
  stations[4].cMo.translation().x() = 0.1;
  EXPECT_NO_THROW(SolveLinear(stations));
}

}  // namespace
}  // namespace eyeloop::calib
