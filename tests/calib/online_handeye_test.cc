#include "calib/online_handeye.h"
#include "io/online_handeye_state.h"

#include "calib/kronecker.h"
#include "core/input_error.h"
#include "core/rotation.h"
#include "sim/station_simulator.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>
#include <malloc.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <random>
#include <string>
#include <vector>

// Every operator new in this test binary is counted, so that a test can show that an update
// allocates nothing (Eigen's own heap goes through malloc: mallinfo2 watches that).
namespace {
std::atomic<long> allocation_count{0};
}  // namespace

void* operator new(std::size_t size) {
  ++allocation_count;
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }

namespace eyeloop::calib {
namespace {

namespace fs = std::filesystem;
using test::MatricesNear;
using test::Pose;
using test::PosesNear;
using test::Rot;

constexpr double kCameraRotationNoise = 1e-3;     // the simulator's defaults
constexpr double kCameraTranslationNoise = 5e-4;  // x, y; z three times more

// The camera-pose noise of sim::SimulateStations, applied to exact stations.
std::vector<Station> WithCameraNoise(std::vector<Station> stations, std::mt19937& rng,
                                     double rotation_noise = kCameraRotationNoise,
                                     double translation_noise = kCameraTranslationNoise) {
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Station& station : stations) {
    const Eigen::Vector3d w{normal(rng), normal(rng), normal(rng)};
    station.cMo.linear() = RotationExp(rotation_noise * w) * station.cMo.linear();
    station.cMo.translation() +=
        translation_noise * Eigen::Vector3d{normal(rng), normal(rng), 3.0 * normal(rng)};
  }
  return stations;
}

std::vector<Station> Simulated(int count, std::uint32_t seed, double scale = 1.0) {
  sim::StationSimulationOptions options;
  options.station_count = count;
  options.seed = seed;
  options.scale = scale;
  return sim::SimulateStations(options).stations;
}

// Options whose keyframe noise matches the simulator's.
OnlineOptions SimulatorOptions(Forgetting forgetting = Forgetting::kDirectional) {
  OnlineOptions options;
  options.forgetting = forgetting;
  options.keyframes.camera_rotation_noise_rad = kCameraRotationNoise;
  options.keyframes.camera_translation_noise_m = 3.0 * kCameraTranslationNoise;
  options.keyframes.robot_rotation_noise_rad = 0.0;
  options.keyframes.robot_translation_noise_m = 0.0;
  return options;
}

::testing::AssertionResult SameEstimate(const HandEyeEstimate& online, const HandEyeEstimate& batch,
                                        double tolerance) {
  if (online.observability != batch.observability) {
    return ::testing::AssertionFailure()
           << "verdicts " << ToString(online.observability) << " (online) and "
           << ToString(batch.observability) << " (batch): " << online.message << " / "
           << batch.message;
  }
  if (online.observability == Observability::kUnobservable) return ::testing::AssertionSuccess();
  ::testing::AssertionResult poses =
      MatricesNear(online.eMc.matrix(), batch.eMc.matrix(), tolerance);
  if (!poses) return poses << " (eMc)";
  if (online.scale.has_value() != batch.scale.has_value() ||
      (online.scale && std::abs(*online.scale - *batch.scale) > tolerance)) {
    return ::testing::AssertionFailure() << "scales differ";
  }
  if (online.scale_observable != batch.scale_observable) {
    return ::testing::AssertionFailure() << "scale observability differs";
  }
  if (online.free_translation_axis.has_value() != batch.free_translation_axis.has_value()) {
    return ::testing::AssertionFailure() << "one has a free axis, the other not";
  }
  if (online.free_translation_axis) {
    ::testing::AssertionResult axes =
        MatricesNear(*online.free_translation_axis, *batch.free_translation_axis, tolerance);
    if (!axes) return axes << " (free axis)";
  }
  return ::testing::AssertionSuccess();
}

class EqualsBatchTest : public ::testing::TestWithParam<ScaleModel> {};

// Fed the same motions, the updater without forgetting equals SolveLinear after every motion:
// the same verdict, eMc, scale, free axis.
TEST_P(EqualsBatchTest, WithoutForgettingEqualsTheBatchMethodAfterEveryMotion) {
  const ScaleModel model = GetParam();
  const std::vector<Station> stations = Simulated(25, 4, model == ScaleModel::kMetric ? 1.0 : 0.5);
  const std::vector<Motion> motions = MotionsFromStations(
      stations, model == ScaleModel::kPerMotion ? PairSelection::kConsecutive
                                                : PairSelection::kConsecutiveAndLong);
  OnlineOptions options;
  options.forgetting = Forgetting::kNone;
  options.linear.scale = model;
  OnlineHandEye updater(options);
  EXPECT_EQ(updater.Solve().estimate.observability, Observability::kUnobservable);
  std::vector<Motion> prefix;
  for (const Motion& motion : motions) {
    updater.AddMotion(motion);
    prefix.push_back(motion);
    const HandEyeEstimate batch = SolveLinear(prefix, options.linear);
    const OnlineEstimate online = updater.Solve();
    ASSERT_TRUE(SameEstimate(online.estimate, batch, 1e-9)) << "after " << prefix.size();
    EXPECT_EQ(online.estimate.motion_count, static_cast<int>(prefix.size()));
  }
  const OnlineEstimate last = updater.Solve();
  EXPECT_EQ(last.estimate.observability, Observability::kFull);
  EXPECT_EQ(last.effective_motion_count, static_cast<double>(motions.size()));
  EXPECT_NEAR(last.rotation_noise_rad, RotationNoiseFromInvariants(motions), 1e-15);
  if (model == ScaleModel::kCommon) {
    ASSERT_TRUE(last.estimate.scale.has_value());
    EXPECT_NEAR(*last.estimate.scale, 0.5, 0.01);
  }
}

INSTANTIATE_TEST_SUITE_P(ScaleModels, EqualsBatchTest,
                         ::testing::Values(ScaleModel::kMetric, ScaleModel::kCommon,
                                           ScaleModel::kPerMotion),
                         [](const ::testing::TestParamInfo<ScaleModel>& info) {
                           switch (info.param) {
                             case ScaleModel::kMetric:
                               return std::string("Metric");
                             case ScaleModel::kCommon:
                               return std::string("Common");
                             case ScaleModel::kPerMotion:
                               return std::string("PerMotion");
                           }
                           return std::string("Unknown");
                         });

class DegenerateStreamTest : public ::testing::Test {
 protected:
  DegenerateStreamTest()
      : rng_(31),
        eMc_(Pose(Rot(1.1, {0.3, -0.5, 0.8}), {0.05, -0.02, 0.11})),
        fMo_(Pose(Rot(2.0, {1, 1, 0}), {0.8, 0.1, -0.3})) {}

