#include "app/mission_demo.h"
#include "app/estimate_json.h"
#include "app/servo_report.h"
#include "core/pose_json.h"

#include "app/servo_log.h"
#include "calib/refinement.h"
#include "core/random_draws.h"
#include "core/rotation.h"
#include "core/units.h"
#include "messages/lcm_wait.h"
#include "recording/lcm_recorder.h"

#include "servo/decay_fit.h"
#include "sim/in_process_loop.h"
#include "sim/sim_robot_node.h"
#include "sim/station_simulator.h"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <optional>
#include <random>
#include <utility>

namespace eyeloop::app {
namespace {

// The tag at (x, y, z) in the camera frame, facing the camera, then turned by `tilt_x`,
// `tilt_y` about its own axes and `spin` about its normal (degrees).
servo::Goal FacingGoal(const std::string& name, double x, double y, double z, double tilt_x_deg,
                       double tilt_y_deg, double spin_deg) {
  servo::Goal goal;
  goal.name = name;
  goal.cdMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal() *
                       Eigen::AngleAxisd(spin_deg * kDegree, Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(tilt_x_deg * kDegree, Eigen::Vector3d::UnitX()) *
                       Eigen::AngleAxisd(tilt_y_deg * kDegree, Eigen::Vector3d::UnitY());
  goal.cdMo.translation() = Eigen::Vector3d(x, y, z);
  return goal;
}

double Percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t index =
      std::min(values.size() - 1, static_cast<size_t>(std::floor(fraction * (values.size() - 1))));
  return values[index];
}

}  // namespace

HandEyeError HandEyeErrorAgainst(const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& truth) {
  return {eyeloop::RotationAngle(truth.linear().transpose() * eMc.linear()) / kDegree,
          (eMc.translation() - truth.translation()).norm()};
}

Eigen::Isometry3d DisplacedHandEye(const Eigen::Isometry3d& eMc, double rotation_deg,
                                   double translation_mm, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d axis = eyeloop::DrawVector3(normal, rng).normalized();
  const Eigen::Vector3d shift = eyeloop::DrawVector3(normal, rng).normalized();
  Eigen::Isometry3d displaced = eMc;
  displaced.linear() = eMc.linear() * Eigen::AngleAxisd(rotation_deg * kDegree, axis);
  displaced.translation() += 1e-3 * translation_mm * shift;
  return displaced;
}

std::vector<servo::Goal> DefaultDemoMission() {
  return {FacingGoal("closer, tilted", 0.02, -0.015, 0.40, 12.0, 0.0, 10.0),
          FacingGoal("off-centre, turned", -0.04, 0.03, 0.55, 0.0, -10.0, -25.0),
          FacingGoal("nominal view", 0.0, 0.0, 0.5, 0.0, 0.0, 0.0)};
}

MissionDemoOptions DemoMissionOptions(servo::ServoNodeOptions servo, bool recalibration,
                                      std::uint32_t seed) {
  MissionDemoOptions mission;
  mission.servo = std::move(servo);
  mission.servo.mission = DefaultDemoMission();
  mission.servo.recalibration.enabled = recalibration;
  // The linear updater's one-sigma bounds are conservative (about 3x the errors measured in
  // this demo): estimates within 1.7 deg and 15 mm are taken, in bounded steps.
  mission.servo.recalibration.updater.max_rotation_sigma_rad = 0.03;
  mission.servo.recalibration.updater.max_translation_sigma_m = 0.015;
  mission.robot.eMc = sim::DefaultHandEye(seed);
  mission.robot.seed = seed;
  mission.robot.camera.seed = seed;
  // The simulated camera is the one the servo is told of (demo --intrinsics renders through
  // that lens): a servo whose model is not the camera's refuses its images (servo/servo_node.h).
  mission.robot.camera = sim::WithIntrinsics(mission.robot.camera, mission.servo.intrinsics);
  mission.servo.eMc = mission.robot.eMc;
  return mission;
}

namespace {

// A goal reached after `time_s`: the true tag pose's error against the goal, and how far the
// camera centre is from where the goal puts it.
void MeasureGoal(const Eigen::Isometry3d& true_cMo, const Eigen::Isometry3d& cdMo, double time_s,
                 GoalOutcome* outcome) {
  outcome->reached = true;
  outcome->time_s = time_s;
  const servo::TagPoseError error = servo::MeasureTagPoseError(true_cMo, cdMo);
  outcome->true_translation_error_m = error.translation_m;
  outcome->true_rotation_error_rad = error.rotation_rad;
  outcome->true_camera_centre_error_m = (cdMo * true_cMo.inverse()).translation().norm();
}

// The updater's state at the end: its own estimate against the truth, and how many of its
// window's stations come from the current mount (measured at or after `mount_utime`).
void AddUpdaterEstimate(const calib::OnlineHandEye& updater, const Eigen::Isometry3d& true_eMc,
                        std::int64_t mount_utime, MissionDemoResult* result) {
  result->changes_detected = updater.window().changes();
  result->drifts_detected = updater.window().drifts();
  result->drifting_at_end = updater.window().drifting();
  if (result->drifting_at_end) {
    const calib::WindowRefinement& refined = updater.window().refinement();
    result->drift_rotation_deg_per_min = 60.0 * refined.DriftRotationRate() / kDegree;
    result->drift_translation_mm_per_min = 6e4 * refined.DriftTranslationRate();
  }
  result->window_stations = static_cast<int>(updater.window().stations().size());
  for (const calib::Keyframe& keyframe : updater.window().stations()) {
    if (std::llround(1e6 * keyframe.time_s) >= mount_utime) ++result->window_stations_current_mount;
  }
  const calib::OnlineEstimate online = updater.Solve();
  result->online_usable = online.usable();
  result->online_refined = online.refined_usable;
  result->online_error = HandEyeErrorAgainst(online.eMc(), true_eMc);
  result->online_sigma = HandEyeError{online.RotationSigma() / kDegree, online.TranslationSigma()};
}

// The batch maximum-likelihood estimate on every station of the current mount (seen at
// `times_s`); of a drifting one (`drifting`) with the drift model, its eMc the one at the end.
void AddBatchEstimate(const std::vector<calib::Station>& stations,
                      const std::vector<double>& times_s, bool drifting,
                      const Eigen::Isometry3d& initial_eMc, const Eigen::Isometry3d& true_eMc,
                      MissionDemoResult* result) {
  result->current_mount_stations = static_cast<int>(stations.size());
  if (stations.size() < 3) return;
  calib::RefinementOptions options;
  if (drifting) {
    for (const double time_s : times_s) options.station_times_s.push_back(time_s - times_s.back());
    options.estimate_drift = true;
  }
  const calib::RefinementResult batch =
      calib::RefineMaximumLikelihood(stations, initial_eMc, 1.0, options);
  if (!batch.converged) return;
  result->has_batch = true;
  result->batch_error = HandEyeErrorAgainst(batch.eMc, true_eMc);
}

// The demo's "servo" JSON: the mission's outcome per goal, the hand-eye errors, the counts and
// the timing.
nlohmann::ordered_json MissionDemoJson(const MissionDemoResult& result,
                                       const MissionDemoOptions& options,
                                       const Eigen::Isometry3d& final_servo_eMc,
                                       const Eigen::Isometry3d& true_eMc) {
  nlohmann::ordered_json goals = nlohmann::ordered_json::array();
  for (size_t k = 0; k < result.goals.size(); ++k) {
    const GoalOutcome& goal = result.goals[k];
    nlohmann::ordered_json row = {{"name", goal.name},
                                  {"cdMo", PoseToJson(options.servo.mission[k].cdMo)},
                                  {"reached", goal.reached}};
    if (goal.reached) {
      row["time_s"] = goal.time_s;
      row["true_translation_error_m"] = goal.true_translation_error_m;
      row["true_rotation_error_deg"] = goal.true_rotation_error_rad / kDegree;
      row["true_camera_centre_error_m"] = goal.true_camera_centre_error_m;
      if (goal.decay_rate_per_s > 0.0) {
        row["decay_rate_per_s"] = goal.decay_rate_per_s;
        row["decay_rate_relative_error"] = goal.decay_rate_error;
        row["decay_rms_log_deviation"] = goal.decay_log_deviation;
      }
    }
    goals.push_back(row);
  }
  const bool tracked = !result.goals.empty() && result.goals.front().reached;
  nlohmann::ordered_json json = {
      {"mission_complete", result.mission_complete},
      {"stopped", result.stopped},
      {"goals", goals},
      {"initial_servo_eMc", PoseToJson(options.servo.eMc)},
      {"final_servo_eMc", PoseToJson(final_servo_eMc)},
      {"recalibration", options.servo.recalibration.enabled},
      {"initial_handeye_error_deg", result.initial_handeye_error.rotation_deg},
      {"initial_handeye_error_m", result.initial_handeye_error.translation_m},
      {"final_handeye_error_deg", result.final_handeye_error.rotation_deg},
      {"final_handeye_error_m", result.final_handeye_error.translation_m},
      {"handeye_within_0.1_deg_1_mm", result.handeye_within_target},
      // Measured from the first goal on: null when it was never reached.
      {"tracking_error_max_deg",
       tracked ? nlohmann::ordered_json(result.tracking_error_max.rotation_deg)
               : nlohmann::ordered_json()},
      {"tracking_error_max_m", tracked
                                   ? nlohmann::ordered_json(result.tracking_error_max.translation_m)
                                   : nlohmann::ordered_json()},
      {"motions_accepted", result.motions_accepted},
      {"handeye_updates", result.handeye_updates},
      {"camera_bumps", result.camera_bumps},
      {"changes_detected", result.changes_detected},
      {"drifts_detected", result.drifts_detected},
      {"drifting_at_end", result.drifting_at_end},
      {"drift_rotation_deg_per_min", result.drift_rotation_deg_per_min},
      {"drift_translation_mm_per_min", result.drift_translation_mm_per_min},
      {"true_eMc", PoseToJson(true_eMc)},
      {"gain_per_s", options.servo.servo.law.gain.lambda},
      {"images", result.images},
      {"commands", result.commands},
      {"commands_refused", result.commands_refused},
      {"processing_median_ms", result.processing_median_ms},
      {"processing_p99_ms", result.processing_p99_ms},
      {"wall_s", result.wall_s}};
  nlohmann::ordered_json knocks = nlohmann::ordered_json::array();
  for (const KnockReport& knock : result.knocks) {
    knocks.push_back({{"time_s", knock.time_s},
                      {"rotation_deg", knock.size.rotation_deg},
                      {"translation_m", knock.size.translation_m}});
  }
  json["knocks"] = knocks;
  nlohmann::ordered_json changes = nlohmann::ordered_json::array();
  for (const ChangeReport& change : result.changes) {
    nlohmann::ordered_json row = {
        {"time_s", change.time_s},
        {"latency_s", change.latency_s >= 0.0 ? nlohmann::ordered_json(change.latency_s)
                                              : nlohmann::ordered_json(nullptr)},
        {"false_alarm", change.latency_s < 0.0},
        {"by", change.by_change_detector ? "change detector" : "window test"}};
    if (change.by_change_detector) {
      row["estimated_rotation_deg"] = change.rotation_deg;
    }
    changes.push_back(row);
  }
  json["changes"] = changes;
  if (options.servo.recalibration.enabled) {
    json["online_estimate"] = {
        {"usable", result.online_usable},
        {"kind", result.online_refined ? "window maximum likelihood" : "linear"},
        {"rotation_error_deg", result.online_error.rotation_deg},
        {"translation_error_m", result.online_error.translation_m},
        {"rotation_sigma_deg", result.online_sigma.rotation_deg},
        {"translation_sigma_m", result.online_sigma.translation_m},
        {"window_stations", result.window_stations},
        {"window_stations_of_the_current_mount", result.window_stations_current_mount}};
  }
  nlohmann::ordered_json batch = {{"stations", result.current_mount_stations},
                                  {"converged", result.has_batch}};
  if (result.has_batch) {
    batch["rotation_error_deg"] = result.batch_error.rotation_deg;
    batch["translation_error_m"] = result.batch_error.translation_m;
  }
  json["batch_maximum_likelihood_on_the_current_mount"] = batch;
  return json;
}

}  // namespace

MissionDemoResult RunMissionDemo(const MissionDemoOptions& options, const std::string& step,
                                 std::ostream& out) {
  const auto wall_start = std::chrono::steady_clock::now();
  lcm::LCM lcm("memq://");
  sim::SimRobotNode robot(lcm, options.robot);
  servo::ServoNode node(lcm, options.servo);
  std::unique_ptr<recording::LcmRecorder> recorder;
  if (!options.record_path.empty())
    recorder = std::make_unique<recording::LcmRecorder>(lcm, options.record_path);
  const std::vector<servo::Goal>& mission = options.servo.mission;
  const double lambda = options.servo.servo.law.gain.lambda;

  std::unique_ptr<ServoLog> log;
  if (!options.log_path.empty()) log = std::make_unique<ServoLog>(options.log_path);

  MissionDemoResult result;
  result.goals.resize(mission.size());
  for (size_t k = 0; k < mission.size(); ++k) result.goals[k].name = mission[k].name;
  std::vector<double> processing_ms, goal_times, goal_errors;
  int current_goal = 0;
  std::int64_t goal_start_utime = -1, last_print_utime = 0;

  const auto close_goal = [&](std::int64_t utime) {
    GoalOutcome& outcome = result.goals[current_goal];
    MeasureGoal(robot.robot().TrueTagInCamera(), mission[current_goal].cdMo,
                1e-6 * static_cast<double>(utime - goal_start_utime), &outcome);
    if (!options.servo.servo.law.gain.adaptive) {
      const servo::DecayFit fit = servo::FitExponentialDecay(goal_times, goal_errors, lambda);
      outcome.decay_rate_per_s = fit.rate_per_s;
      outcome.decay_rate_error = fit.relative_rate_error;
      outcome.decay_log_deviation = fit.rms_log_deviation;
    }
    out << "      goal " << current_goal + 1 << " '" << outcome.name << "' reached in "
        << std::fixed << std::setprecision(2) << outcome.time_s << " s: true error "
        << std::setprecision(3) << 1e3 * outcome.true_translation_error_m << " mm, "
        << outcome.true_rotation_error_rad / kDegree << " deg\n";
    goal_times.clear();
    goal_errors.clear();
  };

  // The truth is asked for each time: the simulated camera may be knocked during the mission.
  result.initial_handeye_error =
      HandEyeErrorAgainst(options.servo.eMc, robot.robot().TrueHandEye());
  // Every station measured on the current mount (the simulator knows when it knocked the
  // camera), for the batch estimate to compare with.
  std::vector<calib::Station> current_mount;
  std::vector<double> current_mount_times_s;
  std::int64_t mount_utime = 0;
  size_t next_bump = 0;
  const std::vector<sim::CameraBump>& bumps_planned = options.robot.camera_bumps;
  const auto bump_utime = [&](size_t k) {
    return sim::SimRobot::kStartUtime + std::llround(1e6 * bumps_planned[k].time_s);
  };
  int last_excitation = -1;
  long bumps = 0, final_excitations = 0;
  Eigen::Isometry3d mount_before = robot.robot().TrueHandEye();
  const Eigen::Isometry3d start_mount = mount_before;
  node.OnIteration([&](const servo::ServoIteration& iteration) {
    processing_ms.push_back(1e3 * iteration.processing_s);
    if (robot.robot().camera_bumps_applied() != bumps) {
      bumps = robot.robot().camera_bumps_applied();
      const HandEyeError knock =
          HandEyeErrorAgainst(node.servo().eMc(), robot.robot().TrueHandEye());
      result.knocks.push_back(KnockReport{
          1e-6 * static_cast<double>(bump_utime(std::min(next_bump, bumps_planned.size() - 1)) -
                                     sim::SimRobot::kStartUtime),
          HandEyeErrorAgainst(robot.robot().TrueHandEye(), mount_before)});
      mount_before = robot.robot().TrueHandEye();
      out << "      the simulated camera was knocked at t = " << std::fixed << std::setprecision(2)
          << result.knocks.back().time_s << " s: the servo's eMc is now " << knock.rotation_deg
          << " deg, " << std::setprecision(1) << 1e3 * knock.translation_m
          << " mm off its new mount\n";
    }
    while (next_bump < bumps_planned.size() && iteration.image_utime >= bump_utime(next_bump)) {
      mount_utime = bump_utime(next_bump++);
      current_mount.clear();
      current_mount_times_s.clear();
    }
    if (iteration.station) {
      current_mount.push_back(*iteration.station);
      current_mount_times_s.push_back(1e-6 * static_cast<double>(iteration.image_utime));
    }
    if (iteration.handeye_changed) {
      ChangeReport change;
      change.time_s =
          1e-6 * static_cast<double>(iteration.image_utime - sim::SimRobot::kStartUtime);
      if (next_bump > 0) {
        change.latency_s = 1e-6 * static_cast<double>(iteration.image_utime - mount_utime);
      }
      if (next_bump > 0 && result.changes.size() > 0 &&
          result.changes.back().time_s * 1e6 + sim::SimRobot::kStartUtime >= mount_utime) {
        change.latency_s = -1.0;  // the knock was found already: this one is a false alarm
      }
      change.by_change_detector = iteration.change.has_value();
      if (iteration.change) {
        change.rotation_deg = iteration.change->rotation_rad.norm() / kDegree;
      }
      result.changes.push_back(change);
      out << "      t = " << std::fixed << std::setprecision(2) << change.time_s
          << " s: the updater found the camera's mount changed ("
          << (change.by_change_detector ? "change-point test" : "window test")
          << (change.latency_s >= 0.0
                  ? ", " + std::to_string(static_cast<int>(std::lround(1e3 * change.latency_s))) +
                        " ms after the knock"
                  : std::string(", a FALSE ALARM: no knock since the last change"));
      if (iteration.change) {
        out << "; estimated knock " << std::setprecision(2) << change.rotation_deg
            << " deg, likelihood ratio " << std::setprecision(0)
            << iteration.change->likelihood_ratio << ", "
            << node.updater()->change_detector().last_test().single_station_sigmas
            << " sigmas in one image";
      }
      out << "); it restarts from the new stations, the servo holds its eMc and makes the two "
             "large motions again\n";
    }
    if (node.counters().final_excitations != final_excitations) {
      final_excitations = node.counters().final_excitations;
      const servo::RecalibrationOptions& recalibration = options.servo.recalibration;
      out << "      the last goal is reached, but the updater's eMc is not settled (none usable, "
             "or "
             "one sigma above "
          << std::defaultfloat << std::setprecision(2)
          << recalibration.final_rotation_sigma_rad / kDegree << " deg / "
          << 1e3 * recalibration.final_translation_sigma_m
          << " mm): the excitation again before the mission ends (" << final_excitations
          << " of at most " << recalibration.max_final_excitations << ")\n";
    }
    if (iteration.detected && iteration.excitation != last_excitation) {
      if (last_excitation >= 0) {
        out << "      excitation motion " << last_excitation + 1 << " of 2 made (RR-3507 3.6.2: "
            << "large turns about distinct axes first)\n";
      }
      if (iteration.excitation < 0) {
        goal_start_utime = iteration.image_utime;
        goal_times.clear();
        goal_errors.clear();
      }
      last_excitation = iteration.excitation;
    }
    if (iteration.drift_changed) {
      const double time_s =
          1e-6 * static_cast<double>(iteration.image_utime - sim::SimRobot::kStartUtime);
      out << "      t = " << std::fixed << std::setprecision(2) << time_s << " s: ";
      if (node.updater()->window().drifting()) {
        out << "the updater found the camera's mount drifting ("
            << DriftLine(node.updater()->window().refinement())
            << "): it models the drift, and the servo follows it\n";
      } else {
        out << "the updater takes the camera's mount as fixed again\n";
      }
    }
    if (iteration.handeye_updated) {
      const HandEyeError online =
          HandEyeErrorAgainst(iteration.online->eMc(), robot.robot().TrueHandEye());
      const HandEyeError used =
          HandEyeErrorAgainst(iteration.eMc_used, robot.robot().TrueHandEye());
      out << "      eMc update " << node.counters().handeye_updates << " (motion "
          << node.counters().motions_accepted
          << "): " << (iteration.online->refined_usable ? "window ML" : "linear") << " estimate "
          << std::fixed << std::setprecision(3) << online.rotation_deg << " deg "
          << std::setprecision(2) << 1e3 * online.translation_m << " mm off the truth (1-sigma "
          << std::setprecision(3) << iteration.online->RotationSigma() / kDegree << " deg "
          << std::setprecision(2) << 1e3 * iteration.online->TranslationSigma()
          << " mm), servo now uses " << std::setprecision(3) << used.rotation_deg << " deg "
          << std::setprecision(2) << 1e3 * used.translation_m << " mm off\n";
    }
    if (current_goal > 0 || result.goals.front().reached) {
      const HandEyeError now = HandEyeErrorAgainst(node.servo().eMc(), robot.robot().TrueHandEye());
      HandEyeError& worst = result.tracking_error_max;
      worst.rotation_deg = std::max(worst.rotation_deg, now.rotation_deg);
      worst.translation_m = std::max(worst.translation_m, now.translation_m);
    }
    const servo::Goal& goal = mission[current_goal];
    if (log) {
      log->Add(iteration,
               SimulatorTruth{robot.robot().TrueTagInCamera(), robot.robot().TrueEndEffectorPose(),
                              goal.cdMo, robot.robot().TrueHandEye()});
    }
    if (goal_start_utime < 0) goal_start_utime = iteration.image_utime;
    if (iteration.detected && iteration.state == servo::ServoState::kServoing &&
        iteration.excitation < 0) {
      goal_times.push_back(1e-6 * static_cast<double>(iteration.image_utime - goal_start_utime));
      goal_errors.push_back(iteration.step.error_norm);
    }
    if (iteration.image_utime - last_print_utime >= 500'000 && iteration.detected) {
      last_print_utime = iteration.image_utime;
      out << "      t = " << std::fixed << std::setprecision(1)
          << 1e-6 * static_cast<double>(iteration.image_utime - sim::SimRobot::kStartUtime)
          << " s  goal " << current_goal + 1 << "/" << mission.size() << "  error "
          << std::setprecision(2) << 1e3 * iteration.step.translation_error_m << " mm "
          << std::setprecision(3) << iteration.step.rotation_error_rad / kDegree << " deg"
          << (iteration.step.saturated ? "  (velocity saturated)" : "") << "\n";
    }
    // The node moved to the next goal, or finished, on this image.
    if (node.goal_index() != current_goal ||
        (node.MissionComplete() && !result.goals.back().reached)) {
      close_goal(iteration.image_utime);
      if (node.goal_index() != current_goal) {
        current_goal = node.goal_index();
        goal_start_utime = iteration.image_utime;
      }
    }
  });

  out << step << " servoing the simulated Viper 850 through " << mission.size()
      << " goals (memq://, lockstep simulated time, " << std::defaultfloat
      << options.robot.camera_rate_hz << " images/s, lambda " << lambda << " 1/s)\n";
  const double max_s = options.max_goal_s * static_cast<double>(mission.size());
  const auto stop_requested = [&options] { return options.stop != nullptr && *options.stop; };
  sim::RunInProcess(lcm, robot, max_s,
                    [&]() { return node.MissionComplete() || stop_requested(); });
  result.stopped = !node.MissionComplete() && stop_requested();
  if (result.stopped) {
    node.PublishZeroCommand();
    messages::HandlePending(lcm);  // the robot receives it
    out << "      stopped by a signal: zero velocity commanded\n";
  }

  result.mission_complete = node.MissionComplete();
  result.images = node.counters().images;
  result.commands = node.counters().commands;
  result.commands_refused = robot.robot().gate().refused_total();
  result.processing_median_ms = Percentile(processing_ms, 0.5);
  result.processing_p99_ms = Percentile(processing_ms, 0.99);
  result.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.final_handeye_error = HandEyeErrorAgainst(node.servo().eMc(), robot.robot().TrueHandEye());
  result.motions_accepted = node.counters().motions_accepted;
  result.handeye_updates = node.counters().handeye_updates;
  result.camera_bumps = robot.robot().camera_bumps_applied();
  result.drifted = options.robot.camera_drift.has_value();
  if (result.drifted) result.drift = HandEyeErrorAgainst(robot.robot().TrueHandEye(), start_mount);
  if (recorder) {
    recorder->Flush();
    result.events_recorded = recorder->events_written();
    out << "      recorded " << result.events_recorded << " LCM messages in " << options.record_path
        << " (eyeloop calibrate --lcm-log " << options.record_path << " --sim-camera)\n";
  }
  if (const calib::OnlineHandEye* updater = node.updater()) {
    AddUpdaterEstimate(*updater, robot.robot().TrueHandEye(), mount_utime, &result);
  }
  AddBatchEstimate(current_mount, current_mount_times_s, result.drifted, node.servo().eMc(),
                   robot.robot().TrueHandEye(), &result);
  result.handeye_within_target = result.final_handeye_error.rotation_deg <= 0.1 &&
                                 result.final_handeye_error.translation_m <= 1e-3;

  result.json = MissionDemoJson(result, options, node.servo().eMc(), robot.robot().TrueHandEye());
  if (log && !options.plot_path.empty()) {
    log.reset();  // flush
    const std::string problem = PlotServoLog(options.log_path, options.plot_path);
    out << "      " << (problem.empty() ? "wrote " + options.plot_path : "no plot: " + problem)
        << "\n";
  }
  return result;
}

}  // namespace eyeloop::app
