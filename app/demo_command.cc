// eyeloop demo: the embedded main job. It makes its own data: first simulated stations, from
// which eyeloop's pipeline calibrates eMc (compared with the truth and the peers); then the
// simulated arm and camera and eyeloop's servo in one process on memq://, servoing through a
// mission with that eMc; a summary against the simulator's truth, a JSON result, a CSV log and
// a PNG plot.
#include "app/autocalibration_demo.h"
#include "app/bump_option.h"
#include "app/command.h"
#include "app/mission_demo.h"
#include "app/option_parser.h"
#include "app/servo_options.h"
#include "app/station_demo.h"
#include "core/file_io.h"
#include "core/input_error.h"
#include "sim/station_simulator.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <random>

namespace eyeloop::app {
namespace {

constexpr double kDegree = M_PI / 180.0;

void MakeFolder(const std::string& folder) {
  if (::mkdir(folder.c_str(), 0777) != 0 && errno != EEXIST) {
    throw InputError(folder + ": cannot create the folder: " + std::strerror(errno));
  }
}

}  // namespace

int RunDemo(const Arguments& arguments) {
  std::string stations, outliers = "0.15", noise = "0.5,1.0", seed = "1", json_path, csv_path,
                        output = "eyeloop-demo", latency = "0", initial_error = "5,20";
  std::string bump_camera, record;
  bool no_recalibration = false, autocalibrate = false, planar_scene = false,
       pure_rotations = false;
  ServoOptionText servo_text;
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
  parser.AddOption("stations", "N",
                   "number of simulated stations (default 20; 12 with --autocalibrate)", &stations);
  parser.AddFlag("autocalibrate", "the target-free autocalibration demo (see above)",
                 &autocalibrate);
  parser.AddFlag("planar-scene",
                 "--autocalibrate: the scene is one textured plane (the homography path)",
                 &planar_scene);
  parser.AddFlag("pure-rotations",
                 "--autocalibrate: the flange only rotates (lambda unobservable, seed 4.2)",
                 &pure_rotations);
  parser.AddOption("outliers", "FRACTION",
                   "fraction of stations with a wrong target pose (default 0.15)", &outliers);
  parser.AddOption("noise", "MM,MRAD",
                   "camera-pose noise of the stations: lateral translation sigma (mm; depth gets "
                   "3x) and rotation sigma (mrad) (default 0.5,1.0)",
                   &noise);
  parser.AddOption("seed", "S", "seed of the simulation (default 1)", &seed);
  parser.AddOption("latency", "S", "command latency of the simulated robot, s (default 0)",
                   &latency);
  parser.AddOption("initial-eMc-error", "DEG,MM",
                   "the servo starts with the true eMc turned and shifted by this much (a camera "
                   "knocked after the calibration), to show the online recalibration; 0,0 starts "
                   "from step 1's estimate (default 5,20)",
                   &initial_error);
  parser.AddFlag("no-recalibration", "servo with the initial eMc, without the online updater",
                 &no_recalibration);
  parser.AddOption("bump-camera", "T_S,DEG[,MM]",
                   "knock the simulated camera on its mount T_S simulated seconds into the "
                   "mission: turned DEG degrees, moved MM mm (axis and direction drawn from "
                   "--seed; several bumps separated by ';', as eyeloop simrobot takes them)",
                   &bump_camera);
  parser.AddOption("record", "FILE",
                   "record every LCM message of the mission in an LCM log (about 9 MB per "
                   "simulated second), for eyeloop calibrate --lcm-log FILE --sim-camera",
                   &record);
  parser.AddOption("output", "DIR", "folder of the result, log and plot (default eyeloop-demo)",
                   &output);
  parser.AddOption("json", "FILE", "also write the JSON result here", &json_path);
  parser.AddOption("csv", "FILE", "write the simulated stations as an interchange CSV", &csv_path);
  AddServoOptions(parser, &servo_text);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;
  if (stations.empty()) stations = autocalibrate ? "12" : "20";
  const long seed_value = ParseCount("seed", seed);
  if (seed_value > 0xffffffffL) throw InputError("--seed: at most 4294967295");
  if (autocalibrate) {
    AutocalibrationDemoOptions demo;
    demo.stations = static_cast<int>(ParseCount("stations", stations));
    if (demo.stations < 3) throw InputError("--stations: at least 3");
    demo.seed = static_cast<std::uint32_t>(seed_value);
    demo.planar_scene = planar_scene;
    demo.pure_rotations = pure_rotations;
    demo.output = output;
    demo.json_copy = json_path;
    const std::pair<bool, const char*> not_here[] = {
        {!csv_path.empty(), "csv"},
        {!record.empty(), "record"},
        {!bump_camera.empty(), "bump-camera"},
        {no_recalibration, "no-recalibration"},
        {outliers != "0.15", "outliers"},
        {noise != "0.5,1.0", "noise"},
        {latency != "0", "latency"},
        {initial_error != "5,20", "initial-eMc-error"}};
    for (const auto& [given, name] : not_here) {
      if (given)
        throw InputError(std::string("--") + name + " does not apply with --autocalibrate");
    }
    return RunAutocalibrationDemo(demo, std::cout);
  }
  if (planar_scene || pure_rotations) {
    throw InputError(std::string("--") + (planar_scene ? "planar-scene" : "pure-rotations") +
                     " applies only with --autocalibrate");
  }

  sim::StationSimulationOptions simulation;
  simulation.station_count = static_cast<int>(ParseCount("stations", stations));
  if (simulation.station_count < 3) throw InputError("--stations: at least 3");
  simulation.outlier_fraction = ParseNumber("outliers", outliers);
  if (simulation.outlier_fraction < 0.0 || simulation.outlier_fraction > 0.5) {
    throw InputError("--outliers: a fraction in [0, 0.5]");
  }
  const std::vector<double> sigmas = ParseNumberList("noise", noise, 2);
  simulation.camera_translation_noise_m = 1e-3 * sigmas[0];
  simulation.camera_rotation_noise_rad = 1e-3 * sigmas[1];
  simulation.seed = static_cast<std::uint32_t>(seed_value);

  MissionDemoOptions mission;
  mission.servo = MakeServoNodeOptions(servo_text);
  mission.servo.mission = DefaultDemoMission();
  mission.servo.recalibration.enabled = !no_recalibration;
  // The linear updater's one-sigma bounds are conservative (about 3x the errors measured in
  // this demo): estimates within 1.7 deg and 15 mm are taken, in bounded steps.
  mission.servo.recalibration.updater.max_rotation_sigma_rad = 0.03;
  mission.servo.recalibration.updater.max_translation_sigma_m = 0.015;
  const std::vector<double> initial_errors = ParseNumberList("initial-eMc-error", initial_error, 2);
  if (!(initial_errors[0] >= 0.0) || !(initial_errors[1] >= 0.0)) {
    throw InputError("--initial-eMc-error: both must be >= 0");
  }
  mission.robot.eMc = sim::DefaultHandEye(simulation.seed);
  mission.robot.seed = simulation.seed;
  mission.robot.camera.seed = simulation.seed;
  mission.robot.command_latency_s = ParseNumber("latency", latency);
  if (!bump_camera.empty())
    mission.robot.camera_bumps = ParseCameraBumps(bump_camera, simulation.seed);
  mission.record_path = record;
  if (!(mission.robot.command_latency_s >= 0.0)) throw InputError("--latency: must be >= 0");
  MakeFolder(output);
  mission.log_path = output + "/servo_log.csv";
  mission.plot_path = output + "/servo_plot.png";

  const StationDemoResult stations_result =
      RunStationDemo(simulation, csv_path, "[1/2]", std::cout);
  if (!stations_result.estimate.IsTranslationUsable()) {
    std::cout << "result: the stations did not determine eMc; no servo\n";
    return kExitUndetermined;
  }
  mission.servo.eMc = stations_result.estimate.eMc;
  if (initial_errors[0] != 0.0 || initial_errors[1] != 0.0) {
    // A seeded direction for the error, the same for a given --seed.
    std::mt19937 rng(simulation.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    const Eigen::Vector3d axis =
        Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3d shift =
        Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    mission.servo.eMc = mission.robot.eMc;
    mission.servo.eMc.linear() =
        mission.robot.eMc.linear() * Eigen::AngleAxisd(initial_errors[0] * kDegree, axis);
    mission.servo.eMc.translation() += 1e-3 * initial_errors[1] * shift;
  }
  const MissionDemoResult servo_result = RunMissionDemo(mission, "[2/2]", std::cout);

  std::cout << "\nsummary (truth from the simulator; target 0.5 mm and 0.1 deg):\n"
            << "      " << std::left << std::setw(22) << "goal" << std::right << std::setw(9)
            << "time s" << std::setw(10) << "error mm" << std::setw(11) << "error deg"
            << std::setw(22) << "decay rate vs lambda\n";
  bool all_within = servo_result.mission_complete;
  for (const GoalOutcome& goal : servo_result.goals) {
    std::cout << "      " << std::left << std::setw(22) << goal.name << std::right;
    if (!goal.reached) {
      std::cout << "   not reached\n";
      all_within = false;
      continue;
    }
    std::cout << std::fixed << std::setprecision(2) << std::setw(9) << goal.time_s
              << std::setprecision(3) << std::setw(10) << 1e3 * goal.true_translation_error_m
              << std::setw(11) << goal.true_rotation_error_rad / kDegree;
    if (goal.decay_rate_per_s > 0.0) {
      std::cout << std::setw(12) << std::setprecision(3) << goal.decay_rate_per_s << " /s ("
                << std::setprecision(1) << 100.0 * goal.decay_rate_error << " %)";
    }
    std::cout << "\n";
    all_within = all_within && goal.true_translation_error_m <= 5e-4 &&
                 goal.true_rotation_error_rad <= 0.1 * kDegree;
  }
  std::cout << "      hand-eye: the servo started " << std::setprecision(2)
            << servo_result.initial_handeye_error.rotation_deg << " deg, " << std::setprecision(1)
            << 1e3 * servo_result.initial_handeye_error.translation_m << " mm off the truth; "
            << (mission.servo.recalibration.enabled
                    ? "after " + std::to_string(servo_result.motions_accepted) +
                          " keyframe motions and " + std::to_string(servo_result.handeye_updates) +
                          " updates it uses an eMc "
                    : "without recalibration it still uses an eMc ")
            << std::setprecision(3) << servo_result.final_handeye_error.rotation_deg << " deg, "
            << std::setprecision(2) << 1e3 * servo_result.final_handeye_error.translation_m
            << " mm off\n";
  if (servo_result.has_estimates) {
    std::cout << "      the updater's own estimate ("
              << (servo_result.online_refined
                      ? "maximum likelihood over its window of " +
                            std::to_string(servo_result.window_stations) + " stations"
                      : std::string("linear"))
              << ") is " << std::setprecision(3) << servo_result.online_error.rotation_deg
              << " deg, " << std::setprecision(2) << 1e3 * servo_result.online_error.translation_m
              << " mm off; batch maximum likelihood on all " << servo_result.keyframe_stations
              << " keyframe stations: " << std::setprecision(3)
              << servo_result.batch_error.rotation_deg << " deg, " << std::setprecision(2)
              << 1e3 * servo_result.batch_error.translation_m << " mm\n";
  }
  std::cout << "      " << servo_result.images << " images, " << servo_result.commands
            << " commands (" << servo_result.commands_refused << " refused by the robot), loop "
            << std::setprecision(2) << servo_result.processing_median_ms << " ms median, "
            << servo_result.processing_p99_ms << " ms p99; " << servo_result.wall_s << " s wall\n";

  nlohmann::ordered_json json;
  json["calibration"] = stations_result.json;
  json["servo"] = servo_result.json;
  json["all_goals_within_target"] = all_within;
  const std::string text = json.dump(2) + "\n";
  eyeloop::WriteFileAtomically(output + "/result.json", text);
  if (!json_path.empty()) eyeloop::WriteFileAtomically(json_path, text);
  const bool plotted = std::filesystem::exists(mission.plot_path);  // needs gnuplot
  std::cout << "wrote " << output << "/result.json, " << mission.log_path
            << (plotted ? ", " + mission.plot_path : std::string())
            << (json_path.empty() ? "" : ", " + json_path) << "\n";
  std::cout << "result: "
            << (all_within ? "every goal reached within 0.5 mm and 0.1 deg"
                           : "NOT every goal reached within 0.5 mm and 0.1 deg")
            << "\n";
  return all_within ? kExitOk : kExitFailure;
}

}  // namespace eyeloop::app
