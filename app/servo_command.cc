// eyeloop servo: the servoing executable, an LCM node (servo/servo_node.h).
#include "app/command.h"
#include "app/estimate_json.h"
#include "app/handeye_file.h"
#include "app/lcm_connection.h"
#include "app/live_display.h"
#include "app/option_parser.h"
#include "app/servo_log.h"
#include "app/servo_options.h"
#include "app/stop_signal.h"
#include "calib/observability.h"
#include "calib/online_handeye.h"
#include "core/file_io.h"
#include "core/input_error.h"
#include "core/pose.h"
#include "core/pose_json.h"
#include "io/online_handeye_state.h"
#include "servo/mission.h"
#include "servo/servo_node.h"
#include "vision/camera_intrinsics.h"

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

namespace eyeloop::app {
namespace {

// What --report says of the image stream: when the tag was lost and whether the servo detected
// it again, and the gaps between received images longer than the robot timeout (the robot
// away).
class StreamEvents {
 public:
  void Add(const servo::ServoIteration& iteration, double robot_timeout_s) {
    // Every image counts, late ones included (they arrived); one not newer than the last is
    // out of order, not a gap.
    if (last_image_utime_ && iteration.image_utime <= *last_image_utime_) return;
    if (last_image_utime_ &&
        iteration.image_utime - *last_image_utime_ > std::llround(robot_timeout_s * 1e6)) {
      gaps_.push_back(
          {{"after_image_utime", *last_image_utime_},
           {"before_image_utime", iteration.image_utime},
           {"gap_s", 1e-6 * static_cast<double>(iteration.image_utime - *last_image_utime_)}});
      detected_since_gap_ = 0;
    }
    last_image_utime_ = iteration.image_utime;
    if (iteration.state == servo::ServoState::kTargetLost) {
      ++target_lost_images_;
      if (first_target_lost_utime_ == 0) first_target_lost_utime_ = iteration.image_utime;
      last_target_lost_utime_ = iteration.image_utime;
      detected_since_target_lost_ = 0;
    }
    if (iteration.detected) {
      ++detected_since_target_lost_;
      ++detected_since_gap_;
    }
  }

  void AddTo(nlohmann::ordered_json& report) const {
    report["target_lost_images"] = target_lost_images_;
    report["first_target_lost_image_utime"] = first_target_lost_utime_;
    report["last_target_lost_image_utime"] = last_target_lost_utime_;
    report["detected_after_last_target_lost"] = detected_since_target_lost_;
    report["image_gaps"] = gaps_;
    report["detected_after_last_gap"] = detected_since_gap_;
    report["last_image_utime"] = last_image_utime_.value_or(0);
  }

