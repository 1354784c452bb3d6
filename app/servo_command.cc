// eyeloop servo: the servoing executable, an LCM node (servo/servo_node.h).
#include "app/command.h"
#include "app/drop_log.h"
#include "app/handeye_file.h"
#include "app/lcm_connection.h"
#include "app/live_display.h"
#include "app/option_groups.h"
#include "app/option_parser.h"
#include "app/servo_log.h"
#include "app/servo_options.h"
#include "app/servo_report.h"
#include "app/stop_signal.h"
#include "app/target_option.h"
#include "calib/online_handeye.h"
#include "core/file_io.h"
#include "core/input_error.h"
#include "core/json_file.h"
#include "core/units.h"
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

// Every option of the command, as typed.
struct ServoCommandText {
  ServoOptionText servo;
  RecalibrationOptionText recalibration;
  std::string goal, mission_path, eMc_path, lcm_url, log_path, report_path, timeout = "0",
                                                                            target_file;
  bool quiet = false, display = false;
};

void AddServoCommandOptions(OptionParser& parser, ServoCommandText* text) {
  parser.AddOption("eMc", "FILE",
                   "initial hand-eye estimate: the --json, --visp-yaml or --export "
                   "easy-handeye output of eyeloop\n      calibrate, or easy_handeye's own "
                   "calibration YAML (required)",
                   &text->eMc_path);
  parser.AddOption("goal", "TX,TY,TZ,QW,QX,QY,QZ",
                   "one goal cdMo (m, quaternion w,x,y,z); default 0,0,0.5,0,1,0,0: the tag "
                   "centred, upright, 0.5 m ahead",
                   &text->goal);
  parser.AddOption("mission", "FILE", "a JSON file of goals (see the README)",
                   &text->mission_path);
  AddLcmUrlOption(parser, &text->lcm_url);
  parser.AddOption("log", "FILE.csv", "write one CSV line per image", &text->log_path);
  parser.AddOption("report", "FILE.json",
                   "on exit, write the result, the counters, the target losses, the gaps in the "
                   "image stream (longer than the robot timeout, 0.5 s), the initial and final "
                   "eMc and the recalibration's motions, updates and verdict",
                   &text->report_path);
  parser.AddOption("timeout", "S", "give up after S wall seconds (exit 1); 0 never (default)",
                   &text->timeout);
  parser.AddFlag("quiet", "no progress lines (applied hand-eye updates are still printed)",
                 &text->quiet);
  parser.AddFlag("display",
                 "show the images, the detected and the desired corners in an X window "
                 "(when $DISPLAY is set)",
                 &text->display);
  AddServoOptions(parser, &text->servo);
  parser.AddOption("target-file", "FILE",
                   "servo on the target this JSON file describes (eyeloop poses' --target-file: "
                   "an AprilTag grid, a chessboard, a circle grid, a ChArUco or ArUco board; "
                   "see docs/reference/targets.md) instead of the single tag of --tag-size and "
                   "--tag-id: the pose from all the points seen; with --features points, the "
                   "four that span the part in view. The goal is the pose of the target's frame",
                   &text->target_file);
  AddRecalibrationOptions(parser, &text->recalibration);
}

// The options checked and converted, the files they name read.
struct ServoCommandSettings {
  servo::ServoNodeOptions node;
  std::string lcm_url, log_path, report_path;
  double timeout_s = 0.0;
  bool quiet = false, display = false;
};

ServoCommandSettings MakeServoCommandSettings(const ServoCommandText& text) {
  if (text.eMc_path.empty()) {
    throw InputError("--eMc FILE is required (eyeloop calibrate's output)");
  }
  if (!text.goal.empty() && !text.mission_path.empty()) {
    throw InputError("--goal and --mission: give one or the other");
  }
  ServoCommandSettings settings;
  servo::ServoNodeOptions& options = settings.node;
  options = MakeServoNodeOptions(text.servo);
  options.recalibration = MakeRecalibrationOptions(text.recalibration);
  options.eMc = LoadHandEye(text.eMc_path);
  if (!text.target_file.empty()) {
    TargetOptionText target;
    target.target_file = text.target_file;
    const auto estimator = std::make_shared<TargetEstimator>(target);
    options.target = [estimator](const vision::GrayImage& image,
                                 const vision::CameraIntrinsics& intrinsics) {
      return estimator->Estimate(image, intrinsics);
    };
  }
  options.mission =
      !text.mission_path.empty()
          ? servo::LoadMission(text.mission_path)
          : std::vector<servo::Goal>{
                servo::ParseGoal("--goal", text.goal.empty() ? "0,0,0.5,0,1,0,0" : text.goal)};
  // At most about 115 days: a larger number would overflow the clock's microseconds.
  settings.timeout_s = ParseNumberInRange("timeout", text.timeout, 0.0, 1e7, "s");
  settings.lcm_url = text.lcm_url;
  settings.log_path = text.log_path;
  settings.report_path = text.report_path;
  settings.quiet = text.quiet;
  settings.display = text.display;
  return settings;
}

