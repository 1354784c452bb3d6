#include "io/online_handeye_plausibility.h"

#include "io/online_handeye_state.h"
#include "sim/station_simulator.h"
#include "test_utilities/input_error.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <functional>
#include <string>

namespace eyeloop::io {
namespace {

using test::ThrowsInputErrorMentioning;

// The state of an updater that has seen 60 simulated stations (with the simulator's noise): a
// refined window, pending and confirmed keyframes, forgetting applied.
calib::OnlineHandEyeState RunningState() {
  sim::StationSimulationOptions simulation;
  simulation.station_count = 60;
  simulation.seed = 31;
  calib::OnlineOptions options;
  options.keyframes.camera_rotation_noise_rad = simulation.camera_rotation_noise_rad;
  options.keyframes.camera_translation_noise_m = 3.0 * simulation.camera_translation_noise_m;
  options.keyframes.robot_rotation_noise_rad = 0.0;
  options.keyframes.robot_translation_noise_m = 0.0;
  calib::OnlineHandEye updater(options);
  double time_s = 0.0;
  for (const calib::Station& station : sim::SimulateStations(simulation).stations) {
    updater.AddStation(station, time_s += 0.1);
  }
  return updater.state();
}

class PlausibilityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { running_ = new calib::OnlineHandEyeState(RunningState()); }
  static void TearDownTestSuite() { delete running_; }

  // The running state changed by `edit` is refused with a message containing `expected`.
  static ::testing::AssertionResult Refused(
      const std::function<void(calib::OnlineHandEyeState*)>& edit, const std::string& expected) {
    calib::OnlineHandEyeState state = *running_;
    edit(&state);
    return ThrowsInputErrorMentioning([&] { CheckOnlineHandEyePlausible(state, "state.json"); },
                                      "state.json: " + expected);
  }

  static calib::OnlineHandEyeState* running_;
};

calib::OnlineHandEyeState* PlausibilityTest::running_ = nullptr;

// The control for every case below: the state as the updater left it passes, and has what the
// cases edit.
TEST_F(PlausibilityTest, AStateTheUpdaterReachedIsPlausible) {
  ASSERT_TRUE(running_->window.refinement.valid);
  ASSERT_TRUE(running_->keyframes.keyframe.has_value());
  ASSERT_TRUE(running_->keyframes.pending.has_value());
  ASSERT_GT(running_->system.motion_count, 3);
  EXPECT_NO_THROW(CheckOnlineHandEyePlausible(*running_, "state.json"));
  EXPECT_NO_THROW(CheckOnlineHandEyePlausible(calib::OnlineHandEye().state(), "empty.json"));
}

// The reported case: the refined translation edited to 1e6 m in the file.
TEST_F(PlausibilityTest, ARefinedTranslationOfAThousandKilometresIsRefusedWhenLoaded) {
  nlohmann::json json = nlohmann::json::parse(OnlineHandEyeToJson(*running_));
  EXPECT_NO_THROW(OnlineHandEyeStateFromJson(json.dump(), "recalibration.json"));
  json["window"]["refinement"]["eMc"][0][3] = 1e6;
  json["window"]["refinement"]["eMc"][1][3] = 0.0;
  json["window"]["refinement"]["eMc"][2][3] = 0.0;
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] { OnlineHandEyeStateFromJson(json.dump(), "recalibration.json"); },
      "recalibration.json: window.refinement.eMc: translation is 1e+06 m long, more than the "
      "plausible 10 m"));
}

TEST_F(PlausibilityTest, PosesMustBeRigidAndWithinReach) {
  EXPECT_TRUE(Refused([](auto* s) { s->window.refinement.fMo.translation() = Eigen::Vector3d(0, 0, -11); },
                      "window.refinement.fMo: translation is 11 m long"));
  EXPECT_TRUE(Refused([](auto* s) { s->window.refinement.eMc.linear()(0, 0) = 2.0; },
                      "window.refinement.eMc: rotation is not orthonormal"));
  EXPECT_TRUE(Refused([](auto* s) { s->window.stations[2].station.cMo.translation() = Eigen::Vector3d(50, 0, 0); },
                      "window.stations[2].cMo: translation is 50 m long"));
  EXPECT_TRUE(Refused([](auto* s) { s->keyframes.keyframe->station.fMe.translation() *= 1e3; },
                      "keyframes.keyframe.fMe: translation is"));
  EXPECT_TRUE(Refused([](auto* s) { s->keyframes.pending_motion.B.translation() = Eigen::Vector3d(0, 25, 0); },
                      "keyframes.pending_motion.B: translation is 25 m long, more than the "
                      "plausible 20 m"));
}

