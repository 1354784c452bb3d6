// Online recalibration in the closed loop: the servo node and the simulated robot on memq://, in
// lockstep simulated time, the servo starting 10 deg and 5 cm off the true eMc. After RR-3507's
// trajectory (two large motions, then the servo's small decaying ones, RR-3507 3.6.2) the
// updater's estimate is compared with the batch maximum-likelihood estimate on the same keyframe
// stations, and the servo's decay on the next goal with the ideal exponential, with and without
// the updater.
#include "calib/refinement.h"
#include "core/rotation.h"
#include "core/units.h"
#include "servo/decay_fit.h"
#include "servo/servo_node.h"
#include "sim/in_process_loop.h"
#include "sim/sim_robot_node.h"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <optional>
#include <vector>

namespace eyeloop::servo {
namespace {

struct HandEyeError {
  double rotation_rad = 0.0;
  double translation_m = 0.0;
};

HandEyeError ErrorOf(const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& truth) {
  return {eyeloop::RotationAngle(truth.linear().transpose() * eMc.linear()),
          (eMc.translation() - truth.translation()).norm()};
}

// The robot a little off its home pose, the tag where the default scene puts it.
sim::SimRobotOptions RobotOptions() {
  sim::SimRobotOptions options;
  options.fMo = sim::SimRobot(options).fMo();
  sim::Vector6d offset;
  offset << 0.06, -0.05, 0.04, 0.10, -0.06, 0.15;
  options.initial_joints = sim::HomeJoints() + offset;
  return options;
}

Eigen::Isometry3d Wrong(const Eigen::Isometry3d& eMc) {
  Eigen::Isometry3d wrong = eMc;
  wrong.linear() =
      wrong.linear() * Eigen::AngleAxisd(10.0 * kDegree, Eigen::Vector3d(1, 1, 0).normalized());
  wrong.translation() += 0.05 * Eigen::Vector3d(2, -2, 1).normalized();
  return wrong;
}

// Two goals: where the servo recalibrates (after the excitation), and the one whose decay shows
// whether the recalibrated eMc makes the servo ideal again.
std::vector<Goal> Mission() {
  Eigen::Isometry3d second = sim::NominalTagInCamera();
  second.translation() += Eigen::Vector3d(0.03, -0.02, 0.06);
  second.linear() = second.linear() * Eigen::AngleAxisd(15.0 * kDegree, Eigen::Vector3d::UnitZ());
  return {Goal{"nominal", sim::NominalTagInCamera()}, Goal{"second", second}};
}

struct Scenario {
  bool recalibrate = true;
  bool wrong_start = true;  ///< start 10 deg and 5 cm off, else from the true eMc
  std::vector<sim::CameraBump> bumps;
  double camera_time_offset_s = 0.0;  ///< the simulated camera's stamps: capture time + this
  /// When > 0: the camera knocked by this many degrees (and 5 mm) while the arm stands nearly
  /// still, near the end of the mission's second goal (at most 1 mm and 0.2 deg from it).
  double knock_when_still_deg = 0.0;
  double servo_time_offset_s = 0.0;   ///< RecalibrationOptions::time_offset_s
  std::optional<sim::CameraDrift> drift;  ///< the mount creeping (SimRobotOptions::camera_drift)
};

struct Outcome {
  bool complete = false;
  HandEyeError online;  ///< the updater's final estimate
  HandEyeError batch;   ///< batch maximum likelihood on the updater's keyframe stations
  HandEyeError used;    ///< the servo's eMc at the end
  bool refined = false;
  bool usable = false;  ///< the updater's final estimate is usable
  int keyframes = 0;
  long excitation_images = 0;
  DecayFit last_goal_decay;
  // With a bump: the largest change of the servo's eMc from one image to the next, the changes
  // the updater detected, and the motions it accepted from the bump until the servo's eMc was
  // within 0.5 deg and 5 mm of the new truth for good (-1: never).
  double largest_rotation_step_rad = 0.0;
  double largest_translation_step_m = 0.0;
  std::int64_t changes = 0;
  long motions_to_follow = -1;
  /// When the updater found a changed mount: simulated seconds from the start.
  std::vector<double> change_times_s;
  double still_knock_time_s = -1.0;  ///< when knock_when_still_deg knocked the camera
  /// The drifts the updater found, and the largest error of the servo's eMc against the mount of
  /// the moment on the second goal (each component's own largest).
  std::int64_t drifts = 0;
  HandEyeError tracking_max;
};

Outcome RunMission(const Scenario& scenario) {
  sim::SimRobotOptions robot_options = RobotOptions();
  robot_options.camera_bumps = scenario.bumps;
  robot_options.camera_time_offset_s = scenario.camera_time_offset_s;
  robot_options.camera_drift = scenario.drift;
  lcm::LCM lcm("memq://");
  sim::SimRobotNode robot(lcm, robot_options);
  const Eigen::Isometry3d initial_truth = robot.robot().TrueHandEye();
  ServoNodeOptions options;
  options.intrinsics = vision::MakeIntrinsicsWithoutDistortion(600.0, 600.0, 320.0, 240.0);
  options.eMc = scenario.wrong_start ? Wrong(initial_truth) : initial_truth;
  options.mission = Mission();
  options.servo.law.smooth_start_s = 0.2;
  options.recalibration.enabled = scenario.recalibrate;
  options.recalibration.time_offset_s = scenario.servo_time_offset_s;
  ServoNode node(lcm, options);

  Outcome outcome;
  std::vector<calib::Station> keyframes;
  std::int64_t last_keyframe = -1;
  std::vector<double> times, errors;
  Eigen::Isometry3d last_used = options.eMc;
  long motions_at_bump = -1;
  node.OnIteration([&](const ServoIteration& iteration) {
    if (const calib::OnlineHandEye* updater = node.updater()) {
      const std::optional<calib::Keyframe>& keyframe = updater->keyframes().keyframe();
      if (keyframe && keyframe->index != last_keyframe) {
        last_keyframe = keyframe->index;
        keyframes.push_back(keyframe->station);
      }
    }
    if (iteration.excitation >= 0) ++outcome.excitation_images;
    if (scenario.knock_when_still_deg > 0.0 && outcome.still_knock_time_s < 0.0 &&
        iteration.goal_index == 1 && iteration.excitation < 0 &&
        iteration.state == ServoState::kServoing && iteration.step.translation_error_m < 1e-3 &&
        iteration.step.rotation_error_rad < 0.2 * kDegree) {
      robot.robot().BumpCamera(sim::BumpedHandEye(
          robot.robot().TrueHandEye(),
          sim::RandomCameraBump(0.0, scenario.knock_when_still_deg * kDegree, 0.005, 31)));
      outcome.still_knock_time_s =
          1e-6 * static_cast<double>(iteration.image_utime - sim::SimRobot::kStartUtime);
    }
    if (iteration.handeye_changed) {
      outcome.change_times_s.push_back(
          1e-6 * static_cast<double>(iteration.image_utime - sim::SimRobot::kStartUtime));
    }
    if (iteration.goal_index == 1 && iteration.excitation < 0) {
      const HandEyeError now = ErrorOf(node.servo().eMc(), robot.robot().TrueHandEye());
      outcome.tracking_max.rotation_rad =
          std::max(outcome.tracking_max.rotation_rad, now.rotation_rad);
      outcome.tracking_max.translation_m =
          std::max(outcome.tracking_max.translation_m, now.translation_m);
    }
    if (iteration.goal_index == 1 && iteration.state == ServoState::kServoing &&
        iteration.excitation < 0) {
      times.push_back(1e-6 * static_cast<double>(iteration.image_utime));
      errors.push_back(iteration.step.error_norm);
    }
    if (iteration.commanded) {
      const HandEyeError step = ErrorOf(iteration.eMc_used, last_used);
      outcome.largest_rotation_step_rad =
          std::max(outcome.largest_rotation_step_rad, step.rotation_rad);
      outcome.largest_translation_step_m =
          std::max(outcome.largest_translation_step_m, step.translation_m);
      last_used = iteration.eMc_used;
    }
    if (robot.robot().camera_bumps_applied() > 0) {
      const long motions = node.counters().motions_accepted;
      if (motions_at_bump < 0) motions_at_bump = motions;
      const HandEyeError error = ErrorOf(node.servo().eMc(), robot.robot().TrueHandEye());
      const bool close = error.rotation_rad < 0.5 * kDegree && error.translation_m < 5e-3;
      if (!close) outcome.motions_to_follow = -1;
      if (close && outcome.motions_to_follow < 0) {
        outcome.motions_to_follow = motions - motions_at_bump;
      }
    }
  });
  sim::RunInProcess(lcm, robot, 90.0, [&]() { return node.MissionComplete(); });
  const Eigen::Isometry3d truth = robot.robot().TrueHandEye();
  outcome.complete = node.MissionComplete();
  outcome.used = ErrorOf(node.servo().eMc(), truth);
  if (!times.empty()) {
    for (double& t : times) t -= times.front();
    outcome.last_goal_decay = FitExponentialDecay(times, errors, options.servo.law.gain.lambda);
  }
  if (scenario.recalibrate) {
    const calib::OnlineEstimate online = node.updater()->Solve();
    outcome.refined = online.refined_usable;
    outcome.usable = online.usable();
    outcome.online = ErrorOf(online.eMc(), truth);
    outcome.changes = node.updater()->window().changes();
    outcome.drifts = node.updater()->window().drifts();
    if (scenario.bumps.empty() && outcome.usable) {
      const calib::RefinementResult batch = calib::RefineMaximumLikelihood(keyframes, online.eMc());
      EXPECT_TRUE(batch.converged) << batch.message;
      outcome.batch = ErrorOf(batch.eMc, truth);
      outcome.keyframes = static_cast<int>(keyframes.size());
    }
  }
  return outcome;
}

TEST(RecalibrationLoopTest, FromTenDegreesAndFiveCentimetresOffTheServoEndsCalibrated) {
  const Outcome with = RunMission(Scenario{});
  ASSERT_TRUE(with.complete);
  EXPECT_GT(with.excitation_images, 0) << "RR-3507's two initial motions were not made";
  ASSERT_TRUE(with.refined) << "the window's maximum-likelihood estimate was never usable";
  // Within twice the batch maximum-likelihood error on the same stations (an absolute floor of
  // 0.02 deg and 0.2 mm keeps a lucky batch estimate from failing a good online one).
  EXPECT_LE(with.online.rotation_rad, std::max(2.0 * with.batch.rotation_rad, 0.02 * kDegree))
      << "batch " << with.batch.rotation_rad / kDegree << " deg over " << with.keyframes
      << " keyframes";
  EXPECT_LE(with.online.translation_m, std::max(2.0 * with.batch.translation_m, 2e-4))
      << "batch " << 1e3 * with.batch.translation_m << " mm";
  // The servo moved all the way to it, in bounded steps.
  EXPECT_LT(with.used.rotation_rad, 0.2 * kDegree);
  EXPECT_LT(with.used.translation_m, 2e-3);
  // After recalibration the next goal's decay is the ideal exponential's.
  ASSERT_GT(with.last_goal_decay.samples, 30);
  EXPECT_LT(with.last_goal_decay.relative_rate_error, 0.05) << with.last_goal_decay.rate_per_s;
  EXPECT_LT(with.last_goal_decay.rms_log_deviation, 0.05);
  std::printf(
      "with recalibration: online %.3f deg %.2f mm (%s), batch ML on %d keyframes %.3f deg "
      "%.2f mm, servo's eMc %.3f deg %.2f mm; last goal decay rate error %.1f %%, rms log "
      "deviation %.3f\n",
      with.online.rotation_rad / kDegree, 1e3 * with.online.translation_m,
      with.refined ? "window ML" : "linear", with.keyframes, with.batch.rotation_rad / kDegree,
      1e3 * with.batch.translation_m, with.used.rotation_rad / kDegree,
      1e3 * with.used.translation_m, 100.0 * with.last_goal_decay.relative_rate_error,
      with.last_goal_decay.rms_log_deviation);

  // The reason for the feature: the same start without the updater keeps the wrong eMc, and the
  // decay leaves the exponential.
  Scenario without_updater;
  without_updater.recalibrate = false;
  const Outcome without = RunMission(without_updater);
  ASSERT_TRUE(without.complete);
  EXPECT_GT(without.used.rotation_rad, 9.0 * kDegree);
  EXPECT_GT(without.last_goal_decay.rms_log_deviation,
            2.0 * with.last_goal_decay.rms_log_deviation);
  std::printf(
      "without recalibration: last goal decay rate error %.1f %%, rms log deviation %.3f, "
      "max %.3f\n",
      100.0 * without.last_goal_decay.relative_rate_error,
      without.last_goal_decay.rms_log_deviation, without.last_goal_decay.max_log_deviation);
}

// A camera knocked by 5 deg mid-mission, after the servo has calibrated itself: the updater
// detects the change, the servo makes RR-3507's two motions again, and its eMc follows the new
// mount in bounded steps.
TEST(RecalibrationLoopTest, AKnockedCameraIsFollowedInBoundedSteps) {
  Scenario scenario;
  scenario.wrong_start = false;
  scenario.bumps = {sim::RandomCameraBump(16.0, 5.0 * kDegree, 0.0, 11)};
  const Outcome knocked = RunMission(scenario);
  ASSERT_TRUE(knocked.complete);
  EXPECT_GE(knocked.changes, 1);
  EXPECT_LT(knocked.used.rotation_rad, 0.2 * kDegree);
  EXPECT_LT(knocked.used.translation_m, 2e-3);
  // No jump larger than the bounded step (0.1 deg and 0.5 mm per image by default).
  const RecalibrationOptions defaults;
  EXPECT_LE(knocked.largest_rotation_step_rad, defaults.max_rotation_step_rad + 1e-9);
  EXPECT_LE(knocked.largest_translation_step_m, defaults.max_translation_step_m + 1e-9);
  // Followed within a stated number of keyframe motions.
  EXPECT_GE(knocked.motions_to_follow, 0);
  EXPECT_LE(knocked.motions_to_follow, 30);
  std::printf(
      "knocked 5 deg: %lld change(s) detected, servo's eMc within 0.5 deg / 5 mm of the new "
      "mount after %ld motions, final %.3f deg %.2f mm; largest step %.3f deg %.2f mm\n",
      static_cast<long long>(knocked.changes), knocked.motions_to_follow,
      knocked.used.rotation_rad / kDegree, 1e3 * knocked.used.translation_m,
      knocked.largest_rotation_step_rad / kDegree, 1e3 * knocked.largest_translation_step_m);
}

// Knocks at any moment (issue: the updater missed those before its estimate had settled):
// each is found within a second, and the servo ends within 0.1 deg / 1 mm of the new mount.
void ExpectKnocksFollowed(const std::vector<sim::CameraBump>& bumps, const char* what) {
  Scenario scenario;
  scenario.bumps = bumps;
  const Outcome knocked = RunMission(scenario);
  ASSERT_TRUE(knocked.complete) << what;
  ASSERT_EQ(knocked.change_times_s.size(), bumps.size()) << what;
  for (size_t k = 0; k < bumps.size(); ++k) {
    const double latency = knocked.change_times_s[k] - bumps[k].time_s;
    EXPECT_GE(latency, 0.0) << what << ": found before the knock";
    EXPECT_LE(latency, 1.0) << what;
  }
  EXPECT_TRUE(knocked.usable) << what;
  EXPECT_LT(knocked.used.rotation_rad, 0.1 * kDegree) << what;
  EXPECT_LT(knocked.used.translation_m, 1e-3) << what;
  std::printf("%s: found after", what);
  for (size_t k = 0; k < bumps.size(); ++k) {
    std::printf(" %.0f ms", 1e3 * (knocked.change_times_s[k] - bumps[k].time_s));
  }
  std::printf("; servo's final eMc %.3f deg %.2f mm off the new mount\n",
              knocked.used.rotation_rad / kDegree, 1e3 * knocked.used.translation_m);
}

TEST(RecalibrationLoopTest, AKnockDuringTheFirstExcitationTurnIsFollowed) {
  ExpectKnocksFollowed({sim::RandomCameraBump(3.0, 4.0 * kDegree, 0.010, 21)},
                       "knocked at 3 s (first excitation turn)");
}

TEST(RecalibrationLoopTest, AKnockBeforeTheFirstUsableEstimateIsFollowed) {
  ExpectKnocksFollowed({sim::RandomCameraBump(6.0, 4.0 * kDegree, 0.010, 22)},
                       "knocked at 6 s (before the window settled)");
}

TEST(RecalibrationLoopTest, TwoKnocksAFewSecondsApartAreBothFollowed) {
  ExpectKnocksFollowed({sim::RandomCameraBump(12.0, 3.0 * kDegree, 0.008, 23, 0),
                        sim::RandomCameraBump(15.0, 2.0 * kDegree, 0.005, 23, 1)},
                       "knocked at 12 s and 15 s");
}

TEST(RecalibrationLoopTest, AKnockWhileTheArmStandsStillIsFollowed) {
  Scenario scenario;
  scenario.knock_when_still_deg = 2.0;
  const Outcome knocked = RunMission(scenario);
  ASSERT_TRUE(knocked.complete);
  ASSERT_GE(knocked.still_knock_time_s, 0.0) << "the arm never stood still near the second goal";
  ASSERT_EQ(knocked.change_times_s.size(), 1u);
  const double latency = knocked.change_times_s.front() - knocked.still_knock_time_s;
  EXPECT_GE(latency, 0.0);
  EXPECT_LE(latency, 1.0);
  EXPECT_TRUE(knocked.usable);
  EXPECT_LT(knocked.used.rotation_rad, 0.1 * kDegree);
  EXPECT_LT(knocked.used.translation_m, 1e-3);
  std::printf(
      "knocked by 2 deg / 5 mm at %.2f s, the arm nearly still: found after %.0f ms; "
      "servo's final eMc %.3f deg %.2f mm off the new mount\n",
      knocked.still_knock_time_s, 1e3 * latency, knocked.used.rotation_rad / kDegree,
      1e3 * knocked.used.translation_m);
}

// A mount creeping by 1 deg and 1 mm a minute from the start: found as a drift, not as knocks, and
// the servo's eMc follows it within 0.2 deg and 2 mm on the second goal.
TEST(RecalibrationLoopTest, ACreepingMountIsFollowedAsADrift) {
  Scenario creeping;
  creeping.drift = sim::RandomCameraDrift(0.0, kDegree / 60.0, 1e-3 / 60.0, 5);
  const Outcome outcome = RunMission(creeping);
  ASSERT_TRUE(outcome.complete);
  EXPECT_EQ(outcome.drifts, 1);
  EXPECT_TRUE(outcome.change_times_s.empty()) << outcome.change_times_s.size() << " knocks found";
  EXPECT_LT(outcome.tracking_max.rotation_rad, 0.2 * kDegree)
      << outcome.tracking_max.rotation_rad / kDegree << " deg";
  EXPECT_LT(outcome.tracking_max.translation_m, 2e-3)
      << 1e3 * outcome.tracking_max.translation_m << " mm";
  EXPECT_TRUE(outcome.usable);
  EXPECT_LT(outcome.used.rotation_rad, 0.1 * kDegree);
  EXPECT_LT(outcome.used.translation_m, 1e-3);
}

// Three times faster: without taking the drift off its command the servo lagged it by 0.3 mm,
// never reached its first goal, and its drift window, left without motions, was used 4 sigmas
// off.
TEST(RecalibrationLoopTest, AFastCreepIsTakenOffTheCommandAndEveryGoalIsReached) {
  Scenario creeping;
  creeping.drift = sim::RandomCameraDrift(0.0, 3.0 * kDegree / 60.0, 3e-3 / 60.0, 5);
  const Outcome outcome = RunMission(creeping);
  ASSERT_TRUE(outcome.complete);
  EXPECT_GE(outcome.drifts, 1);
  EXPECT_LT(outcome.tracking_max.rotation_rad, 0.2 * kDegree)
      << outcome.tracking_max.rotation_rad / kDegree << " deg";
  EXPECT_LT(outcome.tracking_max.translation_m, 2e-3)
      << 1e3 * outcome.tracking_max.translation_m << " mm";
  EXPECT_LT(outcome.used.rotation_rad, 0.1 * kDegree);
  EXPECT_LT(outcome.used.translation_m, 1e-3);
}

TEST(RecalibrationLoopTest, NoChangeIsFoundWithoutAKnock) {
  // From 10 deg / 5 cm off: the updater's early estimates are poor, and must not look like
  // knocks.
  const Outcome outcome = RunMission(Scenario{});
  ASSERT_TRUE(outcome.complete);
  EXPECT_TRUE(outcome.change_times_s.empty())
      << outcome.change_times_s.size() << " false alarms, the first at "
      << outcome.change_times_s.front() << " s";
  EXPECT_EQ(outcome.drifts, 0) << "a fixed mount taken for a drifting one";
}

// A camera whose stamps lag its images by 40 ms: the robot poses paired with them are the wrong
// ones while the arm moves. The servo told the offset (as eyeloop calibrate --lcm-log
// --estimate-time-offset measures it) pairs them right again.
TEST(RecalibrationLoopTest, ACameraClockOffsetIsCompensatedByTheTimeOffset) {
  Scenario lagging;
  lagging.camera_time_offset_s = 0.04;
  const Outcome uncorrected = RunMission(lagging);
  lagging.servo_time_offset_s = -0.04;
  const Outcome corrected = RunMission(lagging);
  ASSERT_TRUE(uncorrected.complete);
  ASSERT_TRUE(corrected.complete);
  ASSERT_TRUE(corrected.usable);
  EXPECT_LT(corrected.online.rotation_rad, 0.05 * kDegree);
  EXPECT_LT(corrected.online.translation_m, 0.5e-3);
  // Uncorrected, the motions break the rigidity invariants or the refined model: the updater
  // either never has a usable estimate (it says so) or a much worse one.
  EXPECT_TRUE(!uncorrected.usable ||
              uncorrected.online.rotation_rad > 2.0 * corrected.online.rotation_rad);
  std::printf(
      "images stamped 40 ms late: uncorrected, the updater's estimate is %s (%.3f deg "
      "%.2f mm); with the time offset %.3f deg %.2f mm\n",
      uncorrected.usable ? "usable" : "never usable", uncorrected.online.rotation_rad / kDegree,
      1e3 * uncorrected.online.translation_m, corrected.online.rotation_rad / kDegree,
      1e3 * corrected.online.translation_m);
}

}  // namespace
}  // namespace eyeloop::servo