 private:
  std::optional<std::int64_t> last_image_utime_;
  long target_lost_images_ = 0;
  std::int64_t first_target_lost_utime_ = 0, last_target_lost_utime_ = 0;
  long detected_since_target_lost_ = 0, detected_since_gap_ = 0;
  nlohmann::ordered_json gaps_ = nlohmann::ordered_json::array();
};

constexpr double kDegree = M_PI / 180.0;

// How far apart two hand-eye transforms are: the rotation angle between them (rad) and the
// distance between the camera centres (m), both in the end-effector frame.
struct HandEyeDistance {
  double rotation_rad = 0.0;
  double translation_m = 0.0;
};
HandEyeDistance Distance(const Eigen::Isometry3d& eMc_a, const Eigen::Isometry3d& eMc_b) {
  return {Eigen::AngleAxisd(eMc_a.linear().transpose() * eMc_b.linear()).angle(),
          (eMc_a.translation() - eMc_b.translation()).norm()};
}

// "t (x, y, z) mm, q (w, x, y, z)": an eMc on one line.
std::string PoseLine(const Eigen::Isometry3d& eMc) {
  const Eigen::Vector3d t = 1e3 * eMc.translation();
  const Eigen::Vector4d q = eyeloop::QuaternionWxyz(eMc.linear());
  std::ostringstream text;
  text << std::fixed << std::setprecision(2) << "t (" << t.x() << ", " << t.y() << ", " << t.z()
       << ") mm, q (" << std::setprecision(5) << q(0) << ", " << q(1) << ", " << q(2) << ", "
       << q(3) << ")";
  return text.str();
}

// The updater's verdict in words: "full, usable: refined over 12 stations, 1-sigma 0.21 deg,
// 1.3 mm"; the bounds of the estimate the servo would take (the refined one when usable).
std::string VerdictLine(const calib::OnlineEstimate& online) {
  std::ostringstream text;
  text << calib::ToString(online.estimate.observability) << ", "
       << (online.usable() ? "usable" : "not usable") << ": ";
  double rotation_sigma_rad = online.uncertainty.rotation_sigma_rad;
  double translation_sigma_m = online.uncertainty.translation_sigma_m;
  if (online.refined_usable) {
    text << "refined over " << online.refined.stations << " stations";
    rotation_sigma_rad = online.refined.RotationSigma();
    translation_sigma_m = online.refined.TranslationSigma();
  } else {
    text << "linear";
  }
  text << ", 1-sigma " << std::fixed << std::setprecision(2) << rotation_sigma_rad / kDegree
       << " deg, " << std::setprecision(1) << 1e3 * translation_sigma_m << " mm";
  return text.str();
}

// The updater's verdict for --report: the linear estimate's, the refined one's, and the eMc the
// servo takes from them; SI units, undetermined values null.
nlohmann::ordered_json VerdictToJson(const calib::OnlineEstimate& online) {
  const auto finite_or_null = [](double value) {
    return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json();
  };
  const nlohmann::ordered_json linear_estimate = EstimateToJson(online.estimate, {});
  nlohmann::ordered_json refined;  // null when the window has not run
  if (online.refined.valid) {
    refined = {{"usable", online.refined_usable},
               {"stations", online.refined.stations},
               {"rotation_sigma_rad", finite_or_null(online.refined.RotationSigma())},
               {"translation_sigma_m", finite_or_null(online.refined.TranslationSigma())},
               {"eMc", PoseToJson(online.refined.eMc)}};
  }
  return {{"observability", calib::ToString(online.estimate.observability)},
          {"message", online.estimate.message},
          {"usable", online.usable()},
          {"eMc", online.usable() ? PoseToJson(online.eMc()) : nlohmann::ordered_json()},
          {"from", online.usable() ? (online.refined_usable ? "refined" : "linear") : "none"},
          {"linear",
           {{"rotation_usable", online.rotation_usable},
            {"translation_usable", online.translation_usable},
            {"rotation_sigma_rad", finite_or_null(online.uncertainty.rotation_sigma_rad)},
            {"translation_sigma_m", finite_or_null(online.uncertainty.translation_sigma_m)},
            {"rotation_excitation", online.rotation_excitation},
            {"translation_excitation", online.translation_excitation},
            {"effective_motion_count", online.effective_motion_count},
            {"eMc", linear_estimate.at("eMc")},
            {"covariance", linear_estimate.at("covariance")}}},
          {"refined", refined}};
}

// A --recalibration-state file that exists must be one this servo can continue from: checked
// before anything starts, with the way out in the message. A missing one is written now
// (nothing learnt yet), so that an unwritable path fails here, not mid-mission.
void CheckRecalibrationState(const servo::RecalibrationOptions& recalibration) {
  const std::string& path = recalibration.state_path;
  if (path.empty()) return;
  if (!std::filesystem::exists(path)) {
    try {
      io::SaveOnlineHandEye(path, calib::OnlineHandEye(recalibration.updater));
    } catch (const InputError& error) {
      throw InputError(std::string("--recalibration-state: ") + error.what());
    }
    return;
  }
  try {
    io::LoadOnlineHandEye(path, recalibration.updater);
  } catch (const InputError& error) {
    throw InputError(std::string("--recalibration-state: ") + error.what() +
                     " (the servo does not start over on its own: delete the file to start the "
                     "recalibration afresh)");
  }
}

}  // namespace

int RunServo(const Arguments& arguments) {
  ServoOptionText text;
  RecalibrationOptionText recalibration_text;
  std::string goal, mission_path, eMc_path, lcm_url, log_path, report_path, timeout = "0";
  bool quiet = false, display = false;
  OptionParser parser(
      "servo --eMc FILE [--goal TX,TY,TZ,QW,QX,QY,QZ | --mission FILE] [options]",
      "The servoing node: subscribes camera images and robot state over LCM, detects the\n"
      "AprilTag, runs the task-function servo T_c = -lambda L^+ (s - s*) to each goal of the\n"
      "mission in turn, and publishes end-effector velocity commands and servo status\n"
      "(channels in messages/channels.h). A goal is the desired tag pose in the camera frame.\n"
      "With --recalibrate, eMc is estimated online from the servo's own motions (each applied\n"
      "update printed). Exits 0 once every goal is reached.");
  parser.AddOption("eMc", "FILE",
                   "initial hand-eye estimate: the --json or --visp-yaml output of eyeloop "
                   "calibrate (required)",
                   &eMc_path);
  parser.AddOption("goal", "TX,TY,TZ,QW,QX,QY,QZ",
                   "one goal cdMo (m, quaternion w,x,y,z); default 0,0,0.5,0,1,0,0: the tag "
                   "centred, upright, 0.5 m ahead",
                   &goal);
  parser.AddOption("mission", "FILE", "a JSON file of goals (see the README)", &mission_path);
  parser.AddOption("lcm-url", "URL", "LCM provider URL (default: LCM's own default)", &lcm_url);
  parser.AddOption("log", "FILE.csv", "write one CSV line per image", &log_path);
  parser.AddOption("report", "FILE.json",
                   "on exit, write the result, the counters, the target losses, the gaps in the "
                   "image stream (longer than the robot timeout, 0.5 s), the initial and final "
                   "eMc and the recalibration's motions, updates and verdict",
                   &report_path);
  parser.AddOption("timeout", "S", "give up after S wall seconds (exit 1); 0 never (default)",
                   &timeout);
  parser.AddFlag("quiet", "no progress lines (applied hand-eye updates are still printed)", &quiet);
  parser.AddFlag("display",
                 "show the images, the detected and the desired corners in an X window "
                 "(when $DISPLAY is set)",
                 &display);
  AddServoOptions(parser, &text);
  AddRecalibrationOptions(parser, &recalibration_text);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;

  if (eMc_path.empty()) throw InputError("--eMc FILE is required (eyeloop calibrate's output)");
  if (!goal.empty() && !mission_path.empty()) {
    throw InputError("--goal and --mission: give one or the other");
  }
  servo::ServoNodeOptions options = MakeServoNodeOptions(text);
  options.recalibration = MakeRecalibrationOptions(recalibration_text);
  options.eMc = LoadHandEye(eMc_path);
  options.mission = !mission_path.empty() ? servo::LoadMission(mission_path)
                                          : std::vector<servo::Goal>{servo::ParseGoal(
                                                "--goal", goal.empty() ? "0,0,0.5,0,1,0,0" : goal)};
  const double timeout_s = ParseNumber("timeout", timeout);
  if (!(timeout_s >= 0.0)) throw InputError("--timeout: must be >= 0");

  if (options.recalibration.enabled) CheckRecalibrationState(options.recalibration);

  const std::unique_ptr<lcm::LCM> lcm = OpenLcm("servo", lcm_url, std::cerr);
  if (!lcm) return kExitFailure;
  servo::ServoNode node(*lcm, options);
  // The eMc the servo starts from: --eMc's, or a restored state's estimate.
  const Eigen::Isometry3d initial_eMc = node.servo().eMc();
  // Motions accepted since the state began (a restored state's included); the estimate uses
  // motion_count() of them (fewer after a detected change of eMc).
  const auto motions_accepted = [&]() { return node.updater()->keyframes().counts().accepted; };
  const std::int64_t initial_motions = node.updater() ? motions_accepted() : 0;
  Eigen::Isometry3d servo_eMc = initial_eMc;
  std::unique_ptr<ServoLog> log;
  if (!log_path.empty()) log = std::make_unique<ServoLog>(log_path);
  std::int64_t last_print_utime = 0;
  // For --report: target losses and gaps in the image stream (a robot away, restarted).
  StreamEvents events;
  std::unique_ptr<LiveDisplay> live;
  if (display) {
    if (LiveDisplay::Available()) {
      live = std::make_unique<LiveDisplay>();
    } else {
      std::cerr
          << "eyeloop servo: --display: no X display ($DISPLAY is not set); going on without\n";
    }
  }
  node.OnIteration([&](const servo::ServoIteration& iteration) {
    if (log) log->Add(iteration, std::nullopt);
    // Every accepted motion, but with --quiet only those that changed the servo's eMc.
    if (iteration.handeye_updated || (iteration.motion_accepted && !quiet)) {
      const calib::OnlineEstimate& online = *iteration.online;
      std::cout << "recalibration: motion " << motions_accepted() << ", " << VerdictLine(online);
      if (iteration.handeye_updated) {
        const HandEyeDistance step = Distance(servo_eMc, iteration.eMc_used);
        const HandEyeDistance left = Distance(iteration.eMc_used, online.eMc());
        std::cout << std::fixed << ": eMc update " << node.counters().handeye_updates
                  << ", moved since the previous one " << std::setprecision(2)
                  << step.rotation_rad / kDegree << " deg " << std::setprecision(1)
                  << 1e3 * step.translation_m << " mm, now " << std::setprecision(2)
                  << left.rotation_rad / kDegree << " deg " << std::setprecision(1)
                  << 1e3 * left.translation_m << " mm from the estimate\n";
      } else {
        std::cout << ": eMc unchanged\n";
      }
    }
    if (iteration.handeye_updated) servo_eMc = iteration.eMc_used;
    // The recalibration's initial motions come before the mission's goals (their goals are the
    // node's own: no desired corners for them).
    const bool excitation = iteration.excitation >= 0;
    const std::string goal_name =
        excitation ? "excitation motion " + std::to_string(iteration.excitation + 1) + "/2"
                   : "goal " + std::to_string(iteration.goal_index + 1);
    if (live && iteration.image) {
      std::vector<Eigen::Vector2d> desired;
      for (const Eigen::Vector3d& o_p : iteration.model_points_o) {
        if (excitation) break;
        desired.push_back(vision::ProjectToPixel(options.intrinsics,
                                                 options.mission[iteration.goal_index].cdMo * o_p));
      }
      live->Show(
          *iteration.image, iteration.corners_px, desired,
          goal_name + ": " +
              (iteration.detected ? std::to_string(1e3 * iteration.step.translation_error_m) + " mm"
                                  : iteration.reason));
    }
    events.Add(iteration, options.robot_timeout_s);
    if (quiet || iteration.image_utime - last_print_utime < 500'000) return;
    last_print_utime = iteration.image_utime;
    if (excitation) {
      std::cout << goal_name << " (recalibration, before goal " << iteration.goal_index + 1
                << "): ";
    } else {
      std::cout << goal_name << "/" << options.mission.size() << " '"
                << options.mission[iteration.goal_index].name << "': ";
    }
    if (iteration.detected) {
      std::cout << std::fixed << std::setprecision(2) << 1e3 * iteration.step.translation_error_m
                << " mm, " << std::setprecision(3)
                << iteration.step.rotation_error_rad * 180.0 / M_PI << " deg"
                << (iteration.step.saturated ? " (saturated)" : "") << "\n";
    } else {
      std::cout << (iteration.reason.empty() ? "no detection" : iteration.reason) << "\n";
    }
  });
  if (!quiet) {
    std::cout << "eyeloop servo: session " << node.session_id() << ", " << options.mission.size()
              << " goal(s), LCM '" << EffectiveLcmUrl(lcm_url) << "'\n";
    if (const calib::OnlineHandEye* updater = node.updater()) {
      std::cout << "recalibration: ";
      if (initial_motions > 0) {
        std::cout << "resumed from " << options.recalibration.state_path << ", " << initial_motions
                  << " motions accepted (" << updater->motion_count() << " in the estimate), "
                  << VerdictLine(updater->Solve()) << "\n";
      } else {
        std::cout << "no motion yet"
                  << (options.recalibration.state_path.empty()
                          ? std::string()
                          : ", state saved to " + options.recalibration.state_path)
                  << "\n";
      }
      std::cout << "recalibration: the servo starts from eMc " << PoseLine(initial_eMc)
                << (initial_eMc.matrix() == options.eMc.matrix() ? " (--eMc)"
                                                                 : " (the state's estimate)")
                << "\n";
    }
  }

  const servo::ServoNode::RunResult result = node.Run(InstallStopSignalHandlers(), 0.2, timeout_s);
  const servo::ServoNodeCounters& counters = node.counters();
  std::cout << "eyeloop servo: " << counters.images << " images (" << counters.detected
            << " with the tag, " << counters.late << " late, " << counters.malformed
            << " refused), " << counters.commands << " commands; "
            << (node.MissionComplete() ? "mission complete" : "mission not complete") << "\n";
  if (const calib::OnlineHandEye* updater = node.updater()) {
    std::cout << "eyeloop servo: recalibration: " << motions_accepted() << " motions accepted ("
              << counters.motions_accepted << " this run, " << updater->motion_count()
              << " in the estimate), " << counters.handeye_updates << " eMc updates, "
              << VerdictLine(updater->Solve()) << "; eMc " << PoseLine(node.servo().eMc()) << "\n";
  }
  if (result == servo::ServoNode::RunResult::kLcmFailed) {
    std::cerr << "eyeloop servo: LCM failed\n";
    return kExitFailure;
  }
  if (result == servo::ServoNode::RunResult::kTimedOut) {
    std::cerr << "eyeloop servo: timed out after " << timeout_s << " s\n";
  }
  if (!report_path.empty()) {
    const auto result_name = [&]() {
      switch (result) {
        case servo::ServoNode::RunResult::kMissionComplete:
          return "mission_complete";
        case servo::ServoNode::RunResult::kStopped:
          return "stopped";
        case servo::ServoNode::RunResult::kTimedOut:
          return "timed_out";
        case servo::ServoNode::RunResult::kLcmFailed:
          return "lcm_failed";
      }
      return "unknown";
    };
    nlohmann::ordered_json report = {
        {"result", result_name()},
        {"mission_complete", node.MissionComplete()},
        {"goals_reached",
         node.MissionComplete() ? static_cast<int>(options.mission.size()) : node.goal_index()},
        {"session_id", node.session_id()},
        {"images", counters.images},
        {"detected", counters.detected},
        {"not_detected", counters.not_detected},
        {"late", counters.late},
        {"malformed", counters.malformed},
        {"waiting", counters.waiting},
        {"commands", counters.commands},
        {"robot_states", counters.robot_states}};
    events.AddTo(report);
    report["initial_eMc"] = PoseToJson(initial_eMc);
    report["eMc"] = PoseToJson(node.servo().eMc());
    nlohmann::ordered_json recalibration = {{"enabled", node.updater() != nullptr}};
    if (const calib::OnlineHandEye* updater = node.updater()) {
      recalibration["state_path"] = options.recalibration.state_path;
      recalibration["motions_at_start"] = initial_motions;
      recalibration["motions_accepted"] = motions_accepted();
      recalibration["motions_accepted_this_run"] = counters.motions_accepted;
      recalibration["motions_in_estimate"] = updater->motion_count();
      recalibration["changes_detected"] = updater->window().changes();
      recalibration["handeye_updates"] = counters.handeye_updates;
      recalibration["verdict"] = VerdictToJson(updater->Solve());
    }
    report["recalibration"] = recalibration;
    eyeloop::WriteFileAtomically(report_path, report.dump(2) + "\n");
  }
  return node.MissionComplete() ? kExitOk : kExitFailure;
}

}  // namespace eyeloop::app
