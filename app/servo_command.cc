// eyeloop servo: the servoing executable, an LCM node (servo/servo_node.h).
#include "app/command.h"
#include "app/handeye_file.h"
#include "app/option_parser.h"
#include "app/servo_log.h"
#include "app/servo_options.h"
#include "app/stop_signal.h"
#include "calib/input_error.h"
#include "servo/mission.h"
#include "servo/servo_node.h"

#include <lcm/lcm-cpp.hpp>

#include <iomanip>
#include <iostream>
#include <memory>

namespace eyeloop::app {

int RunServo(const Arguments& arguments) {
  ServoOptionText text;
  std::string goal, mission_path, eMc_path, lcm_url, log_path, timeout = "0";
  bool quiet = false;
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
  parser.AddOption("timeout", "S", "give up after S wall seconds (exit 1); 0 never (default)",
                   &timeout);
  parser.AddFlag("quiet", "no progress lines", &quiet);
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
  node.OnIteration([&](const servo::ServoIteration& iteration) {
    if (log) log->Add(iteration, std::nullopt);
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
  return node.MissionComplete() ? kExitOk : kExitFailure;
}

}  // namespace eyeloop::app