TEST_F(PlausibilityTest, CovariancesAndSumsMustBePositiveSemiDefinite) {
  EXPECT_TRUE(Refused([](auto* s) { s->window.refinement.eMc_covariance(3, 3) *= -1.0; },
                      "window.refinement.eMc_covariance: not positive semi-definite"));
  EXPECT_TRUE(Refused(
      [](auto* s) {
        s->window.refinement.noise_covariance(0, 1) += 1.0;
        s->window.refinement.noise_covariance(1, 0) -= 1.0;
      },
      "window.refinement.noise_covariance: not symmetric"));
  EXPECT_TRUE(Refused([](auto* s) { s->system.translation_gram(12, 12) = -1.0; },
                      "system.translation_gram: not positive semi-definite"));
  EXPECT_TRUE(Refused([](auto* s) { s->system.rotation_noise_count *= -1.0; },
                      "system.rotation_noise_count: not positive semi-definite"));
  // Each moment is semi-definite, but no set of rotation vectors has this cross moment.
  EXPECT_TRUE(Refused([](auto* s) { s->system.cross_axis_moment *= 10.0; },
                      "system.cross_axis_moment (with the axis moments): not positive"));
}

TEST_F(PlausibilityTest, CountsMustBeNonNegativeAndAddUp) {
  EXPECT_TRUE(Refused([](auto* s) { s->system.motion_weight = s->system.motion_count + 1.0; },
                      "system.motion_weight"));
  EXPECT_TRUE(Refused([](auto* s) { s->keyframes.counts.accepted = -1; },
                      "keyframes.counts.accepted: -1 is negative"));
  EXPECT_TRUE(Refused([](auto* s) { s->keyframes.counts.too_close = s->keyframes.counts.stations; },
                      "keyframes.counts (accepted + too_close + rejected + replaced)"));
  EXPECT_TRUE(Refused([](auto* s) { s->keyframes.keyframe->index = s->keyframes.counts.stations; },
                      "keyframes.keyframe.index"));
  EXPECT_TRUE(Refused([](auto* s) { s->keyframes.pending->index = s->keyframes.keyframe->index; },
                      "keyframes.pending: does not come after keyframes.keyframe"));
  EXPECT_TRUE(Refused([](auto* s) { s->keyframes.pending_motion.from += 1; },
                      "keyframes.pending_motion: is not the motion from the keyframe"));
  EXPECT_TRUE(Refused([](auto* s) { s->keyframes.last_time_s = 0.0; },
                      "keyframes.keyframe.time_s: later than last_time_s"));
  EXPECT_TRUE(Refused([](auto* s) { s->window.stations[0].index = s->keyframes.counts.stations + 1; },
                      "window.stations[0].index"));
  EXPECT_TRUE(Refused(
      [](auto* s) { s->window.refinement.stations = s->options.window.capacity + 1; },
      "window.refinement.stations"));
}

TEST_F(PlausibilityTest, ADriftMustBeACreepOfADriftingWindow) {
  const auto drifting = [](calib::OnlineHandEyeState* s) {
    s->window.drifting = true;
    s->window.refinement.drifting = true;
    s->window.refinement.drift_rate << 1e-5, 0.0, 0.0, 3e-4, 0.0, 0.0;
  };
  calib::OnlineHandEyeState plausible = *running_;
  drifting(&plausible);
  EXPECT_NO_THROW(CheckOnlineHandEyePlausible(plausible, "state.json"));
  EXPECT_TRUE(Refused(
      [&](auto* s) {
        drifting(s);
        s->window.refinement.drift_rate(4) = 1e300;  // extrapolated, it would throw the arm
      },
      "window.refinement.drift_rate: faster than a creeping mount"));
  EXPECT_TRUE(Refused(
      [&](auto* s) {
        drifting(s);
        s->window.refinement.drift_rate(1) = 0.02;
      },
      "window.refinement.drift_rate"));
  EXPECT_TRUE(Refused(
      [&](auto* s) {
        drifting(s);
        s->window.drifting = false;
      },
      "window.refinement.drifting: a drift refinement of a window not drifting"));
  EXPECT_TRUE(Refused([](auto* s) { s->window.refinement.drift_covariance(2, 2) = -1.0; },
                      "window.refinement.drift_covariance"));
  EXPECT_TRUE(Refused([](auto* s) { s->window.refinement.time_s = s->keyframes.last_time_s + 1.0; },
                      "window.refinement.time_s: later than keyframes.last_time_s"));
}

}  // namespace
}  // namespace eyeloop::io