// Motions accepted since the updater's state began (a restored state's included); the estimate
// uses motion_count() of them (fewer after a detected change of eMc).
std::int64_t MotionsAccepted(const calib::OnlineHandEye& updater) {
  return updater.keyframes().counts().accepted;
}

// What the servo prints and records image by image: progress lines, the recalibration's
// motions and updates, the CSV log, the live display, and the stream events for --report.
class ServoProgress {
 public:
  ServoProgress(servo::ServoNode& node, const ServoCommandSettings& settings)
      : node_(node),
        options_(settings.node),
        quiet_(settings.quiet),
        servo_eMc_(node.servo().eMc()) {
    if (!settings.log_path.empty()) log_ = std::make_unique<ServoLog>(settings.log_path);
    if (settings.display) {
      if (LiveDisplay::Available()) {
        live_ = std::make_unique<LiveDisplay>();
      } else {
        std::cerr
            << "eyeloop servo: --display: no X display ($DISPLAY is not set); going on without\n";
      }
    }
  }

  void Add(const servo::ServoIteration& iteration) {
    if (log_) log_->Add(iteration, std::nullopt);
    PrintRecalibration(iteration);
    if (iteration.handeye_updated) servo_eMc_ = iteration.eMc_used;
    // The recalibration's initial motions come before the mission's goals (their goals are the
    // node's own: no desired corners for them).
    const bool excitation = iteration.excitation >= 0;
    const std::string goal_name =
        excitation ? "excitation motion " + std::to_string(iteration.excitation + 1) + "/2"
                   : "goal " + std::to_string(iteration.goal_index + 1);
    if (live_ && iteration.image) Show(iteration, excitation, goal_name);
    events_.Add(iteration, options_.robot_timeout_s);
    if (quiet_ || iteration.image_utime - last_print_utime_ < 500'000) return;
    last_print_utime_ = iteration.image_utime;
    if (excitation) {
      std::cout << goal_name << " (recalibration, before goal " << iteration.goal_index + 1
                << "): ";
    } else {
      std::cout << goal_name << "/" << options_.mission.size() << " '"
                << options_.mission[iteration.goal_index].name << "': ";
    }
    if (iteration.detected) {
      std::cout << std::fixed << std::setprecision(2) << 1e3 * iteration.step.translation_error_m
                << " mm, " << std::setprecision(3) << iteration.step.rotation_error_rad / kDegree
                << " deg" << (iteration.step.saturated ? " (saturated)" : "") << "\n";
    } else {
      std::cout << (iteration.reason.empty() ? "no detection" : iteration.reason) << "\n";
    }
  }

  const StreamEvents& events() const { return events_; }

 private:
  // Every accepted motion, but with --quiet only those that changed the servo's eMc.
  void PrintRecalibration(const servo::ServoIteration& iteration) const {
    if (iteration.handeye_changed) {
      // Always said, --quiet or not: the servo holds its eMc and moves on its own.
      std::cout << "recalibration: the camera's mount changed (";
      if (iteration.change) {
        std::cout << "change-point test: a knock of about " << std::fixed << std::setprecision(2)
                  << iteration.change->rotation_rad.norm() / kDegree << " deg, confirmed by "
                  << iteration.change->stations_after << " images on the new mount";
      } else {
        std::cout << "the window's test against its estimate";
      }
      std::cout << "): the updater restarts from the new stations; the servo holds its eMc "
                   "and makes the excitation motions again\n";
    }
    if (iteration.drift_changed) {
      const calib::WindowRefinement& refined = node_.updater()->window().refinement();
      if (node_.updater()->window().drifting()) {
        std::cout << "recalibration: the camera's mount drifts (" << DriftLine(refined)
                  << "): the updater models the drift and the servo follows it\n";
      } else {
        std::cout << "recalibration: the camera's mount no longer drifts: the updater takes it "
                     "as fixed again\n";
      }
    }
    if (!iteration.handeye_updated && !(iteration.motion_accepted && !quiet_)) return;
    const calib::OnlineEstimate& online = *iteration.online;
    std::cout << "recalibration: motion " << MotionsAccepted(*node_.updater()) << ", "
              << VerdictLine(online);
    if (iteration.handeye_updated) {
      const HandEyeDistance step = Distance(servo_eMc_, iteration.eMc_used);
      const HandEyeDistance left = Distance(iteration.eMc_used, online.eMc());
      std::cout << std::fixed << ": eMc update " << node_.counters().handeye_updates
                << ", moved since the previous one " << std::setprecision(2)
                << step.rotation_rad / kDegree << " deg " << std::setprecision(1)
                << 1e3 * step.translation_m << " mm, now " << std::setprecision(2)
                << left.rotation_rad / kDegree << " deg " << std::setprecision(1)
                << 1e3 * left.translation_m << " mm from the estimate\n";
    } else {
      std::cout << ": eMc unchanged\n";
    }
  }

  void Show(const servo::ServoIteration& iteration, bool excitation,
            const std::string& goal_name) {
    std::vector<Eigen::Vector2d> desired;
    for (const Eigen::Vector3d& o_p : iteration.model_points_o) {
      if (excitation) break;
      desired.push_back(vision::ProjectToPixel(options_.intrinsics,
                                               options_.mission[iteration.goal_index].cdMo * o_p));
    }
    live_->Show(
        *iteration.image, iteration.corners_px, desired,
        goal_name + ": " +
            (iteration.detected ? std::to_string(1e3 * iteration.step.translation_error_m) + " mm"
                                : iteration.reason));
  }

  const servo::ServoNode& node_;
  const servo::ServoNodeOptions& options_;
  const bool quiet_;
  Eigen::Isometry3d servo_eMc_;  // the servo's eMc after the last update
  std::unique_ptr<ServoLog> log_;
  std::unique_ptr<LiveDisplay> live_;
  std::int64_t last_print_utime_ = 0;
  StreamEvents events_;  // for --report: target losses and gaps in the image stream
};

void PrintStart(const servo::ServoNode& node, const ServoCommandSettings& settings,
                const Eigen::Isometry3d& initial_eMc, std::int64_t initial_motions) {
  const servo::ServoNodeOptions& options = settings.node;
  std::cout << "eyeloop servo: session " << node.session_id() << ", " << options.mission.size()
            << " goal(s), LCM '" << EffectiveLcmUrl(settings.lcm_url) << "'\n";
  const calib::OnlineHandEye* updater = node.updater();
  if (!updater) return;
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

void PrintEnd(servo::ServoNode& node) {
  const servo::ServoNodeCounters& counters = node.counters();
  std::cout << "eyeloop servo: " << counters.images << " images (" << counters.detected
            << " with the tag, " << counters.late << " late, " << counters.malformed
            << " refused), " << counters.commands << " commands, " << node.drops().total()
            << " messages dropped; "
            << (node.MissionComplete() ? "mission complete" : "mission not complete") << "\n";
  if (const calib::OnlineHandEye* updater = node.updater()) {
    std::cout << "eyeloop servo: recalibration: " << MotionsAccepted(*updater)
              << " motions accepted (" << counters.motions_accepted << " this run, "
              << updater->motion_count() << " in the estimate), " << counters.handeye_updates
              << " eMc updates, " << VerdictLine(updater->Solve()) << "; eMc "
              << PoseLine(node.servo().eMc()) << "\n";
  }
}

ServoReport GatherReport(servo::ServoNode& node, const ServoCommandSettings& settings,
                         servo::ServoNode::RunResult result, const StreamEvents& events,
                         const Eigen::Isometry3d& initial_eMc, std::int64_t initial_motions) {
  ServoReport report;
  report.result = result;
  report.mission_complete = node.MissionComplete();
  report.goal_count = static_cast<int>(settings.node.mission.size());
  report.goal_index = node.goal_index();
  report.session_id = node.session_id();
  report.robot_sessions = node.robot_sessions_followed();
  report.counters = node.counters();
  report.drops = node.drops();
  report.events = events;
  report.initial_eMc = initial_eMc;
  report.eMc = node.servo().eMc();
  report.camera_mismatch = node.camera_mismatch();
  report.robot_fault = node.robot_fault();
  report.camera_intrinsics = !node.camera_mismatch().empty()      ? "mismatch"
                             : node.camera_intrinsics_confirmed() ? "confirmed"
                                                                  : "not_stated";
  if (const calib::OnlineHandEye* updater = node.updater()) {
    RecalibrationReport& recalibration = report.recalibration.emplace();
    recalibration.state_path = settings.node.recalibration.state_path;
    recalibration.motions_at_start = initial_motions;
    recalibration.motions_accepted = MotionsAccepted(*updater);
    recalibration.motions_in_estimate = updater->motion_count();
    recalibration.changes_detected = updater->window().changes();
    recalibration.drifts_detected = updater->window().drifts();
    recalibration.verdict = updater->Solve();
  }
  return report;
}

}  // namespace

int RunServo(const Arguments& arguments) {
  ServoCommandText text;
  OptionParser parser(
      "servo --eMc FILE [--goal TX,TY,TZ,QW,QX,QY,QZ | --mission FILE] [options]",
      "The servoing node: subscribes camera images and robot state over LCM, detects the\n"
      "AprilTag, runs the task-function servo T_c = -lambda L^+ (s - s*) to each goal of the\n"
      "mission in turn, and publishes end-effector velocity commands and servo status\n"
      "(channels in messages/channels.h). A goal is the desired tag pose in the camera frame.\n"
      "With --recalibrate, eMc is estimated online from the servo's own motions (each applied\n"
      "update printed). A camera that states its intrinsics (eyeloop camera --intrinsics,\n"
      "simrobot) must agree with --intrinsics within 0.05 px over its images: otherwise the\n"
      "servo uses none of its images, commands zero and exits 2. Exits 0 once every goal is\n"
      "reached, or on SIGINT/SIGTERM (zero velocity commanded, the report's result\n"
      "\"stopped\").");
  AddServoCommandOptions(parser, &text);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;
  const ServoCommandSettings settings = MakeServoCommandSettings(text);
  if (settings.node.recalibration.enabled) CheckRecalibrationState(settings.node.recalibration);

  const std::unique_ptr<lcm::LCM> lcm = OpenLcm("servo", settings.lcm_url, std::cerr);
  if (!lcm) return kExitFailure;
  servo::ServoNode node(*lcm, settings.node);
  // The eMc the servo starts from: --eMc's, or a restored state's estimate.
  const Eigen::Isometry3d initial_eMc = node.servo().eMc();
  const std::int64_t initial_motions = node.updater() ? MotionsAccepted(*node.updater()) : 0;
  ServoProgress progress(node, settings);
  node.OnIteration([&](const servo::ServoIteration& iteration) { progress.Add(iteration); });
  DropLog drop_log("servo", std::cerr);
  node.OnDrop([&](const std::string& channel, const messages::Rejection& rejection) {
    drop_log.Add(channel, rejection);
  });
  if (!settings.quiet) PrintStart(node, settings, initial_eMc, initial_motions);

  // A signal is a normal stop: Run commands zero velocity, the report is written, exit 0. The
  // recalibration's state is saved after each accepted motion, so it is already on disk.
  const servo::ServoNode::RunResult result =
      node.Run(InstallStopSignalHandlers(), 0.2, settings.timeout_s);
  drop_log.Flush();
  PrintEnd(node);
  if (result == servo::ServoNode::RunResult::kLcmFailed) {
    std::cerr << "eyeloop servo: LCM failed: it cannot receive any more messages\n";
  }
  if (result == servo::ServoNode::RunResult::kTimedOut) {
    std::cerr << "eyeloop servo: timed out after " << settings.timeout_s << " s\n";
  }
  if (result == servo::ServoNode::RunResult::kNumericalFailure) {
    std::cerr << "eyeloop servo: gave up after " << settings.node.max_consecutive_failures
              << " numerical failures in a row (zero velocity commanded)\n";
  }
  if (result == servo::ServoNode::RunResult::kCameraMismatch) {
    std::cerr << "eyeloop servo: " << node.camera_mismatch()
              << "; give the servo the camera's own --intrinsics (zero velocity commanded)\n";
  }
  if (result == servo::ServoNode::RunResult::kRobotFault) {
    std::cerr << "eyeloop servo: the robot stopped its arm on a fault: " << node.robot_fault()
              << " (zero velocity commanded; restart the robot's node to go on)\n";
  }
  if (result == servo::ServoNode::RunResult::kStopped && !settings.quiet) {
    std::cout << "eyeloop servo: stopped by a signal"
              << (node.counters().commands > 0 ? "; zero velocity commanded" : "") << "\n";
  }
  if (!settings.report_path.empty()) {
    const ServoReport report =
        GatherReport(node, settings, result, progress.events(), initial_eMc, initial_motions);
    eyeloop::WriteFileAtomically(settings.report_path, JsonFileText(ServoReportToJson(report)));
  }
  if (result == servo::ServoNode::RunResult::kCameraMismatch) return kExitBadInput;
  return node.MissionComplete() || result == servo::ServoNode::RunResult::kStopped
             ? kExitOk
             : kExitFailure;
}

}  // namespace eyeloop::app
