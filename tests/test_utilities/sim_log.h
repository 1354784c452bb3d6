// An LCM log of a simulated mission, for the tests of the log reader and of `eyeloop calibrate
// --lcm-log`: sim::SimRobot moved along a scripted trajectory, its robot states (200 Hz) and
// camera images (30 Hz, not at the states' instants) written with lcm::LogFile as lcm-logger
// would, plus one message on another channel.
//
// The trajectory orbits the tag: the camera turns with angular velocity w_c(t) (camera frame,
// rad/s) = peak * (sin(2 pi t / 2.0), sin(2 pi t / 2.6 + 1), sin(2 pi t / 3.3 + 2)) about
// the tag's centre (v_c = -w_c x c_t_o), so the tag stays centred and 0.5 m away while the
// camera rotates about its three axes (up to about 20 degrees about x and y).
#pragma once

#include "messages/channels.h"
#include "sim/sim_robot.h"

#include <eyeloop_msgs/servo_status_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "messages/camera_info_message.h"

#include <optional>

namespace eyeloop::test {

struct SimLogOptions {
  double duration_s = 4.0;
  /// Peak angular speed about each camera axis (x, y, z), rad/s; zero: the robot stands still.
  Eigen::Vector3d peak_angular_velocity{0.4, 0.4, 0.6};
  /// Added to every image's utime: the camera stamps its images this late, s. The offset that
  /// calib/time_offset.h recovers is its negative.
  double image_stamp_delay_s = 0.0;
  std::uint32_t seed = 1;  ///< of the encoder and image noise
  /// When set, the camera states these intrinsics (camera_info_t of the images' session on
  /// messages::kCameraInfoChannel) before its first image, as eyeloop camera does.
  std::optional<vision::CameraIntrinsics> stated_intrinsics;
};

struct SimLogImage {
  std::int64_t utime = 0;  ///< as written (the true instant + the stamp delay), us
  Eigen::Isometry3d true_fMe = Eigen::Isometry3d::Identity();  ///< at the true instant
};

struct SimLog {
  Eigen::Isometry3d true_eMc = Eigen::Isometry3d::Identity();
  long robot_states = 0;
  std::vector<SimLogImage> images;
};

/// Writes `message` to `log` on `channel`, stamped `timestamp` (us).
template <typename Message>
void WriteLogEvent(lcm::LogFile& log, const std::string& channel, const Message& message,
                   std::int64_t timestamp) {
  std::vector<std::uint8_t> data(message.getEncodedSize());
  message.encode(data.data(), 0, static_cast<int>(data.size()));
  lcm::LogEvent event{};
  event.timestamp = timestamp;
  event.channel = channel;
  event.datalen = static_cast<std::int32_t>(data.size());
  event.data = data.data();
  if (log.writeEvent(&event) != 0) throw std::runtime_error("cannot write the test log");
}

/// Simulates and writes the log at `path` (see the header).
inline SimLog WriteSimLog(const std::string& path, const SimLogOptions& options = {}) {
  sim::SimRobotOptions robot_options;
  robot_options.seed = options.seed;
  robot_options.camera.seed = options.seed;
  sim::SimRobot robot(robot_options);
  lcm::LogFile log(path, "w");
  if (!log.good()) throw std::runtime_error("cannot create " + path);

  SimLog result;
  result.true_eMc = robot.TrueHandEye();
  const std::int64_t start = robot.now_utime();
  const std::int64_t end = start + std::llround(options.duration_s * 1e6);
  const std::int64_t delay_us = std::llround(options.image_stamp_delay_s * 1e6);
  std::int64_t next_state = start, next_image = start + 1'700, seq = 0;
  const Eigen::Vector3d& peak = options.peak_angular_velocity;
  while (robot.now_utime() < end) {
    const std::int64_t now = robot.now_utime();
    if (now >= next_state) {
      WriteLogEvent(log, messages::kRobotStateChannel, robot.State(), now);
      ++result.robot_states;
      const double t = (now - start) * 1e-6;
      const Eigen::Vector3d w(peak.x() * std::sin(2.0 * M_PI * t / 2.0),
                              peak.y() * std::sin(2.0 * M_PI * t / 2.6 + 1.0),
                              peak.z() * std::sin(2.0 * M_PI * t / 3.3 + 2.0));
      const Eigen::Vector3d v = -w.cross(robot.TrueTagInCamera().translation());
      sim::SimRobot::Command command{};
      command.version = sim::SimRobot::Command::CURRENT_VERSION;
      command.utime = now;
      command.seq = ++seq;
      command.session_id = "sim-log";
      command.frame = sim::SimRobot::Command::FRAME_CAMERA;
      for (int i = 0; i < 3; ++i) {
        command.linear_velocity[i] = v(i);
        command.angular_velocity[i] = w(i);
      }
      if (!robot.ReceiveCommand(command).accepted) throw std::runtime_error("command refused");
      next_state += 5'000;
    }
    if (now >= next_image) {
      eyeloop_msgs::camera_image_t image = robot.Image();
      image.utime += delay_us;
      if (options.stated_intrinsics && result.images.empty()) {
        WriteLogEvent(log, messages::kCameraInfoChannel,
                      messages::CameraInfoMessage(*options.stated_intrinsics, image.width,
                                                  image.height, image.session_id, image.utime),
                      image.utime);
      }
      WriteLogEvent(log, messages::kCameraImageChannel, image, image.utime);
      result.images.push_back({image.utime, robot.TrueEndEffectorPose()});
      next_image += 33'333;
    }
    robot.Step();
  }
  eyeloop_msgs::servo_status_t status{};
  status.version = eyeloop_msgs::servo_status_t::CURRENT_VERSION;
  status.utime = end;
  status.goal_name = "none";
  WriteLogEvent(log, messages::kServoStatusChannel, status, end);
  return result;
}

}  // namespace eyeloop::test