  // The updater's and the batch's answers on the consecutive motions of `fMe`.
  std::pair<HandEyeEstimate, HandEyeEstimate> Both(const std::vector<Eigen::Isometry3d>& fMe,
                                                   bool noisy) {
    std::vector<Station> stations = test::StationsFromRobotPoses(fMe, eMc_, fMo_);
    if (noisy) stations = WithCameraNoise(stations, rng_, 2e-4, 1e-4);
    const std::vector<Motion> motions = MotionsFromStations(stations, PairSelection::kConsecutive);
    OnlineOptions options;
    options.forgetting = Forgetting::kNone;
    OnlineHandEye updater(options);
    for (const Motion& motion : motions) updater.AddMotion(motion);
    return {updater.Solve().estimate, SolveLinear(motions)};
  }

  std::mt19937 rng_;
  Eigen::Isometry3d eMc_, fMo_;
};

TEST_F(DegenerateStreamTest, PureTranslationsGiveTheRotationOnly) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> fMe;
  std::normal_distribution<double> normal(0.0, 0.05);
  for (int i = 0; i < 12; ++i) {
    fMe.push_back(start * Pose(Eigen::Matrix3d::Identity(),
                               Eigen::Vector3d{normal(rng_), normal(rng_), normal(rng_)}));
  }
  for (const bool noisy : {false, true}) {
    const auto [online, batch] = Both(fMe, noisy);
    EXPECT_EQ(online.observability, Observability::kRotationOnly) << online.message;
    EXPECT_TRUE(SameEstimate(online, batch, 1e-9));
    EXPECT_LT(test::RotationErrorRad(online.eMc.linear(), eMc_.linear()), noisy ? 0.01 : 1e-9);
    EXPECT_TRUE(online.eMc.translation().isZero(0.0));
  }
}

TEST_F(DegenerateStreamTest, OneAxisGivesTheTranslationUpToTheSameLineAsTheBatch) {
  std::vector<Eigen::Isometry3d> fMe;
  std::uniform_real_distribution<double> angle(-0.6, 0.6), position(-0.1, 0.1);
  for (int i = 0; i < 15; ++i) {
    fMe.push_back(Pose(Rot(angle(rng_), {0, 0, 1}),
                       Eigen::Vector3d{0.5 + position(rng_), position(rng_), 0.4}));
  }
  for (const bool noisy : {false, true}) {
    const auto [online, batch] = Both(fMe, noisy);
    ASSERT_EQ(online.observability, Observability::kTranslationUpToLine) << online.message;
    EXPECT_TRUE(SameEstimate(online, batch, 1e-9));
    // The robot turns about its own z: that is the free axis, and t_perp the truth without it.
    const Eigen::Vector3d n = *online.free_translation_axis;
    EXPECT_NEAR(std::abs(n.z()), 1.0, noisy ? 1e-2 : 1e-9);
    const Eigen::Vector3d truth_perp = eMc_.translation() - n * n.dot(eMc_.translation());
    EXPECT_TRUE(MatricesNear(online.eMc.translation(), truth_perp, noisy ? 2e-3 : 1e-9));
  }
}

