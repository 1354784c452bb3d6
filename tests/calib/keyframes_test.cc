#include "calib/keyframes.h"

#include "core/input_error.h"
#include "core/rotation.h"
#include "sim/station_simulator.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace eyeloop::calib {
namespace {

using test::MatricesNear;
using test::Pose;
using test::Rot;

// The simulator's camera noise: 1 mrad, 0.5 mm laterally and 1.5 mm in depth.
sim::SimulatedStations Simulated(int count, std::uint32_t seed, double noise_factor = 1.0) {
  sim::StationSimulationOptions options;
  options.station_count = count;
  options.seed = seed;
  options.camera_rotation_noise_rad *= noise_factor;
  options.camera_translation_noise_m *= noise_factor;
  return sim::SimulateStations(options);
}

KeyframeOptions SimulatorNoise() {
  KeyframeOptions options;
  options.camera_rotation_noise_rad = 1e-3;
  options.camera_translation_noise_m = 1.5e-3;
  options.robot_rotation_noise_rad = 0.0;
  options.robot_translation_noise_m = 0.0;
  return options;
}

// The angle sigma of a motion under SimulatorNoise: sqrt(2) * 1 mrad.
const double kAngleSigma = std::sqrt(2.0) * 1e-3;

TEST(RecentValuesTest, KeepsTheLastCapacityValuesOldestFirst) {
  RecentValues values(3);
  EXPECT_EQ(values.size(), 0);
  EXPECT_TRUE(values.InOrder().empty());
  for (double v : {1.0, 2.0}) values.Push(v);
  EXPECT_EQ(values.InOrder(), (std::vector<double>{1.0, 2.0}));
  for (double v : {3.0, 4.0, 5.0}) values.Push(v);
  EXPECT_EQ(values.size(), 3);
  EXPECT_EQ(values.capacity(), 3);
  EXPECT_EQ(values.InOrder(), (std::vector<double>{3.0, 4.0, 5.0}));
  EXPECT_THROW(RecentValues(0), InputError);
}

TEST(RecentValuesTest, RobustSigmaOfGaussiansIsTheirSigma) {
  std::mt19937 rng(1);
  std::normal_distribution<double> normal(0.0, 0.3);
  std::vector<double> values;
  for (int k = 0; k < 20000; ++k) values.push_back(normal(rng));
  EXPECT_NEAR(RobustSigma(values), 0.3, 0.015);
  // A minority of gross errors does not move it much.
  for (int k = 0; k < 2000; ++k) values.push_back(100.0);
  EXPECT_NEAR(RobustSigma(values), 0.3, 0.05);
  EXPECT_EQ(RobustSigma({}), 0.0);
}

// The first station is the keyframe, the second pending, the third confirms the second: the
// emitted motion is RR-3507's A = cMo_0 inv(cMo_1), B = inv(fMe_0) fMe_1.
TEST(KeyframeSelectorTest, MotionsChainKeyframeToKeyframeInAndreffsConvention) {
  const std::vector<Station> stations = Simulated(4, 2).stations;
  KeyframeSelector selector(SimulatorNoise());
  EXPECT_EQ(selector.Observe(stations[0], 0.0).decision, KeyframeDecision::kFirst);
  const KeyframeResult second = selector.Observe(stations[1], 0.1);
  EXPECT_EQ(second.decision, KeyframeDecision::kPending);
  EXPECT_FALSE(second.motion.has_value());
  ASSERT_TRUE(selector.pending().has_value());
  EXPECT_EQ(selector.pending()->index, 1);
  const KeyframeResult third = selector.Observe(stations[2], 0.2);
  ASSERT_EQ(third.decision, KeyframeDecision::kAccepted);
  ASSERT_TRUE(third.motion.has_value());
  const Motion expected = MotionBetween(stations, 0, 1);
  EXPECT_TRUE(MatricesNear(third.motion->A.matrix(), expected.A.matrix(), 1e-12));
  EXPECT_TRUE(MatricesNear(third.motion->B.matrix(), expected.B.matrix(), 1e-12));
  EXPECT_TRUE(MatricesNear(third.motion->A.matrix(),
                           (stations[0].cMo * stations[1].cMo.inverse()).matrix(), 1e-12));
  EXPECT_EQ(third.motion->from, 0);
  EXPECT_EQ(third.motion->to, 1);
  EXPECT_EQ(selector.keyframe()->index, 1);
  EXPECT_EQ(selector.pending()->index, 2);
  const KeyframeResult fourth = selector.Observe(stations[3], 0.3);
  ASSERT_TRUE(fourth.motion.has_value());
  EXPECT_EQ(fourth.motion->from, 1);
  EXPECT_EQ(fourth.motion->to, 2);
  EXPECT_EQ(selector.counts().accepted, 2);
  EXPECT_EQ(selector.counts().stations, 4);
}

// Near convergence: a motion small against the noise is no keyframe, and the next large motion
// is measured from the keyframe, not from the dropped station.
TEST(KeyframeSelectorTest, SmallMotionsAreNotKeyframes) {
  const Eigen::Isometry3d eMc = sim::DefaultHandEye(3);
  const Eigen::Isometry3d fMo = Pose(Rot(0.3, {0, 0, 1}), {0.6, 0.1, 0.0});
  const Eigen::Isometry3d start = fMo * Pose(Rot(M_PI, {1, 0, 0}), {0, 0, 0.5}) * eMc.inverse();
  const std::vector<Eigen::Isometry3d> fMe = {
      start, start * Pose(Rot(0.01, {1, 0, 0}), {0.003, 0, 0}),  // 0.6 degree, 3 mm: too close
      start * Pose(Rot(0.02, {0, 1, 0}), {0, 0.004, 0}),         // still too close
      start * Pose(Rot(0.2, {1, 1, 0}), {0.02, 0, 0.01})};
  const std::vector<Station> stations = test::StationsFromRobotPoses(fMe, eMc, fMo);
  KeyframeSelector selector(SimulatorNoise());
  selector.Observe(stations[0], 0.0);
  EXPECT_EQ(selector.Observe(stations[1], 0.1).decision, KeyframeDecision::kTooClose);
  EXPECT_EQ(selector.Observe(stations[2], 0.2).decision, KeyframeDecision::kTooClose);
  EXPECT_EQ(selector.Observe(stations[3], 0.3).decision, KeyframeDecision::kPending);
  EXPECT_EQ(selector.counts().too_close, 2);
  // The thresholds follow the noise too: with 20 times the noise, 0.2 rad is still small
  // (min_motion_to_noise * sqrt(2) * 20 mrad = 0.57 rad).
  KeyframeOptions noisy = SimulatorNoise();
  noisy.camera_rotation_noise_rad = 0.02;
  noisy.camera_translation_noise_m = 0.02;
  KeyframeSelector cautious(noisy);
  cautious.Observe(stations[0], 0.0);
  EXPECT_EQ(cautious.Observe(stations[3], 0.3).decision, KeyframeDecision::kTooClose);
}

// A wrong detection: the camera's rotation angle differs from the robot's by 10 sigma. Made by
// turning the station's camera about the motion's own axis, so the angle alone changes.
TEST(KeyframeSelectorTest, RejectsAMotionWhoseCameraAngleDiffersByTenSigma) {
  std::vector<Station> stations = Simulated(12, 4).stations;
  const int bad = 6;
  const Motion good = MotionBetween(stations, bad - 1, bad);
  const Eigen::Vector3d n_A = RotationLog(good.A.linear()).normalized();
  // A' = A * Rot(delta, n_A): angle(R_A') = angle(R_A) + delta, t_A unchanged.
  const double delta = 10.0 * kAngleSigma;
  stations[bad].cMo = Pose(Rot(-delta, n_A), Eigen::Vector3d::Zero()) * stations[bad].cMo;
  const Motion wrong = MotionBetween(stations, bad - 1, bad);
  EXPECT_NEAR(RotationAngle(wrong.A.linear()) - RotationAngle(good.A.linear()), delta, 1e-12);

  KeyframeSelector selector(SimulatorNoise());
  std::vector<Motion> emitted;
  for (int k = 0; k < static_cast<int>(stations.size()); ++k) {
    const KeyframeResult result = selector.Observe(stations[k], 0.1 * k);
    if (k == bad) {
      EXPECT_EQ(result.decision, KeyframeDecision::kRejectedAngle);
      // 10 sigma of the motion's own noise from the invariant, the gate at 4 sigma.
      EXPECT_NEAR(result.angle_difference_rad, delta, 3.0 * kAngleSigma);
      EXPECT_NEAR(result.angle_sigma_rad, kAngleSigma, 0.3 * kAngleSigma);
    } else if (k > 1) {
      EXPECT_EQ(result.decision, KeyframeDecision::kAccepted) << "station " << k;
    }
    if (result.motion) emitted.push_back(*result.motion);
  }
  EXPECT_EQ(selector.counts().rejected_angle, 1);
  EXPECT_EQ(selector.counts().rejected_pitch, 0);
  for (const Motion& motion : emitted) {
    EXPECT_NE(motion.from, bad);
    EXPECT_NE(motion.to, bad);
  }
  // The station after the bad one chains from the one before it.
  ASSERT_GE(emitted.size(), 6u);
  EXPECT_EQ(emitted[bad - 1].from, bad - 1);
  EXPECT_EQ(emitted[bad - 1].to, bad + 1);
}

// The same offset at 2 sigma is noise: the gate lets it through.
TEST(KeyframeSelectorTest, AcceptsAMotionWithinTheGate) {
  std::vector<Station> stations = Simulated(8, 4, 0.0).stations;  // exact
  const int shifted = 4;
  const Eigen::Vector3d n_A =
      RotationLog(MotionBetween(stations, shifted - 1, shifted).A.linear()).normalized();
  stations[shifted].cMo =
      Pose(Rot(-2.0 * kAngleSigma, n_A), Eigen::Vector3d::Zero()) * stations[shifted].cMo;
  KeyframeSelector selector(SimulatorNoise());
  for (int k = 0; k < static_cast<int>(stations.size()); ++k) selector.Observe(stations[k], k);
  EXPECT_EQ(selector.counts().rejected_angle + selector.counts().rejected_pitch, 0);
  EXPECT_EQ(selector.counts().accepted, static_cast<std::int64_t>(stations.size()) - 2);
}

// A detection off along the motion's rotation axis keeps the angle and breaks the pitch.
TEST(KeyframeSelectorTest, RejectsAScrewPitchMismatch) {
  std::vector<Station> stations = Simulated(10, 5).stations;
  const int bad = 5;
  const Motion good = MotionBetween(stations, bad - 1, bad);
  const Eigen::Vector3d n_A = RotationLog(good.A.linear()).normalized();
  // A' = Translate(d n_A) * A, so cMo' = inv(A') cMo_keyframe.
  const Eigen::Isometry3d A_wrong = Pose(Eigen::Matrix3d::Identity(), 0.05 * n_A) * good.A;
  stations[bad].cMo = A_wrong.inverse() * stations[bad - 1].cMo;
  KeyframeSelector selector(SimulatorNoise());
  for (int k = 0; k < static_cast<int>(stations.size()); ++k) {
    const KeyframeResult result = selector.Observe(stations[k], k);
    if (k == bad) {
      EXPECT_EQ(result.decision, KeyframeDecision::kRejectedPitch);
      EXPECT_NEAR(result.pitch_difference_m, 0.05, 0.01);
      EXPECT_NEAR(result.angle_difference_rad, 0.0, 4.0 * kAngleSigma);
    }
  }
  EXPECT_EQ(selector.counts().rejected_pitch, 1);
  EXPECT_EQ(selector.counts().rejected_angle, 0);
  // Without metric camera translations the pitch is not compared.
  KeyframeOptions no_pitch = SimulatorNoise();
  no_pitch.check_pitch = false;
  KeyframeSelector blind(no_pitch);
  for (int k = 0; k < static_cast<int>(stations.size()); ++k) blind.Observe(stations[k], k);
  EXPECT_EQ(blind.counts().rejected_pitch, 0);
}

// A wrong detection that keeps both invariants (its motion conjugated by a rotation: same angle,
// same pitch) passes the gate and becomes the pending keyframe; the next two stations fail
// against it but pass against the confirmed keyframe, so the wrong one is dropped unused.
TEST(KeyframeSelectorTest, AWrongPendingKeyframeIsReplaced) {
  std::vector<Station> stations = Simulated(8, 6, 0.0).stations;  // exact
  const int bad = 3;
  const Eigen::Isometry3d C = Pose(Rot(0.4, {1, 0, 0}), Eigen::Vector3d::Zero());
  const Eigen::Isometry3d A_wrong = C * MotionBetween(stations, bad - 1, bad).A * C.inverse();
  stations[bad].cMo = A_wrong.inverse() * stations[bad - 1].cMo;
  KeyframeSelector selector(SimulatorNoise());
  std::vector<Motion> emitted;
  for (int k = 0; k < static_cast<int>(stations.size()); ++k) {
    const KeyframeResult result = selector.Observe(stations[k], k);
    if (k == bad) {
      EXPECT_EQ(result.decision, KeyframeDecision::kAccepted);  // passes the gate
    } else if (k == bad + 1) {
      EXPECT_NE(result.decision, KeyframeDecision::kAccepted);
    } else if (k == bad + 2) {
      EXPECT_EQ(result.decision, KeyframeDecision::kReplaced);
    }
    if (result.motion) emitted.push_back(*result.motion);
  }
  EXPECT_EQ(selector.counts().replaced, 1);
  for (const Motion& motion : emitted) {
    EXPECT_NE(motion.to, bad);
    EXPECT_NE(motion.from, bad);
  }
  bool bridged = false;
  for (const Motion& motion : emitted) bridged |= motion.from == bad - 1 && motion.to == bad + 2;
  EXPECT_TRUE(bridged);
}

// The target moved: every motion from the old keyframes breaks the invariants, so after
// max_consecutive_rejections the keyframe restarts and the chain resumes.
TEST(KeyframeSelectorTest, RestartsAfterTooManyRejectionsInARow) {
  const sim::SimulatedStations first = Simulated(6, 7, 0.0);
  sim::StationSimulationOptions options;
  options.station_count = 8;
  options.seed = 8;
  options.camera_rotation_noise_rad = 0.0;
  options.camera_translation_noise_m = 0.0;
  const Eigen::Isometry3d moved_target =
      first.fMo * Pose(Rot(0.3, {0, 1, 0}), Eigen::Vector3d(0.05, 0.0, 0.0));
  const std::vector<Station> second =
      sim::SimulateStations(options, first.eMc, moved_target).stations;
  KeyframeOptions keyframes = SimulatorNoise();
  keyframes.max_consecutive_rejections = 3;
  KeyframeSelector selector(keyframes);
  double time = 0.0;
  for (const Station& station : first.stations) selector.Observe(station, time += 1.0);
  const std::int64_t accepted_before = selector.counts().accepted;
  std::vector<KeyframeDecision> decisions;
  for (const Station& station : second) {
    decisions.push_back(selector.Observe(station, time += 1.0).decision);
  }
  EXPECT_EQ(selector.counts().restarts, 1);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(decisions[k] == KeyframeDecision::kRejectedAngle ||
                decisions[k] == KeyframeDecision::kRejectedPitch)
        << k << ": " << ToString(decisions[k]);
  }
  EXPECT_EQ(decisions[3], KeyframeDecision::kPending);  // the first after the restart
  EXPECT_EQ(decisions[4], KeyframeDecision::kAccepted);
  EXPECT_GT(selector.counts().accepted, accepted_before);
}

