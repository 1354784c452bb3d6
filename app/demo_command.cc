// eyeloop demo: the embedded main job. It makes its own data: first simulated stations, from
// which eyeloop's pipeline calibrates eMc (compared with the truth and the peers); then the
// simulated arm and camera and eyeloop's servo in one process on memq://, servoing through a
// mission with that eMc; a summary against the simulator's truth, a JSON result, a CSV log and
// a PNG plot.
#include "app/autocalibration_demo.h"
#include "app/bump_option.h"
#include "app/command.h"
#include "app/mission_demo.h"
#include "app/option_groups.h"
#include "app/option_parser.h"
#include "app/servo_options.h"
#include "app/station_demo.h"
#include "app/stop_signal.h"
#include "core/file_io.h"
#include "core/input_error.h"
#include "core/json_file.h"
#include "core/units.h"
#include "sim/sim_robot.h"
#include "sim/station_simulator.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>

namespace eyeloop::app {
namespace {

void MakeFolder(const std::string& folder) {
  if (::mkdir(folder.c_str(), 0777) != 0 && errno != EEXIST) {
    throw InputError(folder + ": cannot create the folder: " + std::strerror(errno));
  }
}

// Every option of the command, as typed.
struct DemoOptionText {
  std::string stations, outliers = "0.15", noise = "0.5,1.0", seed, json_path, csv_path,
                        output = "eyeloop-demo", latency = "0", initial_error = "5,20";
  std::string bump_camera, drift_camera, laps = "1", record;
  bool no_recalibration = false, autocalibrate = false, planar_scene = false,
       pure_rotations = false;
  ServoOptionText servo;
};

void AddDemoOptions(OptionParser& parser, DemoOptionText* text) {
  parser.AddOption("stations", "N",
                   "number of simulated stations (default 20; 12 with --autocalibrate)",
                   &text->stations);
  parser.AddFlag("autocalibrate", "the target-free autocalibration demo (see above)",
                 &text->autocalibrate);
  parser.AddFlag("planar-scene",
                 "--autocalibrate: the scene is one textured plane (the homography path)",
                 &text->planar_scene);
  parser.AddFlag("pure-rotations",
                 "--autocalibrate: the flange only rotates (lambda unobservable, RR-3507 4.2)",
                 &text->pure_rotations);
  parser.AddOption("outliers", "FRACTION",
                   "fraction of stations with a wrong target pose (default 0.15)",
                   &text->outliers);
  parser.AddOption("noise", "MM,MRAD",
                   "camera-pose noise of the stations: lateral translation sigma (mm; depth gets "
                   "3x) and rotation sigma (mrad) (default 0.5,1.0)",
                   &text->noise);
  AddSeedOption(parser, &text->seed, "the simulation");
  parser.AddOption("latency", "S", "command latency of the simulated robot, s (default 0)",
                   &text->latency);
  parser.AddOption("initial-eMc-error", "DEG,MM",
                   "the servo starts with the true eMc turned and shifted by this much (a camera "
                   "knocked after the calibration), to show the online recalibration; 0,0 starts "
                   "from step 1's estimate (default 5,20)",
                   &text->initial_error);
  parser.AddFlag("no-recalibration", "servo with the initial eMc, without the online updater",
                 &text->no_recalibration);
  parser.AddOption("bump-camera", "T_S,DEG[,MM]",
                   "knock the simulated camera on its mount T_S simulated seconds into the "
                   "mission: turned DEG degrees, moved MM mm (axis and direction drawn from "
                   "--seed; several bumps separated by ';', as eyeloop simrobot takes them)",
                   &text->bump_camera);
  parser.AddOption("drift-camera", "DEG_PER_MIN[,MM_PER_MIN]",
                   "the simulated camera creeps on its mount from the start: turning DEG_PER_MIN "
                   "degrees and moving MM_PER_MIN mm a minute (at most 300 and 600; axis and "
                   "direction drawn from --seed); the summary gives how closely the servo's eMc "
                   "followed it",
                   &text->drift_camera);
  parser.AddOption("laps", "N",
                   "run the mission's goals N times in a row (default 1; at most 100), for a "
                   "longer mission",
                   &text->laps);
  parser.AddOption("record", "FILE",
                   "record every LCM message of the mission in an LCM log (about 9 MB per "
                   "simulated second), for eyeloop calibrate --lcm-log FILE --sim-camera",
                   &text->record);
  parser.AddOption("output", "DIR", "folder of the result, log and plot (default eyeloop-demo)",
                   &text->output);
  parser.AddOption("json", "FILE", "also write the JSON result here", &text->json_path);
  parser.AddOption("csv", "FILE", "write the simulated stations as an interchange CSV",
                   &text->csv_path);
  AddServoOptions(parser, &text->servo);
}

// --autocalibrate: the options of the target-free demo (those of the other demo refused).
AutocalibrationDemoOptions MakeAutocalibrationDemoOptions(const DemoOptionText& text,
                                                          std::uint32_t seed) {
  AutocalibrationDemoOptions demo;
  demo.stations = static_cast<int>(ParseInteger("stations", text.stations, 3, 100,
                                               "with --autocalibrate (one rendered image each)"));
  demo.seed = seed;
  demo.planar_scene = text.planar_scene;
  demo.pure_rotations = text.pure_rotations;
  demo.output = text.output;
  demo.json_copy = text.json_path;
  const std::pair<bool, const char*> not_here[] = {
      {!text.csv_path.empty(), "csv"},
      {!text.record.empty(), "record"},
      {!text.bump_camera.empty(), "bump-camera"},
      {!text.drift_camera.empty(), "drift-camera"},
      {text.laps != "1", "laps"},
      {text.no_recalibration, "no-recalibration"},
      {text.outliers != "0.15", "outliers"},
      {text.noise != "0.5,1.0", "noise"},
      {text.latency != "0", "latency"},
      {text.initial_error != "5,20", "initial-eMc-error"}};
  for (const auto& [given, name] : not_here) {
    if (given) throw InputError(std::string("--") + name + " does not apply with --autocalibrate");
  }
  return demo;
}

// Step 1's simulated stations.
sim::StationSimulationOptions MakeStationSimulation(const DemoOptionText& text,
                                                    std::uint32_t seed) {
  sim::StationSimulationOptions simulation;
  simulation.station_count =
      static_cast<int>(ParseInteger("stations", text.stations, 3, 10000));
  simulation.outlier_fraction = ParseNumber("outliers", text.outliers);
  if (simulation.outlier_fraction < 0.0 || simulation.outlier_fraction > 0.5) {
    throw InputError("--outliers: a fraction in [0, 0.5]");
  }
  const std::vector<double> sigmas = ParseNumberList("noise", text.noise, 2);
  if (!(sigmas[0] >= 0.0 && sigmas[0] <= 1000.0) || !(sigmas[1] >= 0.0 && sigmas[1] <= 1000.0)) {
    throw InputError("--noise: both sigmas in [0, 1000] (mm, mrad), got '" + text.noise + "'");
  }
  simulation.camera_translation_noise_m = 1e-3 * sigmas[0];
  simulation.camera_rotation_noise_rad = 1e-3 * sigmas[1];
  simulation.seed = seed;
  return simulation;
}

// Step 2's servo and simulated robot; the servo's initial eMc is set once step 1 has run.
MissionDemoOptions MakeMissionDemoOptions(const DemoOptionText& text, std::uint32_t seed) {
  MissionDemoOptions mission =
      DemoMissionOptions(MakeServoNodeOptions(text.servo), !text.no_recalibration, seed);
  mission.robot.command_latency_s = ParseNumberInRange("latency", text.latency, 0.0, 1.0, "s");
  if (!text.bump_camera.empty()) {
    mission.robot.camera_bumps = ParseCameraBumps(text.bump_camera, seed);
  }
  if (!text.drift_camera.empty()) {
    const std::vector<double> rates =
        ParseNumberList("drift-camera", text.drift_camera,
                        text.drift_camera.find(',') == std::string::npos ? 1 : 2);
    if (!(rates[0] >= 0.0 && rates[0] <= 300.0) ||
        (rates.size() > 1 && !(rates[1] >= 0.0 && rates[1] <= 600.0))) {
      throw InputError("--drift-camera: at most 300 deg and 600 mm a minute, both >= 0, got '" +
                       text.drift_camera + "'");
    }
    mission.robot.camera_drift = sim::RandomCameraDrift(
        0.0, rates[0] * kDegree / 60.0, rates.size() > 1 ? 1e-3 * rates[1] / 60.0 : 0.0, seed);
  }
  const long laps = ParseInteger("laps", text.laps, 1, 100);
  const std::vector<servo::Goal> lap = mission.servo.mission;
  for (long k = 1; k < laps; ++k) {
    mission.servo.mission.insert(mission.servo.mission.end(), lap.begin(), lap.end());
  }
  mission.record_path = text.record;
  return mission;
}

// --initial-eMc-error as (degrees, millimetres), both >= 0.
std::pair<double, double> ParseInitialHandEyeError(const std::string& text) {
  const std::vector<double> errors = ParseNumberList("initial-eMc-error", text, 2);
  if (!(errors[0] >= 0.0) || !(errors[1] >= 0.0)) {
    throw InputError("--initial-eMc-error: both must be >= 0");
  }
  if (!(errors[0] <= 180.0) || !(errors[1] <= 1000.0)) {
    throw InputError("--initial-eMc-error: at most 180 degrees and 1000 mm");
  }
  return {errors[0], errors[1]};
}

// The summary table of step 2 against the simulator's truth; whether every goal was reached
// within the target.
bool PrintMissionSummary(std::ostream& out, const MissionDemoResult& servo_result,
                         bool recalibration) {
  out << "\nsummary (truth from the simulator; target 0.5 mm and 0.1 deg):\n"
      << "      " << std::left << std::setw(22) << "goal" << std::right << std::setw(9)
      << "time s" << std::setw(10) << "error mm" << std::setw(11) << "error deg"
      << std::setw(22) << "decay rate vs lambda\n";
  bool all_within = servo_result.mission_complete;
  for (const GoalOutcome& goal : servo_result.goals) {
    out << "      " << std::left << std::setw(22) << goal.name << std::right;
    if (!goal.reached) {
      out << "   not reached\n";
      all_within = false;
      continue;
    }
    out << std::fixed << std::setprecision(2) << std::setw(9) << goal.time_s
        << std::setprecision(3) << std::setw(10) << 1e3 * goal.true_translation_error_m
        << std::setw(11) << goal.true_rotation_error_rad / kDegree;
    if (goal.decay_rate_per_s > 0.0) {
      out << std::setw(12) << std::setprecision(3) << goal.decay_rate_per_s << " /s ("
          << std::setprecision(1) << 100.0 * goal.decay_rate_error << " %)";
    }
    out << "\n";
    all_within = all_within && goal.true_translation_error_m <= 5e-4 &&
                 goal.true_rotation_error_rad <= 0.1 * kDegree;
  }
  out << "      hand-eye: the servo started " << std::setprecision(2)
      << servo_result.initial_handeye_error.rotation_deg << " deg, " << std::setprecision(1)
      << 1e3 * servo_result.initial_handeye_error.translation_m << " mm off the truth; "
      << (recalibration
              ? "after " + std::to_string(servo_result.motions_accepted) +
                    " keyframe motions and " + std::to_string(servo_result.handeye_updates) +
                    " updates it uses an eMc "
              : "without recalibration it still uses an eMc ")
      << std::setprecision(3) << servo_result.final_handeye_error.rotation_deg << " deg, "
      << std::setprecision(2) << 1e3 * servo_result.final_handeye_error.translation_m
      << " mm off\n";
  if (recalibration) {
    out << "      the updater's own estimate ("
        << (servo_result.online_refined
                ? "maximum likelihood over its window of " +
                      std::to_string(servo_result.window_stations) + " stations, " +
                      std::to_string(servo_result.window_stations_current_mount) +
                      " of the current mount"
                : std::string("linear"))
        << (servo_result.online_usable ? ", usable" : ", not usable") << ") is "
        << std::setprecision(3) << servo_result.online_error.rotation_deg << " deg, "
        << std::setprecision(2) << 1e3 * servo_result.online_error.translation_m
        << " mm off (one sigma " << std::setprecision(3) << servo_result.online_sigma.rotation_deg
        << " deg, " << std::setprecision(2) << 1e3 * servo_result.online_sigma.translation_m
        << " mm)\n";
  }
  if (servo_result.has_batch) {
    out << "      batch maximum likelihood on all " << servo_result.current_mount_stations
        << " stations of the current mount"
        << (servo_result.drifted ? " (with the drift model)" : "") << ": " << std::setprecision(3)
        << servo_result.batch_error.rotation_deg << " deg, " << std::setprecision(2)
        << 1e3 * servo_result.batch_error.translation_m << " mm off\n";
  }
  if (servo_result.drifted) {
    out << "      the camera crept " << std::setprecision(3) << servo_result.drift.rotation_deg
        << " deg, " << std::setprecision(2) << 1e3 * servo_result.drift.translation_m
        << " mm on its mount over the mission; ";
    if (servo_result.goals.empty() || !servo_result.goals.front().reached) {
      out << "the first goal was never reached, so how closely the servo followed it is not "
             "measured\n";
    } else {
      out << "from the first goal on, the servo's eMc was at most " << std::setprecision(3)
          << servo_result.tracking_error_max.rotation_deg << " deg, " << std::setprecision(2)
          << 1e3 * servo_result.tracking_error_max.translation_m
          << " mm off the mount of the moment\n";
    }
  }
  if (servo_result.drifted || servo_result.drifts_detected > 0) {
    out << "      the updater found the mount drifting " << servo_result.drifts_detected
        << (servo_result.drifts_detected == 1 ? " time" : " times");
    if (servo_result.drifting_at_end) {
      out << "; at the end it models a drift of " << std::setprecision(2)
          << servo_result.drift_rotation_deg_per_min << " deg/min, "
          << servo_result.drift_translation_mm_per_min << " mm/min\n";
    } else {
      out << "; at the end it takes the mount as fixed\n";
    }
  }
  if (!servo_result.knocks.empty() || !servo_result.changes.empty()) {
    long false_alarms = 0;
    for (const ChangeReport& change : servo_result.changes) false_alarms += change.latency_s < 0.0;
    out << "      " << servo_result.knocks.size() << " knocks, " << servo_result.changes.size()
        << " changes found, " << false_alarms << " false alarms\n";
  }
  out << "      " << servo_result.images << " images, " << servo_result.commands << " commands ("
      << servo_result.commands_refused << " refused by the robot), loop " << std::setprecision(2)
      << servo_result.processing_median_ms << " ms median, " << servo_result.processing_p99_ms
      << " ms p99; " << servo_result.wall_s << " s wall\n";
  return all_within;
}

}  // namespace

int RunDemo(const Arguments& arguments) {
  DemoOptionText text;
  OptionParser parser(
      "demo [options]",
      "The embedded demo, all simulated, nothing to download:\n"
      " 1. an arm with an eye-in-hand camera looks at a target from several stations\n"
      "    (camera-pose noise, some wrong detections); eyeloop calibrates eMc and compares it\n"
      "    and OpenCV's and ViSP's methods with the truth;\n"
      " 2. a simulated Viper 850 with a camera rendering an AprilTag, and eyeloop's servo, in one\n"
      "    process on LCM's memq:// in lockstep simulated time, servo through a mission of\n"
      "    goals, recalibrating eMc online from the servo's own motions (by default starting\n"
      "    from a wrong eMc, --initial-eMc-error); the summary compares each goal and the final\n"
      "    eMc with the simulator's truth and the error decay with the ideal exponential.\n"
      "Writes OUTPUT/result.json, OUTPUT/servo_log.csv and OUTPUT/servo_plot.png.\n"
      "With --autocalibrate, instead: calibration without a target. The arm takes the camera\n"
      "round an unknown scene of textured planes, an image is rendered at each station, and\n"
      "`eyeloop autocalibrate`'s pipeline finds eMc and the scale lambda from the images and\n"
      "the robot poses alone; compared with the truth. Writes OUTPUT/autocalibration/ (the\n"
      "images and robot_poses.csv, to rerun it with eyeloop autocalibrate),\n"
      "OUTPUT/autocalibration.json and OUTPUT/scene.ply.");
  AddDemoOptions(parser, &text);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;
  if (text.stations.empty()) text.stations = text.autocalibrate ? "12" : "20";
  const std::uint32_t seed = ParseSeed(text.seed);
  if (text.autocalibrate) {
    return RunAutocalibrationDemo(MakeAutocalibrationDemoOptions(text, seed), std::cout);
  }
  if (text.planar_scene || text.pure_rotations) {
    throw InputError(std::string("--") + (text.planar_scene ? "planar-scene" : "pure-rotations") +
                     " applies only with --autocalibrate");
  }

  const sim::StationSimulationOptions simulation = MakeStationSimulation(text, seed);
  MissionDemoOptions mission = MakeMissionDemoOptions(text, seed);
  const auto [initial_error_deg, initial_error_mm] = ParseInitialHandEyeError(text.initial_error);
  MakeFolder(text.output);
  mission.log_path = text.output + "/servo_log.csv";
  mission.plot_path = text.output + "/servo_plot.png";

  // SIGINT or SIGTERM is a normal stop: the result so far is written, exit 0.
  const std::atomic<bool>& stop = InstallStopSignalHandlers();
  mission.stop = &stop;
  const auto write_result = [&](const nlohmann::ordered_json& json) {
    const std::string result_text = JsonFileText(json);
    eyeloop::WriteFileAtomically(text.output + "/result.json", result_text);
    if (!text.json_path.empty()) eyeloop::WriteFileAtomically(text.json_path, result_text);
  };
  const StationDemoResult stations_result =
      RunStationDemo(simulation, text.csv_path, "[1/2]", std::cout);
  if (stop) {
    write_result({{"result", "stopped"}, {"calibration", stations_result.json}});
    std::cout << "result: stopped by a signal before the servo; wrote " << text.output
              << "/result.json\n";
    return kExitOk;
  }
  if (!stations_result.estimate.IsTranslationUsable()) {
    std::cout << "result: the stations did not determine eMc; no servo\n";
    return kExitUndetermined;
  }
  mission.servo.eMc =
      initial_error_deg != 0.0 || initial_error_mm != 0.0
          ? DisplacedHandEye(mission.robot.eMc, initial_error_deg, initial_error_mm, seed)
          : stations_result.estimate.eMc;
  const MissionDemoResult servo_result = RunMissionDemo(mission, "[2/2]", std::cout);
  const bool all_within =
      PrintMissionSummary(std::cout, servo_result, mission.servo.recalibration.enabled);

  nlohmann::ordered_json json;
  json["result"] = servo_result.stopped ? "stopped" : "finished";
  json["calibration"] = stations_result.json;
  json["servo"] = servo_result.json;
  json["all_goals_within_target"] = all_within;
  json["handeye_within_target"] = servo_result.handeye_within_target;
  write_result(json);
  const bool plotted = std::filesystem::exists(mission.plot_path);  // needs gnuplot
  std::cout << "wrote " << text.output << "/result.json, " << mission.log_path
            << (plotted ? ", " + mission.plot_path : std::string())
            << (text.json_path.empty() ? "" : ", " + text.json_path) << "\n";
  if (servo_result.stopped) {
    std::cout << "result: stopped by a signal\n";
    return kExitOk;
  }
  std::cout << "result: "
            << (all_within ? "every goal reached within 0.5 mm and 0.1 deg"
                           : "NOT every goal reached within 0.5 mm and 0.1 deg")
            << "\n";
  // Reaching the goals is not enough while recalibrating: the eMc the servo ends with must be
  // the current mount's.
  const bool handeye_ok =
      !mission.servo.recalibration.enabled || servo_result.handeye_within_target;
  if (!handeye_ok) {
    std::cout << "result: the servo's final eMc is NOT within 0.1 deg and 1 mm of the current "
                 "mount\n";
  }
  return all_within && handeye_ok ? kExitOk : kExitFailure;
}

}  // namespace eyeloop::app