TEST_F(DegenerateStreamTest, NoMotionDeterminesNothing) {
  const std::vector<Eigen::Isometry3d> fMe(5, test::RandomPose(rng_, 1.0, 0.5));
  const auto [online, batch] = Both(fMe, false);
  EXPECT_EQ(online.observability, Observability::kUnobservable);
  EXPECT_EQ(batch.observability, Observability::kUnobservable);
  EXPECT_FALSE(online.message.empty());
  // Nothing added at all.
  const OnlineEstimate empty = OnlineHandEye().Solve();
  EXPECT_EQ(empty.estimate.observability, Observability::kUnobservable);
  EXPECT_FALSE(empty.rotation_usable);
  EXPECT_FALSE(empty.translation_usable);
}

TEST_F(DegenerateStreamTest, TranslationsAlongOneLineDetermineNothing) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 5; ++i) {
    fMe.push_back(start * Pose(Eigen::Matrix3d::Identity(), {0.04 * i * (i % 2 ? 1 : -1), 0, 0}));
  }
  const auto [online, batch] = Both(fMe, false);
  EXPECT_EQ(online.observability, Observability::kUnobservable) << online.message;
  EXPECT_EQ(batch.observability, Observability::kUnobservable);
}

// Constant memory: the sums, the rings and the keyframe are all there is. An update allocates
// nothing, and neither the process heap nor the saved state grows with the number of motions.
TEST(OnlineHandEyeTest, UpdatesAllocateNothingAndTheStateDoesNotGrow) {
  const std::vector<Motion> motions =
      MotionsFromStations(Simulated(60, 5), PairSelection::kConsecutiveAndLong);
  for (const Forgetting forgetting :
       {Forgetting::kNone, Forgetting::kExponential, Forgetting::kDirectional}) {
    OnlineOptions options;
    options.forgetting = forgetting;
    options.noise_window = 64;
    OnlineHandEye updater(options);
    for (const Motion& motion : motions) updater.AddMotion(motion);  // the rings fill up
    const size_t state_size = nlohmann::json::parse(io::OnlineHandEyeToJson(updater.state())).dump().size();
    const long allocations_before = allocation_count.load();
    const size_t heap_before = mallinfo2().uordblks;
    for (int round = 0; round < 50; ++round) {
      for (const Motion& motion : motions) updater.AddMotion(motion);
    }
    EXPECT_EQ(allocation_count.load() - allocations_before, 0) << ToString(forgetting);
    EXPECT_EQ(mallinfo2().uordblks, heap_before) << ToString(forgetting);
    EXPECT_EQ(updater.motion_count(), 51 * static_cast<std::int64_t>(motions.size()));
    // The same numbers, as many of them (the shortest decimal forms may differ in length by a
    // few characters each).
    const nlohmann::json later = nlohmann::json::parse(io::OnlineHandEyeToJson(updater.state()));
    EXPECT_EQ(later["invariant_residuals"].size(), 64u);
    EXPECT_NEAR(static_cast<double>(later.dump().size()), static_cast<double>(state_size),
                0.1 * state_size);
  }
}

// 41 stations of a camera at eMc1, then `after_count` of the same camera knocked by 5 deg (eMc2).
struct KnockedStations {
  Eigen::Isometry3d eMc1, eMc2;
  std::vector<Station> before, after;
};

KnockedStations Knocked(int after_count) {
  KnockedStations knocked;
  knocked.eMc1 = sim::DefaultHandEye(7);
  knocked.eMc2 = knocked.eMc1;
  knocked.eMc2.linear() = knocked.eMc1.linear() * Rot(5.0 * M_PI / 180.0, {1, 2, 0});
  const Eigen::Isometry3d fMo = Pose(Rot(0.3, {0, 0, 1}), {0.6, 0.1, 0.0});
  sim::StationSimulationOptions simulation;
  simulation.station_count = 41;
  simulation.seed = 8;
  knocked.before = sim::SimulateStations(simulation, knocked.eMc1, fMo).stations;
  simulation.station_count = after_count;
  simulation.seed = 9;
  knocked.after = sim::SimulateStations(simulation, knocked.eMc2, fMo).stations;
  return knocked;
}