TEST(KeyframeSelectorTest, AnOldKeyframeRestarts) {
  const std::vector<Station> stations = Simulated(3, 9).stations;
  KeyframeOptions options = SimulatorNoise();
  options.max_keyframe_age_s = 2.0;
  KeyframeSelector selector(options);
  selector.Observe(stations[0], 0.0);
  EXPECT_EQ(selector.Observe(stations[1], 5.0).decision, KeyframeDecision::kRestarted);
  EXPECT_EQ(selector.keyframe()->index, 1);
  EXPECT_EQ(selector.Observe(stations[2], 6.0).decision, KeyframeDecision::kPending);
}

// A selector that has seen 200 stations with a noise model ten times too optimistic.
KeyframeSelector OptimisticSelector() {
  const std::vector<Station> stations = Simulated(200, 10).stations;
  KeyframeOptions options = SimulatorNoise();
  options.camera_rotation_noise_rad /= 10.0;
  options.camera_translation_noise_m /= 10.0;
  options.min_rotation_rad = 0.0;
  options.min_translation_m = 0.0;
  KeyframeSelector selector(options);
  for (size_t k = 0; k < stations.size(); ++k) selector.Observe(stations[k], k);
  return selector;
}

// A noise model ten times too optimistic would reject everything; the robust scale of the
// recent candidates widens the gate.
TEST(KeyframeSelectorTest, TheNoiseScaleCorrectsAnOptimisticModel) {
  const KeyframeSelector selector = OptimisticSelector();
  EXPECT_GT(selector.noise_scale(), 5.0);
  EXPECT_LT(selector.noise_scale(), 20.0);
  EXPECT_GT(selector.counts().accepted, 150);
}

