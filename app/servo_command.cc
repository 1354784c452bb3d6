// eyeloop servo: the servoing executable, an LCM node (servo/servo_node.h).
#include "app/command.h"
#include "app/handeye_file.h"
#include "app/live_display.h"
#include "app/option_parser.h"
#include "app/servo_log.h"
#include "app/servo_options.h"
#include "app/stop_signal.h"
#include "calib/input_error.h"
#include "calib/station_io.h"
#include "servo/mission.h"
#include "servo/servo_node.h"
#include "vision/camera_intrinsics.h"

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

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

}  // namespace

int RunServo(const Arguments& arguments) {
  ServoOptionText text;
  std::string goal, mission_path, eMc_path, lcm_url, log_path, report_path, timeout = "0";
  bool quiet = false, display = false;
  OptionParser parser(
      "servo --eMc FILE [--goal TX,TY,TZ,QW,QX,QY,QZ | --mission FILE] [options]",
      "The servoing node: subscribes camera images and robot state over LCM, detects the\n"
      "AprilTag, runs the task-function servo T_c = -lambda L^+ (s - s*) to each goal of the\n"
      "mission in turn, and publishes end-effector velocity commands and servo status\n"
      "(channels in messages/channels.h). A goal is the desired tag pose in the camera frame.\n"
      "Exits 0 once every goal is reached.");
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
                   "on exit, write the result, the counters, the target losses and the gaps in "
                   "the image stream (longer than the robot timeout, 0.5 s)",
                   &report_path);
  parser.AddOption("timeout", "S", "give up after S wall seconds (exit 1); 0 never (default)",
                   &timeout);
  parser.AddFlag("quiet", "no progress lines", &quiet);
  parser.AddFlag("display",
                 "show the images, the detected and the desired corners in an X window "
                 "(when $DISPLAY is set)",
                 &display);
  AddServoOptions(parser, &text);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;

  if (eMc_path.empty()) throw InputError("--eMc FILE is required (eyeloop calibrate's output)");
  if (!goal.empty() && !mission_path.empty()) {
    throw InputError("--goal and --mission: give one or the other");
  }
  servo::ServoNodeOptions options = MakeServoNodeOptions(text);
  options.eMc = LoadHandEye(eMc_path);
  options.mission = !mission_path.empty() ? servo::LoadMission(mission_path)
                                          : std::vector<servo::Goal>{servo::ParseGoal(
                                                "--goal", goal.empty() ? "0,0,0.5,0,1,0,0" : goal)};
  const double timeout_s = ParseNumber("timeout", timeout);
  if (!(timeout_s >= 0.0)) throw InputError("--timeout: must be >= 0");

  lcm::LCM lcm(lcm_url);
  if (!lcm.good()) {
    std::cerr << "eyeloop servo: cannot open LCM '" << lcm_url << "'\n";
    return kExitFailure;
  }
  servo::ServoNode node(lcm, options);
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
    if (live && iteration.image) {
      std::vector<Eigen::Vector2d> desired;
      for (const Eigen::Vector3d& o_p : iteration.model_points_o) {
        desired.push_back(vision::ProjectToPixel(options.intrinsics,
                                                 options.mission[iteration.goal_index].cdMo * o_p));
      }
      live->Show(
          *iteration.image, iteration.corners_px, desired,
          "goal " + std::to_string(iteration.goal_index + 1) + ": " +
              (iteration.detected ? std::to_string(1e3 * iteration.step.translation_error_m) + " mm"
                                  : iteration.reason));
    }
    events.Add(iteration, options.robot_timeout_s);
    if (quiet || iteration.image_utime - last_print_utime < 500'000) return;
    last_print_utime = iteration.image_utime;
    std::cout << "goal " << iteration.goal_index + 1 << "/" << options.mission.size() << " '"
              << options.mission[iteration.goal_index].name << "': ";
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
              << " goal(s), LCM '" << lcm_url << "'\n";
  }

  const servo::ServoNode::RunResult result = node.Run(InstallStopSignalHandlers(), 0.2, timeout_s);
  const servo::ServoNodeCounters& counters = node.counters();
  std::cout << "eyeloop servo: " << counters.images << " images (" << counters.detected
            << " with the tag, " << counters.late << " late, " << counters.malformed
            << " refused), " << counters.commands << " commands; "
            << (node.MissionComplete() ? "mission complete" : "mission not complete") << "\n";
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
    calib::WriteFileAtomically(report_path, report.dump(2) + "\n");
  }
  return node.MissionComplete() ? kExitOk : kExitFailure;
}

}  // namespace eyeloop::app