// A camera knocked on its mount: 40 motions with eMc1, then eMc2 = eMc1 rotated by 5 degrees.
// The motion across the change breaks the invariants, and so do the next ones from the last
// eMc1 keyframes: after 10 rejections in a row the keyframe restarts. The estimate then moves
// to eMc2; measured, the number of stations after the change (the 10 rejected included) until
// it is within 0.5 degree of eMc2 for good: 33 with beta = 0.9 (a memory of about 10 motions),
// 90 with the default beta = 0.98 (about 50), and never within the 150 stations without
// forgetting (still 0.9 degree off: the 40 old motions keep their share of the sums).
TEST(OnlineHandEyeTest, ForgettingTracksAChangedHandEye) {
  const KnockedStations knocked = Knocked(150);
  const Eigen::Isometry3d &eMc1 = knocked.eMc1, &eMc2 = knocked.eMc2;
  const std::vector<Station>&before = knocked.before, &after = knocked.after;

  const double tolerance = 0.5 * M_PI / 180.0;
  struct Run {
    int settled_after = -1;  // stations after the change; -1: never for good
    double final_error = 0.0;
  };
  const auto run = [&](Forgetting forgetting, double beta, int window = 0) {
    OnlineOptions options = SimulatorOptions(forgetting);
    options.forgetting_factor = beta;
    // Without the window (which detects the change itself, below): the linear sums alone.
    options.window.capacity = window;
    OnlineHandEye updater(options);
    double time = 0.0;
    for (const Station& station : before) updater.AddStation(station, time += 0.1);
    EXPECT_TRUE(PosesNear(updater.Solve().estimate.eMc, eMc1, 0.005, 0.005));
    Run result;
    for (size_t k = 0; k < after.size(); ++k) {
      updater.AddStation(after[k], time += 0.1);
      result.final_error =
          test::RotationErrorRad(updater.Solve().estimate.eMc.linear(), eMc2.linear());
      if (result.final_error > tolerance) result.settled_after = -1;
      if (result.final_error <= tolerance && result.settled_after < 0) {
        result.settled_after = static_cast<int>(k) + 1;
      }
    }
    const KeyframeCounts& counts = updater.keyframes().counts();
    if (window == 0) {
      EXPECT_EQ(counts.rejected_angle + counts.rejected_pitch, 10);
      EXPECT_EQ(counts.restarts, 1);
    } else {
      // The window holds the knocked stations back and restarts the keyframes itself.
      EXPECT_EQ(counts.rejected_angle + counts.rejected_pitch, 0);
      EXPECT_EQ(updater.window().changes(), 1);
    }
    return result;
  };
  const Run fast = run(Forgetting::kDirectional, 0.9);
  const Run slow = run(Forgetting::kDirectional, 0.98);
  const Run exponential = run(Forgetting::kExponential, 0.98);
  const Run never = run(Forgetting::kNone, 1.0);
  RecordProperty("stations_to_settle_beta_0_9", fast.settled_after);
  RecordProperty("stations_to_settle_beta_0_98", slow.settled_after);
  EXPECT_GT(fast.settled_after, 10);
  EXPECT_LE(fast.settled_after, 40);
  EXPECT_LT(fast.final_error, 0.2 * M_PI / 180.0);
  EXPECT_GT(slow.settled_after, fast.settled_after);
  EXPECT_LE(slow.settled_after, 100);
  EXPECT_LT(slow.final_error, 0.3 * M_PI / 180.0);
  // With every direction excited, directional forgetting is exponential forgetting.
  EXPECT_NEAR(exponential.settled_after, slow.settled_after, 3);
  EXPECT_EQ(never.settled_after, -1);
  EXPECT_GT(never.final_error, 0.8 * M_PI / 180.0);

  // With the window the change is detected (ten stations in a row that the refined model
  // cannot explain) and the sums and keyframes restart: the estimate follows within a few
  // stations of it, whatever the forgetting, none included.
  const Run windowed = run(Forgetting::kNone, 1.0, StationWindowOptions().capacity);
  RecordProperty("stations_to_settle_window", windowed.settled_after);
  EXPECT_GT(windowed.settled_after, 10);  // ten suspects confirm the change first
  EXPECT_LE(windowed.settled_after, 20);
  EXPECT_LT(windowed.final_error, 0.1 * M_PI / 180.0);
}

// Stations chained about one robot axis (the robot's z), with camera noise: the motions of a
// servo that only turns about one joint.
std::vector<Motion> OneAxisMotions(const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& fMo,
                                   int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-0.5, 0.5), position(-0.08, 0.08);
  std::vector<Eigen::Isometry3d> fMe;
  const Eigen::Isometry3d base = fMo * Pose(Rot(M_PI, {1, 0, 0}), {0, 0, 0.5}) * eMc.inverse();
  for (int i = 0; i <= count; ++i) {
    fMe.push_back(base * Pose(Rot(angle(rng), {0, 0, 1}),
                              Eigen::Vector3d{position(rng), position(rng), 0.0}));
  }
  return MotionsFromStations(WithCameraNoise(test::StationsFromRobotPoses(fMe, eMc, fMo), rng),
                             PairSelection::kConsecutive);
}

