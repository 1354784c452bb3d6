// eyeloop simrobot: the simulated arm and camera as an LCM node (sim/sim_robot_node.h).
#include "app/bump_option.h"
#include "app/command.h"
#include "app/drop_log.h"
#include "app/estimate_json.h"
#include "app/handeye_file.h"
#include "app/intrinsics_option.h"
#include "app/lcm_connection.h"
#include "app/option_groups.h"
#include "app/option_parser.h"
#include "app/stop_signal.h"
#include "app/target_option.h"
#include "core/file_io.h"
#include "core/input_error.h"
#include "core/json_file.h"
#include "core/pose.h"
#include "core/pose_json.h"
#include "core/text.h"
#include "messages/session_lock.h"
#include "robot/visp_arm.h"
#include "sim/sim_robot_node.h"
#include "vision/camera_intrinsics.h"

#include <visp3/core/vpException.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace eyeloop::app {
namespace {

// The longest --duration (and --occlude time), seconds: about 115 days, beyond any run; a
// larger number would overflow the clock's microseconds.
constexpr double kMaxDurationS = 1e7;

struct ResumedScene {
  sim::Vector6d joints;
  Eigen::Isometry3d fMo;
  std::optional<Eigen::Isometry3d> eMc;  ///< the camera's mount then (a knock stays knocked)
};

// The arm's joints, the tag's pose and the camera's mount from a --report file of an earlier run.
ResumedScene LoadResumedScene(const std::string& path) {
  const nlohmann::json report = ReadJsonFile(path);
  const auto numbers = [&](const nlohmann::json& value, size_t count, const std::string& what) {
    if (!value.is_array() || value.size() != count) {
      throw InputError(path + ": " + what + " must be " + std::to_string(count) + " numbers");
    }
    std::vector<double> out;
    for (const nlohmann::json& number : value) {
      if (!number.is_number()) {
        throw InputError(path + ": " + what + " must be " + std::to_string(count) + " numbers");
      }
      out.push_back(number.get<double>());
    }
    return out;
  };
  if (!report.is_object() || !report.contains("true_joints") || !report.contains("fMo") ||
      !report["fMo"].is_object()) {
    throw InputError(path + ": no true_joints and fMo (expected a simrobot --report file)");
  }
  ResumedScene scene;
  const std::vector<double> q = numbers(report["true_joints"], 6, "true_joints");
  for (int i = 0; i < 6; ++i) scene.joints(i) = q[static_cast<size_t>(i)];
  const auto pose = [&](const nlohmann::json& value, const std::string& name) {
    if (!value.is_object()) throw InputError(path + ": " + name + " must be an object");
    const std::vector<double> t =
        numbers(value.value("translation", nlohmann::json()), 3, name + " translation");
    const std::vector<double> wxyz =
        numbers(value.value("quaternion_wxyz", nlohmann::json()), 4, name + " quaternion_wxyz");
    try {
      return eyeloop::PoseFromTranslationQuaternion(
          Eigen::Vector3d(t[0], t[1], t[2]), Eigen::Vector4d(wxyz[0], wxyz[1], wxyz[2], wxyz[3]));
    } catch (const InputError& error) {
      throw InputError(path + ": " + name + ": " + error.what());
    }
  };
  scene.fMo = pose(report["fMo"], "fMo");
  if (report.contains("true_eMc")) scene.eMc = pose(report["true_eMc"], "true_eMc");
  return scene;
}

// Every option of the command, as typed.
struct SimRobotOptionText {
  std::string lcm_url, mode = "real-time", latency = "0", encoder_noise = "1e-5", image_noise = "2",
                       seed, duration = "0", joints, true_eMc, intrinsics, camera_name, tag_size,
                       tag_id, target_file, report_path, samples = "16", drop_frames = "0", occlude,
                       fMo, resume, bump_camera, camera_time_offset = "0", driver, arm_fault;
  bool no_images = false;
};

// The options of simrobot or, `driven`, of robot: the same but the simulated arm's own (its
// clock, joints and resumed scene), and --driver.
void AddSimRobotOptions(OptionParser& parser, SimRobotOptionText* text, bool driven) {
  AddLcmUrlOption(parser, &text->lcm_url);
  if (driven) {
    std::string names;
    for (const robot::DriverInfo& driver : robot::Drivers()) {
      names += "\n        " + driver.name + ": " + driver.description;
    }
    parser.AddOption("driver", "NAME", "the robot (required):" + names, &text->driver);
  } else {
    parser.AddOption("mode", "real-time|lockstep", "clock of the simulation (default real-time)",
                     &text->mode);
  }
  parser.AddOption("latency", "S", "command latency, s (default 0)", &text->latency);
  parser.AddOption("encoder-noise", "RAD",
                   driven ? "noise added to the driver's joints, sigma, rad (default 0)"
                          : "joint encoder noise sigma, rad (default 1e-5)",
                   &text->encoder_noise);
  parser.AddOption("image-noise", "GREY", "image noise sigma, grey levels (default 2)",
                   &text->image_noise);
  parser.AddOption("samples", "N", "rays per pixel when rendering, 1..256 (default 16)",
                   &text->samples);
  AddSeedOption(parser, &text->seed, "the noise");
  parser.AddOption("joints", "Q1,...,Q6",
                   driven ? "a simulated driver's start joints, rad (m for the Afma6's first "
                            "three; visp-camera-sim: its pose\n      TX,TY,TZ,TUX,TUY,TUZ, m and "
                            "rad; default each driver's own start)"
                          : "initial joint positions, rad (default: the home pose, camera 0.5 m "
                            "from the tag)",
                   &text->joints);
  parser.AddOption("fMo", "TX,TY,TZ,QW,QX,QY,QZ",
                   "the tag's pose in the robot base frame (m, quaternion w,x,y,z; default: "
                   "where the camera at the initial joints sees it as at home, 0.5 m ahead)",
                   &text->fMo);
  parser.AddOption("resume", "REPORT.json",
                   std::string("start where a previous run's --report left the arm, the tag and "
                               "the camera on its mount (its true_joints, fMo and true_eMc), as a "
                               "restarted robot controller would; --joints, --fMo and --true-eMc "
                               "override it") +
                       (driven ? " (a simulated driver moves to those joints first)" : ""),
                   &text->resume);
  parser.AddOption("true-eMc", "FILE",
                   "the camera's true pose on the flange (JSON or ViSP YAML, as eyeloop "
                   "calibrate writes; default the simulator's own)",
                   &text->true_eMc);
  AddIntrinsicsOption(parser, &text->intrinsics, "",
                      "640x480, px = py = 600, principal point (320, 240), no distortion; the "
                      "images are\n      rendered through the file's lens");
  AddCameraNameOption(parser, &text->camera_name);
  AddTagSizeOption(parser, &text->tag_size);
  AddTagIdOption(parser, &text->tag_id);
  parser.AddOption("target-file", "FILE",
                   "render the target this JSON file describes (a board, a grid or bundle of "
                   "tags: eyeloop poses'\n      --target-file, docs/reference/targets.md) instead "
                   "of the tag of --tag-size and --tag-id, its\n      page centred and upright "
                   "where the tag would be (unless --fMo)",
                   &text->target_file);
  parser.AddOption("drop-frames", "FRACTION",
                   "fault: do not publish this fraction of the images, [0, 1), the slots picked "
                   "by --seed",
                   &text->drop_frames);
  parser.AddOption("occlude", "START_S,DURATION_S",
                   "fault: images without the tag (background only) for DURATION_S from START_S "
                   "after the robot's clock starts (default: never)",
                   &text->occlude);
  parser.AddOption("bump-camera", "T_S,DEG[,MM]",
                   "fault: the camera knocked on its mount T_S s after the robot's clock starts: "
                   "turned by DEG degrees about its optical centre, about an axis drawn from "
                   "--seed (uniform in the flange frame), and its centre moved by MM mm (default "
                   "0) along another direction so drawn; or T_S,RX,RY,RZ,TX,TY,TZ: the turn a "
                   "rotation vector (axis * angle, degrees) and the move (mm), both in the "
                   "flange frame. From then on the images are rendered from the new eMc (the "
                   "report's true_eMc); the arm and the controller are not told. Several bumps: "
                   "separate them with ';' (quote the argument), in time order",
                   &text->bump_camera);
  parser.AddOption("arm-fault", "T_S",
                   "fault: the arm stops on its own T_S s after the robot's clock starts, as an "
                   "emergency stop would; its states say so (robot_state_t's fault), every "
                   "command is refused, and the node exits 1 a second later",
                   &text->arm_fault);
  parser.AddOption("camera-time-offset", "S",
                   "fault: the camera's clock runs S s (in [-1, 1], may be negative) off the "
                   "robot's: images are stamped with their capture time plus S; states, the "
                   "watchdog and the command gate keep the robot's clock, so commands stamped "
                   "from the images more than 0.1 s behind it are refused as stale",
                   &text->camera_time_offset);
  parser.AddFlag("no-images",
                 "the arm only: no images and no camera_info, another node being the camera "
                 "(eyeloop camera); real time only",
                 &text->no_images);
  parser.AddOption("duration", "S", "stop after S wall seconds; 0 runs until SIGINT (default)",
                   &text->duration);
  parser.AddOption("report", "FILE.json",
                   "on exit, write the truth (initial and final joints, fMe, cMo, eMc, fMo), the "
                   "command, watchdog and image counters and the times (robot clock, us) of the "
                   "last command received, watchdog stop and motion",
                   &text->report_path);
}

// The options checked and converted.
struct SimRobotSettings {
  sim::SimRobotOptions robot;
  std::string lcm_url;
  bool lockstep = false;
  double duration_s = 0.0;  ///< 0: until a signal
  std::string report_path;
};

SimRobotSettings MakeSimRobotSettings(const SimRobotOptionText& text) {
  if (text.mode != "real-time" && text.mode != "lockstep") {
    throw InputError("--mode: 'real-time' or 'lockstep', not '" + text.mode + "'");
  }
  SimRobotSettings settings;
  settings.lcm_url = text.lcm_url;
  settings.lockstep = text.mode == "lockstep";
  settings.report_path = text.report_path;
  sim::SimRobotOptions& options = settings.robot;
  if (text.no_images && settings.lockstep) {
    throw InputError("--no-images: real time only (lockstep steps the arm image by image)");
  }
  options.publish_images = !text.no_images;
  if (!text.driver.empty()) robot::RequireDriver(text.driver);
  options.command_latency_s = ParseNumberInRange("latency", text.latency, 0.0, 1.0, "s");
  options.encoder_noise_rad =
      ParseNumberInRange("encoder-noise", text.encoder_noise, 0.0, 0.1, "rad");
  options.camera.noise_grey_levels =
      ParseNumberInRange("image-noise", text.image_noise, 0.0, 255.0, "grey levels");
  options.camera.samples_per_pixel =
      static_cast<int>(ParseInteger("samples", text.samples, 1, 256));
  options.seed = ParseSeed(text.seed);
  options.camera.seed = options.seed;
  if (!text.resume.empty()) {
    const ResumedScene scene = LoadResumedScene(text.resume);
    options.initial_joints = scene.joints;
    options.fMo = scene.fMo;
    if (scene.eMc) options.eMc = *scene.eMc;
  }
  if (!text.joints.empty()) {
    const std::vector<double> q = ParseNumberList("joints", text.joints, 6);
    for (double angle : q) {
      if (!(std::abs(angle) <= 2.0 * M_PI)) {
        throw InputError("--joints: each joint position within [-2 pi, 2 pi] rad, got '" +
                         text.joints + "'");
      }
    }
    for (int i = 0; i < 6; ++i) options.initial_joints(i) = q[static_cast<size_t>(i)];
  }
  if (!text.driver.empty()) {
    const std::string name = text.driver;
    std::optional<sim::Vector6d> start;
    if (!text.resume.empty() || !text.joints.empty()) start = options.initial_joints;
    options.session_id = messages::NewSessionId("robot");
    options.make_arm = [name, start]() -> std::unique_ptr<sim::Arm> {
      try {
        return robot::MakeDriverArm(name, start);
      } catch (const vpException& error) {
        throw std::runtime_error("--driver " + name + ": " + error.getStringMessage());
      }
    };
  }
  if (!text.true_eMc.empty()) options.eMc = LoadHandEye(text.true_eMc);
  if (!text.intrinsics.empty()) {
    vision::IntrinsicsSelection selection;
    selection.camera_name = text.camera_name;
    options.camera =
        sim::WithIntrinsics(options.camera, ParseIntrinsicsOption(text.intrinsics, selection));
  }
  if (!text.fMo.empty()) {
    const std::vector<double> pose = ParseNumberList("fMo", text.fMo, 7);
    try {
      options.fMo =
          eyeloop::PoseFromTranslationQuaternion(Eigen::Vector3d(pose[0], pose[1], pose[2]),
                                               Eigen::Vector4d(pose[3], pose[4], pose[5], pose[6]));
    } catch (const InputError& error) {
      throw InputError(std::string("--fMo: ") + error.what());
    }
  }
  options.image_drop_fraction = ParseNumber("drop-frames", text.drop_frames);
  if (!(options.image_drop_fraction >= 0.0 && options.image_drop_fraction < 1.0)) {
    throw InputError("--drop-frames: must be in [0, 1), got '" + text.drop_frames + "'");
  }
  if (!text.occlude.empty()) {
    const std::vector<double> window = ParseNumberList("occlude", text.occlude, 2);
    if (!(window[0] >= 0.0) || !(window[1] >= 0.0)) {
      throw InputError("--occlude: START_S and DURATION_S must be >= 0");
    }
    if (!(window[0] <= kMaxDurationS) || !(window[1] <= kMaxDurationS)) {
      throw InputError("--occlude: START_S and DURATION_S must be at most " +
                       ShortNumber(kMaxDurationS) + " s");
    }
    options.occlusion_start_s = window[0];
    options.occlusion_duration_s = window[1];
  }
  if (!text.bump_camera.empty()) {
    options.camera_bumps = ParseCameraBumps(text.bump_camera, options.seed);
  }
  if (!text.arm_fault.empty()) {
    options.arm_fault_s = ParseNumberInRange("arm-fault", text.arm_fault, 0.0, kMaxDurationS, "s");
  }
  options.camera_time_offset_s = ParseNumber("camera-time-offset", text.camera_time_offset);
  if (!(std::abs(options.camera_time_offset_s) <= 1.0)) {
    throw InputError("--camera-time-offset: must be in [-1, 1] s, got '" +
                     text.camera_time_offset + "'");
  }
  if (!text.target_file.empty()) {
    if (!text.tag_size.empty() || !text.tag_id.empty()) {
      throw InputError(
          "--target-file describes the whole target: give it without --tag-size "
          "and --tag-id");
    }
    TargetOptionText target;
    target.target_file = text.target_file;
    options.camera.target =
        std::make_shared<const sim::PrintedTarget>(TargetEstimator(target).Printed());
  } else {
    options.camera.tag_size_m = ParseTagSize(text.tag_size.empty() ? "0.08" : text.tag_size);
    options.camera.tag_id = ParseTagId(text.tag_id.empty() ? "0" : text.tag_id);
  }
  settings.duration_s = ParseNumberInRange("duration", text.duration, 0.0, kMaxDurationS, "s");
  return settings;
}

// How long a node whose arm faulted goes on publishing its states (the fault on them, so that
// every servo hears why the arm stopped) before it exits, wall seconds.
constexpr double kFaultLingerS = 1.0;

// Runs the node until a signal, the end of --duration, an LCM failure or kFaultLingerS after a
// fault of the arm; the real-time clock's statistics (and, in both modes, why it ended).
sim::RealTimeStatistics RunUntilStopped(sim::SimRobotNode& node, const SimRobotSettings& settings,
                                        const std::string& prefix) {
  // One stop flag for the node: a signal, the end of --duration, or a fault's linger.
  const double duration_s = settings.duration_s;
  const std::atomic<bool>& signalled = InstallStopSignalHandlers();
  std::atomic<bool> stop{false};
  std::thread timer([&]() {
    using Clock = std::chrono::steady_clock;
    const auto seconds = [](double s) {
      return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
    };
    const Clock::time_point deadline = Clock::now() + seconds(duration_s);
    std::optional<Clock::time_point> linger_end;
    while (!signalled && !stop && !(linger_end && Clock::now() >= *linger_end) &&
           (duration_s == 0.0 || Clock::now() < deadline)) {
      if (!linger_end && !node.robot().fault().empty()) {
        linger_end = Clock::now() + seconds(kFaultLingerS);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    stop = true;
  });
  sim::RealTimeStatistics statistics;
  if (settings.lockstep) {
    statistics.end = node.RunLockstep(stop);
  } else {
    statistics = node.RunRealTime(stop);
    std::cout << prefix << statistics.state_rate_hz() << " states/s, " << statistics.image_rate_hz()
              << " images/s over " << statistics.wall_s << " s\n";
  }
  stop = true;
  timer.join();
  return statistics;
}

// The command gate's refusals by reason, for the report.
nlohmann::ordered_json RefusalsToJson(const sim::CommandGate& gate) {
  nlohmann::ordered_json refused;
  for (int k = 0; k < sim::kRefusalReasonCount; ++k) {
    const auto reason = static_cast<sim::RefusalReason>(k);
    refused[sim::ToString(reason)] = gate.refused(reason);
  }
  return refused;
}

void PrintCounters(std::ostream& out, const sim::SimRobotNode& node, const std::string& prefix) {
  const sim::SimRobot& robot = node.robot();
  const sim::CommandGate& gate = robot.gate();
  out << prefix << gate.accepted() << " commands accepted, " << gate.refused_total() << " refused";
  for (int k = 0; k < sim::kRefusalReasonCount; ++k) {
    const auto reason = static_cast<sim::RefusalReason>(k);
    if (gate.refused(reason) > 0) {
      out << " " << sim::ToString(reason) << " " << gate.refused(reason);
    }
  }
  const messages::DropCounts drops = node.drops();
  if (drops.total() > 0) out << " (" << drops.total() << " not well-formed messages)";
  out << "; " << robot.watchdog_stops() << " watchdog stops";
  if (node.images_dropped() > 0) out << "; " << node.images_dropped() << " images dropped";
  if (node.images_occluded() > 0) out << "; " << node.images_occluded() << " images occluded";
  out << "\n";
}

// The --report JSON: the truth, the counters and the times of the last events.
nlohmann::ordered_json SimRobotReport(const sim::SimRobotNode& node, const std::string& mode,
                                      const sim::RealTimeStatistics& statistics) {
  const sim::SimRobot& robot = node.robot();
  const sim::CommandGate& gate = robot.gate();
  const sim::Vector6d& q = robot.TrueJoints();
  const sim::Vector6d& q0 = robot.options().initial_joints;
  nlohmann::ordered_json report = {
      {"mode", mode},
      {"session_id", robot.session_id()},
      {"utime", robot.now_utime()},
      {"clock_start_utime", robot.clock_start_utime()},
      {"initial_joints", {q0(0), q0(1), q0(2), q0(3), q0(4), q0(5)}},
      {"true_joints", {q(0), q(1), q(2), q(3), q(4), q(5)}},
      {"true_fMe", PoseToJson(robot.TrueEndEffectorPose())},
      {"true_cMo", PoseToJson(robot.TrueTagInCamera())},
      {"true_eMc", PoseToJson(robot.TrueHandEye())},
      {"fMo", PoseToJson(robot.fMo())},
      {"moving", robot.IsMoving()},
      {"commands_accepted", gate.accepted()},
      {"commands_refused", RefusalsToJson(gate)},
      {"last_command_utime", node.last_accepted_command_utime()},
      {"last_command_receipt_utime", robot.last_command_receipt_utime()},
      {"last_command_effect_utime", robot.last_command_effect_utime()},
      {"last_effected_command_receipt_utime", robot.last_effected_command_receipt_utime()},
      {"command_latency_s", robot.options().command_latency_s},
      {"watchdog_s", robot.options().watchdog_s},
      {"watchdog_stops", robot.watchdog_stops()},
      {"last_watchdog_stop_utime", robot.last_watchdog_stop_utime()},
      {"last_motion_utime", robot.last_motion_utime()},
      {"physics_step_us", std::llround(1e6 / robot.options().physics_rate_hz)},
      {"states_published", node.states_published()},
      {"images_published", node.images_published()},
      {"images_dropped", node.images_dropped()},
      {"images_occluded", node.images_occluded()},
      {"image_slots_skipped", statistics.images_skipped},
      {"result", statistics.end == sim::RunEnd::kLcmFailed ? "lcm_failed"
                 : robot.fault().empty()                   ? "stopped"
                                                           : "arm_fault"},
      {"fault", robot.fault()},
      {"fault_utime", robot.fault_utime()},
      {"messages_dropped", DropCountsToJson(node.drops())}};
  if (const auto* driven = dynamic_cast<const robot::DriverArm*>(&robot.arm())) {
    report.erase("initial_joints");  // the driver's own start, not the simulated arm's
    report["driver_saturated_twists"] = driven->saturated_twists();
    report["driver_max_translation_speed"] = driven->max_translation_speed();
    report["driver_max_rotation_speed"] = driven->max_rotation_speed();
  }
  return report;
}

}  // namespace

namespace {

// simrobot, or robot (`driver_name` set): one node, a simulated or a driven arm.
int RunRobotNode(const Arguments& arguments, const char* name, const char* usage,
                 const char* description, bool driven) {
  SimRobotOptionText text;
  if (driven) text.encoder_noise = "0";  // the driver's joints are what they are
  OptionParser parser(usage, description);
  AddSimRobotOptions(parser, &text, driven);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;
  if (driven && text.driver.empty()) throw InputError("--driver NAME is required (see --help)");
  const SimRobotSettings settings = MakeSimRobotSettings(text);

  const std::string prefix = std::string("eyeloop ") + name + ": ";
  const std::unique_ptr<lcm::LCM> lcm = OpenLcm(name, settings.lcm_url, std::cerr);
  if (!lcm) return kExitFailure;
  sim::SimRobotNode node(*lcm, settings.robot);
  std::cout << prefix << (driven ? "driver " + text.driver : text.mode) << ", LCM '"
            << settings.lcm_url << "'" << std::endl;
  // Where the camera first sees the target: a goal the servo can reach from there.
  const Eigen::Isometry3d cMo = node.robot().TrueTagInCamera();
  const Eigen::Vector4d q = QuaternionWxyz(cMo.linear());
  std::cout << prefix
            << "the camera sees the target at cMo = " << ShortNumber(cMo.translation().x()) << ","
            << ShortNumber(cMo.translation().y()) << "," << ShortNumber(cMo.translation().z())
            << "," << ShortNumber(q(0)) << "," << ShortNumber(q(1)) << "," << ShortNumber(q(2))
            << "," << ShortNumber(q(3)) << " (TX,TY,TZ,QW,QX,QY,QZ, servo's --goal)" << std::endl;
  const sim::RealTimeStatistics statistics = RunUntilStopped(node, settings, prefix);
  PrintCounters(std::cout, node, prefix);
  if (!settings.report_path.empty()) {
    eyeloop::WriteFileAtomically(
        settings.report_path,
        JsonFileText(SimRobotReport(node, driven ? "real-time" : text.mode, statistics)));
  }
  if (const std::string fault = node.robot().fault(); !fault.empty()) {
    std::cerr << prefix << "the arm stopped on a fault: " << fault << "\n";
    return kExitFailure;
  }
  if (statistics.end == sim::RunEnd::kLcmFailed) {
    std::cerr << prefix << "LCM failed: it cannot receive any more messages\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

int RunSimRobot(const Arguments& arguments) {
  return RunRobotNode(
      arguments, "simrobot", "simrobot [options]",
      "The simulated robot and camera as an LCM node: a Viper 850 arm (ViSP's kinematics, joint\n"
      "and velocity limits) with a camera on its flange at a true eMc, looking at an AprilTag\n"
      "36h11 or the board of --target-file. Publishes robot states (200 Hz), 640x480 grey images "
      "(30 Hz) and the camera's\n"
      "intrinsics (camera_info_t, once a second), obeys velocity\n"
      "commands through a watchdog (100 ms) and a gate that refuses malformed, non-finite,\n"
      "stale, replayed and foreign-session commands (channels in messages/channels.h).\n"
      "--mode lockstep: simulated time that waits for the servo's answer to each image\n"
      "(deterministic); real-time: the wall clock.",
      false);
}

int RunRobot(const Arguments& arguments) {
  return RunRobotNode(
      arguments, "robot", "robot --driver NAME [options]",
      "The robot side of eyeloop's LCM protocol (docs/protocol.md) on one of ViSP's robots: it\n"
      "publishes the robot's states (200 Hz: joints, fMe from the driver's kinematics) and obeys\n"
      "velocity commands through simrobot's own gate and 100 ms watchdog, sending the driver the\n"
      "end-effector twist (expressed in an arm's base frame, in the flying camera's own frame),\n"
      "scaled down to the driver's speed limits. For a simulated driver it also renders the\n"
      "camera's images at a true eMc, as simrobot does (--no-images: another node, eyeloop\n"
      "camera, is the camera). When the driver stops the arm on its own (a joint limit, an\n"
      "error) its states carry the fault for a second, then it exits 1. On SIGINT or SIGTERM it\n"
      "stops the arm, then exits. Real time only. ViSP's simulators run on any machine;\n"
      "Debian's ViSP has no real robot driver (franka, ur, kinova).",
      true);
}
}  // namespace eyeloop::app