// After a changed eMc the candidates that spanned it (knock-sized differences) no longer widen the
// gate: kept, their scale raised the motion a keyframe needs beyond the arm's (a 5 deg knock in
// the first second left the updater without a single motion for the whole mission).
TEST(KeyframeSelectorTest, ForgettingAChangedMountRestartsTheNoiseScale) {
  KeyframeSelector selector = OptimisticSelector();
  ASSERT_GT(selector.noise_scale(), 5.0);
  const long accepted = selector.counts().accepted;
  selector.Forget();
  EXPECT_DOUBLE_EQ(selector.noise_scale(), 1.0);
  EXPECT_EQ(selector.counts().accepted, accepted);  // the counts are kept
}

TEST(KeyframeSelectorTest, ASavedStateContinuesIdentically) {
  const std::vector<Station> stations = Simulated(40, 11).stations;
  KeyframeSelector original(SimulatorNoise());
  for (int k = 0; k < 20; ++k) original.Observe(stations[k], k);
  KeyframeSelector restored(SimulatorNoise(), original.state());
  for (int k = 20; k < 40; ++k) {
    const KeyframeResult a = original.Observe(stations[k], k);
    const KeyframeResult b = restored.Observe(stations[k], k);
    ASSERT_EQ(a.decision, b.decision);
    ASSERT_EQ(a.motion.has_value(), b.motion.has_value());
    if (a.motion) {
      EXPECT_TRUE(MatricesNear(a.motion->A.matrix(), b.motion->A.matrix(), 0.0));
    }
    EXPECT_EQ(a.angle_difference_rad, b.angle_difference_rad);
  }
  EXPECT_EQ(original.state().normalized_differences, restored.state().normalized_differences);
  EXPECT_EQ(original.counts().accepted, restored.counts().accepted);
}

TEST(KeyframeSelectorTest, BadInputIsRefused) {
  KeyframeOptions options;
  options.gate_sigmas = 0.0;
  EXPECT_THROW(KeyframeSelector{options}, InputError);
  options = KeyframeOptions();
  options.camera_rotation_noise_rad = -1.0;
  EXPECT_THROW(KeyframeSelector{options}, InputError);
  options = KeyframeOptions();
  options.noise_window = 0;
  EXPECT_THROW(KeyframeSelector{options}, InputError);

  const std::vector<Station> stations = Simulated(3, 12).stations;
  KeyframeSelector selector;
  selector.Observe(stations[0], 1.0);
  try {
    selector.Observe(stations[1], 0.5);
    ADD_FAILURE() << "accepted a time going backwards";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("station 1: time 0.5 s is earlier"), std::string::npos)
        << error.what();
  }
  Station broken = stations[1];
  broken.cMo.linear() *= 1.1;
  try {
    selector.Observe(broken, 2.0);
    ADD_FAILURE() << "accepted a camera pose that is not rigid";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("cMo"), std::string::npos) << error.what();
  }
  EXPECT_THROW(selector.Observe(stations[1], std::nan("")), InputError);
}

}  // namespace
}  // namespace eyeloop::calib