// After a full calibration, 600 motions about one axis: the directional forgetting keeps what
// they cannot replace (verdict full, eMc unchanged); exponential forgetting with the same beta
// erases it (the verdict falls to translation_up_to_line).
TEST(OnlineHandEyeTest, AStreamAboutOneAxisDoesNotEraseTheOtherAxes) {
  const sim::SimulatedStations simulated = [] {
    sim::StationSimulationOptions options;
    options.station_count = 31;
    options.seed = 10;
    return sim::SimulateStations(options);
  }();
  const std::vector<Motion> general =
      MotionsFromStations(simulated.stations, PairSelection::kConsecutive);
  std::mt19937 rng(11);
  const std::vector<Motion> one_axis = OneAxisMotions(simulated.eMc, simulated.fMo, 600, rng);
  for (const Forgetting forgetting : {Forgetting::kDirectional, Forgetting::kExponential}) {
    OnlineOptions options;
    options.forgetting = forgetting;
    OnlineHandEye updater(options);
    for (const Motion& motion : general) updater.AddMotion(motion);
    ASSERT_EQ(updater.Solve().estimate.observability, Observability::kFull);
    for (const Motion& motion : one_axis) updater.AddMotion(motion);
    const OnlineEstimate estimate = updater.Solve();
    if (forgetting == Forgetting::kDirectional) {
      EXPECT_EQ(estimate.estimate.observability, Observability::kFull) << estimate.estimate.message;
      EXPECT_TRUE(PosesNear(estimate.estimate.eMc, simulated.eMc, 0.005, 0.005));
      EXPECT_TRUE(estimate.translation_usable);
    } else {
      EXPECT_EQ(estimate.estimate.observability, Observability::kTranslationUpToLine);
      EXPECT_FALSE(estimate.translation_usable);
    }
  }
}

// A stationary servo: the stations differ by pose noise only, no keyframe is emitted, nothing
// is forgotten.
TEST(OnlineHandEyeTest, AStationaryServoForgetsNothing) {
  const std::vector<Station> stations = Simulated(30, 12);
  OnlineHandEye updater(SimulatorOptions());
  double time = 0.0;
  for (const Station& station : stations) updater.AddStation(station, time += 0.1);
  const std::string before = io::OnlineHandEyeToJson(updater.state());
  const OnlineEstimate estimate_before = updater.Solve();
  ASSERT_EQ(estimate_before.estimate.observability, Observability::kFull);
  std::mt19937 rng(13);
  const std::vector<Station> still(500, stations.back());
  const std::int64_t motions = updater.motion_count();
  for (const Station& station : WithCameraNoise(still, rng)) {
    EXPECT_EQ(updater.AddStation(station, time += 0.01).keyframe.decision,
              KeyframeDecision::kTooClose);
  }
  EXPECT_EQ(updater.motion_count(), motions);
  EXPECT_EQ(updater.keyframes().counts().too_close, 500);
  const OnlineEstimate estimate_after = updater.Solve();
  EXPECT_TRUE(MatricesNear(estimate_after.estimate.eMc.matrix(),
                           estimate_before.estimate.eMc.matrix(), 0.0));
}

// RR-3507's second trajectory (3.6.2): two large motions about different axes, then 60 small
// ones decaying exponentially. The keyframes drop the motions lost in the noise; the estimate
// stays full and close to the truth.
TEST(OnlineHandEyeTest, AndreffsTwoLargeThenSixtySmallTrajectory) {
  const Eigen::Isometry3d eMc = sim::DefaultHandEye(14);
  const Eigen::Isometry3d fMo = Pose(Rot(0.3, {0, 0, 1}), {0.6, 0.1, 0.0});
  const Eigen::Isometry3d start = fMo * Pose(Rot(M_PI, {1, 0, 0}), {0, 0, 0.5}) * eMc.inverse();
  std::vector<Eigen::Isometry3d> fMe = {start, start * Pose(Rot(0.5, {1, 0, 0}), {0.05, 0, 0}),
                                        start * Pose(Rot(0.5, {0, 1, 0}), {0, 0.05, 0.02})};
  std::mt19937 rng(15);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int k = 0; k < 60; ++k) {
    const double amplitude = 0.3 * std::exp(-k / 12.0);
    const Eigen::Vector3d w{normal(rng), normal(rng), normal(rng)};
    fMe.push_back(fMe.back() *
                  Pose(RotationExp(amplitude * w.normalized()), 0.1 * amplitude * w.normalized()));
  }
  OnlineHandEye updater(SimulatorOptions());
  double time = 0.0;
  for (const Station& station : WithCameraNoise(test::StationsFromRobotPoses(fMe, eMc, fMo), rng)) {
    updater.AddStation(station, time += 0.1);
  }
  const KeyframeCounts& counts = updater.keyframes().counts();
  EXPECT_GT(counts.too_close, 10);  // the tail of the decay is below the noise
  EXPECT_GT(counts.accepted, 20);
  const OnlineEstimate estimate = updater.Solve();
  ASSERT_EQ(estimate.estimate.observability, Observability::kFull) << estimate.estimate.message;
  EXPECT_TRUE(PosesNear(estimate.estimate.eMc, eMc, 0.01, 0.01));
}

