// eyeloop simrobot: the simulated arm and camera as an LCM node (sim/sim_robot_node.h).
#include "app/command.h"
#include "app/handeye_file.h"
#include "app/option_parser.h"
#include "app/stop_signal.h"
#include "calib/input_error.h"
#include "calib/station_io.h"
#include "sim/sim_robot_node.h"
#include "vision/camera_intrinsics.h"

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <iostream>
#include <thread>

namespace eyeloop::app {
namespace {

nlohmann::ordered_json PoseJson(const Eigen::Isometry3d& pose) {
  const Eigen::Vector4d q = calib::QuaternionWxyz(pose.linear());
  return {{"translation", {pose.translation().x(), pose.translation().y(), pose.translation().z()}},
          {"quaternion_wxyz", {q(0), q(1), q(2), q(3)}}};
}

}  // namespace

int RunSimRobot(const Arguments& arguments) {
  std::string lcm_url, mode = "real-time", latency = "0", encoder_noise = "1e-5", image_noise = "2",
                       seed = "1", duration = "0", joints, true_eMc, intrinsics,
                       camera_name = "Camera", tag_size = "0.08", tag_id = "0", report_path,
                       samples = "16";
  OptionParser parser(
      "simrobot [options]",
      "The simulated robot and camera as an LCM node: a Viper 850 arm (ViSP's kinematics, joint\n"
      "and velocity limits) with a camera on its flange at a true eMc, looking at an AprilTag\n"
      "36h11. Publishes robot states (200 Hz) and 640x480 grey images (30 Hz), obeys velocity\n"
      "commands through a watchdog (100 ms) and a gate that refuses malformed, non-finite,\n"
      "stale, replayed and foreign-session commands (channels in messages/channels.h).\n"
      "--mode lockstep: simulated time that waits for the servo's answer to each image\n"
      "(deterministic); real-time: the wall clock.");
  parser.AddOption("lcm-url", "URL", "LCM provider URL (default: LCM's own default)", &lcm_url);
  parser.AddOption("mode", "real-time|lockstep", "clock of the simulation (default real-time)",
                   &mode);
  parser.AddOption("latency", "S", "command latency, s (default 0)", &latency);
  parser.AddOption("encoder-noise", "RAD", "joint encoder noise sigma, rad (default 1e-5)",
                   &encoder_noise);
  parser.AddOption("image-noise", "GREY", "image noise sigma, grey levels (default 2)",
                   &image_noise);
  parser.AddOption("samples", "N", "rays per pixel when rendering, 1..256 (default 16)", &samples);
  parser.AddOption("seed", "S", "seed of the noise (default 1)", &seed);
  parser.AddOption("joints", "Q1,...,Q6",
                   "initial joint positions, rad (default: the home pose, camera 0.5 m from the "
                   "tag)",
                   &joints);
  parser.AddOption("true-eMc", "FILE",
                   "the camera's true pose on the flange (JSON or ViSP YAML, as eyeloop "
                   "calibrate writes; default the simulator's own)",
                   &true_eMc);
  parser.AddOption("intrinsics", "FILE.xml",
                   "camera XML, without distortion (default px = py = 600, (320, 240))",
                   &intrinsics);
  parser.AddOption("camera-name", "NAME", "camera name in the XML (default Camera)", &camera_name);
  parser.AddOption("tag-size", "M", "edge of the tag's black border, m (default 0.08)", &tag_size);
  parser.AddOption("tag-id", "N", "AprilTag 36h11 id (default 0)", &tag_id);
  parser.AddOption("duration", "S", "stop after S wall seconds; 0 runs until SIGINT (default)",
                   &duration);
  parser.AddOption("report", "FILE.json",
                   "on exit, write the truth (fMe, cMo, eMc) and the command counters",
                   &report_path);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;

  if (mode != "real-time" && mode != "lockstep") {
    throw InputError("--mode: 'real-time' or 'lockstep', not '" + mode + "'");
  }
  sim::SimRobotOptions options;
  options.command_latency_s = ParseNumber("latency", latency);
  options.encoder_noise_rad = ParseNumber("encoder-noise", encoder_noise);
  options.camera.noise_grey_levels = ParseNumber("image-noise", image_noise);
  options.camera.samples_per_pixel = static_cast<int>(ParseCount("samples", samples));
  options.seed = static_cast<std::uint32_t>(ParseCount("seed", seed));
  options.camera.seed = options.seed;
  if (!joints.empty()) {
    const std::vector<double> q = ParseNumberList("joints", joints, 6);
    for (int i = 0; i < 6; ++i) options.initial_joints(i) = q[static_cast<size_t>(i)];
  }
  if (!true_eMc.empty()) options.eMc = LoadHandEye(true_eMc);
  if (!intrinsics.empty()) {
    const vision::CameraIntrinsics camera = vision::LoadCameraIntrinsicsXml(
        intrinsics, camera_name, 0, 0, vision::ProjectionModel::kWithoutDistortion);
    options.camera.px = camera.px;
    options.camera.py = camera.py;
    options.camera.u0 = camera.u0;
    options.camera.v0 = camera.v0;
    if (camera.image_width > 0) {
      options.camera.width = static_cast<int>(camera.image_width);
      options.camera.height = static_cast<int>(camera.image_height);
    }
  }
  options.camera.tag_size_m = ParseNumber("tag-size", tag_size);
  options.camera.tag_id = static_cast<int>(ParseCount("tag-id", tag_id));
  const double duration_s = ParseNumber("duration", duration);
  if (!(duration_s >= 0.0)) throw InputError("--duration: must be >= 0");

  lcm::LCM lcm(lcm_url);
  if (!lcm.good()) {
    std::cerr << "eyeloop simrobot: cannot open LCM '" << lcm_url << "'\n";
    return kExitFailure;
  }
  sim::SimRobotNode node(lcm, options);
  std::cout << "eyeloop simrobot: " << mode << ", LCM '" << lcm_url << "'" << std::endl;

  // One stop flag for the node: a signal, or the end of --duration.
  const std::atomic<bool>& signalled = InstallStopSignalHandlers();
  std::atomic<bool> stop{false};
  std::thread timer([&]() {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
    while (!signalled && !stop &&
           (duration_s == 0.0 || std::chrono::steady_clock::now() < deadline)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    stop = true;
  });
  if (mode == "lockstep") {
    node.RunLockstep(stop);
  } else {
    const sim::RealTimeStatistics statistics = node.RunRealTime(stop);
    std::cout << "eyeloop simrobot: " << statistics.state_rate_hz() << " states/s, "
              << statistics.image_rate_hz() << " images/s over " << statistics.wall_s << " s\n";
  }
  stop = true;
  timer.join();

  const sim::SimRobot& robot = node.robot();
  const sim::CommandGate& gate = robot.gate();
  std::cout << "eyeloop simrobot: " << gate.accepted() << " commands accepted, "
            << gate.refused_total() << " refused";
  nlohmann::ordered_json refused;
  for (int k = 0; k < sim::kRefusalReasonCount; ++k) {
    const auto reason = static_cast<sim::RefusalReason>(k);
    refused[sim::ToString(reason)] = gate.refused(reason);
    if (gate.refused(reason) > 0)
      std::cout << " " << sim::ToString(reason) << " " << gate.refused(reason);
  }
  std::cout << "; " << robot.watchdog_stops() << " watchdog stops\n";
  if (!report_path.empty()) {
    nlohmann::ordered_json report = {{"utime", robot.now_utime()},
                                     {"true_fMe", PoseJson(robot.TruefMe())},
                                     {"true_cMo", PoseJson(robot.TruecMo())},
                                     {"true_eMc", PoseJson(robot.TrueeMc())},
                                     {"moving", robot.IsMoving()},
                                     {"commands_accepted", gate.accepted()},
                                     {"commands_refused", refused},
                                     {"watchdog_stops", robot.watchdog_stops()},
                                     {"states_published", node.states_published()},
                                     {"images_published", node.images_published()}};
    calib::WriteFileAtomically(report_path, report.dump(2) + "\n");
  }
  return kExitOk;
}

}  // namespace eyeloop::app