// Wrong detections (a planar target's pose flip, gross errors) are gated out.
TEST(OnlineHandEyeTest, TheGateKeepsWrongDetectionsOut) {
  sim::StationSimulationOptions simulation;
  simulation.station_count = 80;
  simulation.outlier_fraction = 0.1;
  simulation.seed = 16;
  const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
  OnlineOptions gate_only = SimulatorOptions();
  gate_only.window.capacity = 0;  // the keyframe gate alone; the window's own check below
  OnlineHandEye gated(gate_only);
  OnlineHandEye windowed(SimulatorOptions());
  OnlineOptions options = SimulatorOptions();
  options.forgetting = Forgetting::kNone;
  OnlineHandEye ungated(options);
  double time = 0.0;
  int held_back = 0;
  for (size_t k = 0; k < simulated.stations.size(); ++k) {
    gated.AddStation(simulated.stations[k], time += 0.1);
    if (windowed.AddStation(simulated.stations[k], time).window == WindowEvent::kSuspect) {
      ++held_back;
    }
    if (k > 0) ungated.AddMotion(MotionBetween(simulated.stations, k - 1, k));
  }
  // Each of the 8 wrong stations breaks the invariants against the keyframe, or keeps them by
  // chance, becomes the pending keyframe, and is dropped when the next station fails against it
  // but passes against the confirmed one (keyframes_test.cc tests that path alone).
  const KeyframeCounts& counts = gated.keyframes().counts();
  EXPECT_GE(counts.rejected_angle + counts.rejected_pitch + counts.replaced, 8);
  EXPECT_TRUE(PosesNear(gated.Solve().estimate.eMc, simulated.eMc, 0.005, 0.005));
  EXPECT_FALSE(PosesNear(ungated.Solve().estimate.eMc, simulated.eMc, 0.005, 0.005));
  // Once the window's refinement runs, it holds wrong stations back before the gate sees them;
  // the ones before it are the gate's. Either way none is used, and none is taken for a knock.
  const KeyframeCounts& windowed_counts = windowed.keyframes().counts();
  EXPECT_GE(held_back + windowed_counts.rejected_angle + windowed_counts.rejected_pitch +
                windowed_counts.replaced,
            8);
  EXPECT_GE(held_back, 1);
  EXPECT_EQ(windowed.window().changes(), 0);
  const OnlineEstimate refined = windowed.Solve();
  ASSERT_TRUE(refined.refined.valid);
  EXPECT_TRUE(PosesNear(refined.refined.eMc, simulated.eMc, 0.002, 0.002));
}

// Usable means determined well enough: a verdict of full from three small motions is not.
TEST(OnlineHandEyeTest, AnEstimateIsUsableOnlyWhenItsBoundsAreSmall) {
  const std::vector<Station> stations = Simulated(40, 17);
  OnlineHandEye updater;
  updater.AddMotion(MotionBetween(stations, 0, 1));
  updater.AddMotion(MotionBetween(stations, 1, 2));
  const OnlineEstimate early = updater.Solve();
  EXPECT_FALSE(early.translation_usable);
  for (size_t k = 3; k < stations.size(); ++k) updater.AddMotion(MotionBetween(stations, k - 1, k));
  const OnlineEstimate late = updater.Solve();
  ASSERT_EQ(late.estimate.observability, Observability::kFull);
  EXPECT_TRUE(late.rotation_usable);
  EXPECT_TRUE(late.translation_usable);
  EXPECT_GT(late.rotation_excitation, 1.0);
  EXPECT_GT(late.translation_excitation, 1.0);
  ASSERT_TRUE(late.estimate.covariance.has_value());
  EXPECT_LT(late.uncertainty.rotation_sigma_rad, 0.005);
  EXPECT_LT(late.uncertainty.translation_sigma_m, 0.002);
  EXPECT_LT(late.uncertainty.rotation_sigma_rad, early.uncertainty.rotation_sigma_rad);
  // Stricter bounds than the data support: determined, but not well enough.
  OnlineOptions strict;
  strict.max_translation_sigma_m = 1e-6;
  OnlineHandEye strict_updater(strict);
  for (size_t k = 1; k < stations.size(); ++k) {
    strict_updater.AddMotion(MotionBetween(stations, k - 1, k));
  }
  EXPECT_EQ(strict_updater.Solve().estimate.observability, Observability::kFull);
  EXPECT_FALSE(strict_updater.Solve().translation_usable);
  EXPECT_TRUE(strict_updater.Solve().rotation_usable);
}

class StateFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() /
                 ("eyeloop_online_test_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(directory_);
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  std::string Path(const std::string& name) const { return (directory_ / name).string(); }
  void Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name)) << text;
  }
  fs::path directory_;
};

// A servo that saves its state, crashes and restarts continues exactly where it was.
TEST_F(StateFileTest, SaveLoadAndContinueEqualsNeverStopping) {
  for (const ScaleModel model : {ScaleModel::kMetric, ScaleModel::kCommon}) {
    const std::vector<Station> stations =
        Simulated(120, 18, model == ScaleModel::kMetric ? 1.0 : 2.0);
    OnlineOptions options = SimulatorOptions();
    options.linear.scale = model;
    OnlineHandEye running(options);
    double time = 0.0;
    for (int k = 0; k < 60; ++k) running.AddStation(stations[k], time += 0.1);
    io::SaveOnlineHandEye(Path("state.json"), running);
    OnlineHandEye restarted = io::LoadOnlineHandEye(Path("state.json"), options);
    EXPECT_EQ(io::OnlineHandEyeToJson(restarted.state()), io::OnlineHandEyeToJson(running.state()));
    const double restart_time = time;
    for (int k = 60; k < 120; ++k) running.AddStation(stations[k], time += 0.1);
    time = restart_time;
    for (int k = 60; k < 120; ++k) restarted.AddStation(stations[k], time += 0.1);
    const OnlineEstimate a = running.Solve(), b = restarted.Solve();
    EXPECT_TRUE(SameEstimate(b.estimate, a.estimate, 1e-12));
    EXPECT_TRUE(MatricesNear(*b.estimate.covariance, *a.estimate.covariance, 1e-12));
    EXPECT_EQ(io::OnlineHandEyeToJson(restarted.state()), io::OnlineHandEyeToJson(running.state()));  // bit for bit
    EXPECT_EQ(restarted.keyframes().counts().accepted, running.keyframes().counts().accepted);
    EXPECT_EQ(a.estimate.observability, Observability::kFull);
    if (model == ScaleModel::kMetric) {
      EXPECT_FALSE(running.window().prior().empty());
    }
  }
  // Saving again replaces the file and leaves no temporary behind.
  io::SaveOnlineHandEye(Path("state.json"), OnlineHandEye());
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(directory_)) ++files;
  EXPECT_EQ(files, 1);
  EXPECT_EQ(io::LoadOnlineHandEye(Path("state.json")).motion_count(), 0);
}

// What Load refuses, and that the message names the file and what is wrong with it.
// After a detected knock the window holds the stations that showed it: the state saved then
// loads, and the restored updater continues exactly as the running one.
TEST(OnlineHandEyeTest, AStateSavedAfterAKnockLoadsAndContinuesTheSame) {
  const KnockedStations knocked = Knocked(40);
  const Eigen::Isometry3d& eMc2 = knocked.eMc2;
  const std::vector<Station>&before = knocked.before, &after = knocked.after;
  OnlineHandEye running(SimulatorOptions());
  double time = 0.0;
  for (const Station& station : before) running.AddStation(station, time += 0.1);
  for (size_t k = 0; k < 15; ++k) running.AddStation(after[k], time += 0.1);
  ASSERT_EQ(running.window().changes(), 1);
  OnlineHandEye restored = OnlineHandEye::FromState(io::OnlineHandEyeStateFromJson(io::OnlineHandEyeToJson(running.state()), "state"));
  EXPECT_EQ(restored.window().stations().size(), running.window().stations().size());
  const double resumed_at = time;
  for (size_t k = 15; k < after.size(); ++k) running.AddStation(after[k], time += 0.1);
  time = resumed_at;
  for (size_t k = 15; k < after.size(); ++k) restored.AddStation(after[k], time += 0.1);
  EXPECT_TRUE(PosesNear(restored.Solve().eMc(), running.Solve().eMc(), 0.0, 0.0));
  EXPECT_TRUE(PosesNear(running.Solve().eMc(), eMc2, 0.002, 0.002));
  // No station twice in the window (the one that confirmed the change is also a keyframe).
  const std::vector<Keyframe>& kept = running.window().stations();
  for (size_t i = 0; i < kept.size(); ++i) {
    for (size_t j = i + 1; j < kept.size(); ++j) {
      EXPECT_FALSE(kept[i].time_s == kept[j].time_s) << "station at " << kept[i].time_s << " s";
    }
  }
}

TEST_F(StateFileTest, LoadRefusesMalformedAndMismatchedFiles) {
  OnlineHandEye updater(SimulatorOptions());
  const std::vector<Station> stations = Simulated(10, 19);
  for (size_t k = 0; k < stations.size(); ++k) updater.AddStation(stations[k], 0.1 * k);
  const nlohmann::json good = nlohmann::json::parse(io::OnlineHandEyeToJson(updater.state()));

  const auto expect_refused = [&](const std::string& name, const std::string& text,
                                  const std::string& expected_part) {
    Write(name, text);
    try {
      io::LoadOnlineHandEye(Path(name));
      ADD_FAILURE() << name << ": loaded";
    } catch (const InputError& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find(Path(name)), std::string::npos) << message;
      EXPECT_NE(message.find(expected_part), std::string::npos) << message;
    }
  };
  expect_refused("not_json.json", "{\"format\": ", "not valid JSON");
  expect_refused("list.json", "[1, 2]", "expected a JSON object");
  nlohmann::json edited = good;
  edited["format"] = "something.else";
  expect_refused("format.json", edited.dump(), "format");
  edited = good;
  edited["version"] = 3;
  expect_refused("version.json", edited.dump(), "version: 3 is not supported (expected 6)");
  edited = good;
  edited["system"]["translation_gram"].erase(0);
  expect_refused("rows.json", edited.dump(), "system.translation_gram: expected 13 rows");
  edited = good;
  edited["system"]["rotation_normal"][2][3] = "x";
  expect_refused("element.json", edited.dump(), "system.rotation_normal[2][3]");
  edited = good;
  edited["system"]["rotation_normal"][2][3] = 5.0;
  expect_refused("asymmetric.json", edited.dump(), "not symmetric");
  edited = good;
  edited["system"].erase("motion_weight");
  expect_refused("missing.json", edited.dump(), "system.motion_weight: missing");
  edited = good;
  edited["options"]["forgetting_factor"] = 1.5;
  expect_refused("factor.json", edited.dump(), "forgetting_factor 1.5 is not in (0, 1]");
  edited = good;
  edited["options"]["forgetting"] = "sometimes";
  expect_refused("forgetting.json", edited.dump(), "options.forgetting");
  edited = good;
  edited["keyframes"]["keyframe"]["fMe"][0][0] = 3.0;
  expect_refused("pose.json", edited.dump(), "keyframes.keyframe.fMe");
  edited = good;
  edited["version"] = std::uint64_t{18446744073709551615u};  // wrapped to -1 before
  expect_refused("huge.json", edited.dump(), "version: 18446744073709551615 is too large");
  edited = good;
  edited["invariant_residuals"] = std::vector<double>(300, 0.0);
  expect_refused("window.json", edited.dump(), "invariant_residuals: 300 values");
  try {
    io::LoadOnlineHandEye(Path("absent.json"));
    ADD_FAILURE() << "loaded a missing file";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("absent.json: cannot open"), std::string::npos);
  }

  // A good file made with other state options is refused by the Load that expects them.
  io::SaveOnlineHandEye(Path("good.json"), updater);
  EXPECT_NO_THROW(io::LoadOnlineHandEye(Path("good.json"), SimulatorOptions()));
  OnlineOptions other = SimulatorOptions();
  other.forgetting_factor = 0.95;
  try {
    io::LoadOnlineHandEye(Path("good.json"), other);
    ADD_FAILURE() << "loaded with another forgetting factor";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("saved with forgetting_factor 0.98"),
              std::string::npos)
        << error.what();
  }
  other = SimulatorOptions();
  other.linear.scale = ScaleModel::kCommon;
  EXPECT_THROW(io::LoadOnlineHandEye(Path("good.json"), other), InputError);
  // Thresholds may change across a restart.
  other = SimulatorOptions();
  other.max_rotation_sigma_rad = 0.01;
  other.keyframes.min_rotation_rad = 0.1;
  EXPECT_EQ(io::LoadOnlineHandEye(Path("good.json"), other).options().keyframes.min_rotation_rad,
            0.1);
}

TEST(OnlineHandEyeTest, BadOptionsAndMotionsAreRefused) {
  OnlineOptions options;
  options.forgetting_factor = 0.0;
  EXPECT_THROW(OnlineHandEye{options}, InputError);
  options = OnlineOptions();
  options.noise_window = 0;
  EXPECT_THROW(OnlineHandEye{options}, InputError);
  options = OnlineOptions();
  options.keyframes.gate_sigmas = -1.0;
  EXPECT_THROW(OnlineHandEye{options}, InputError);

  OnlineHandEye updater;
  Motion motion;
  motion.A.linear() *= 2.0;
  try {
    updater.AddMotion(motion);
    ADD_FAILURE() << "accepted a motion whose rotation is not one";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("motion 0 A"), std::string::npos) << error.what();
  }
  EXPECT_EQ(updater.motion_count(), 0);
  motion = Motion();
  motion.B.translation().x() = std::nan("");
  EXPECT_THROW(updater.AddMotion(motion), InputError);
}

}  // namespace
}  // namespace eyeloop::calib
