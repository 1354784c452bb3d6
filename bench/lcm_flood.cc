// bench_lcm_flood: a careless or hostile process on the LCM group. It publishes malformed
// messages on every eyeloop channel (messages/channels.h) for the soak test (scripts/soak):
// random bytes; valid messages truncated, with bytes flipped, or with a size field set to
// 2^31-1 or negative (an image's `size`, a robot state's `num_joints`, the strings' lengths);
// robot states whose fMe is NaN or 1e300; valid robot states of another robot session, idle or
// obeying another servo; commands that are NaN. A node must drop and count each, never crash or
// move the robot.
//
//   bench_lcm_flood [--lcm-url URL] [--rate HZ] [--seconds S] [--seed N]
//
// It prints, at the end, how many messages of each kind it sent.
#include "messages/channels.h"

#include <eyeloop_msgs/camera_image_t.hpp>
#include <eyeloop_msgs/handeye_estimate_t.hpp>
#include <eyeloop_msgs/robot_state_t.hpp>
#include <eyeloop_msgs/servo_status_t.hpp>
#include <eyeloop_msgs/tag_detections_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

using Bytes = std::vector<std::uint8_t>;

template <typename Message>
Bytes Encode(const Message& message) {
  Bytes bytes(static_cast<size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

// Big-endian int32 at `offset`, as LCM encodes it.
void PutInt32(Bytes* bytes, size_t offset, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  for (int i = 0; i < 4; ++i) (*bytes)[offset + i] = static_cast<std::uint8_t>(u >> (24 - 8 * i));
}

eyeloop_msgs::camera_image_t Image(std::int64_t utime) {
  eyeloop_msgs::camera_image_t image;
  image.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
  image.utime = utime;
  image.seq = utime;  // not one by one: no camera session lock is ever taken by these
  image.session_id = "lcm-flood";
  image.width = 64;
  image.height = 48;
  image.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
  image.row_stride = 64;
  image.size = 64 * 48;
  image.data.assign(static_cast<size_t>(image.size), 128);
  return image;
}

// A robot state of the flood's own robot session (kFloodSession), numbered `seq`, whose arm obeys
// `commander` ("" for none).
constexpr char kFloodSession[] = "lcm-flood";
eyeloop_msgs::robot_state_t RobotState(std::int64_t utime, std::int64_t seq, double fMe_value,
                                       const std::string& commander = "") {
  eyeloop_msgs::robot_state_t state;
  state.version = eyeloop_msgs::robot_state_t::CURRENT_VERSION;
  state.utime = utime;
  state.seq = seq;
  state.session_id = kFloodSession;
  state.commander_session_id = commander;
  state.num_joints = 6;
  state.joint_position.assign(6, 0.0);
  state.joint_velocity.assign(6, 0.0);
  for (int i = 0; i < 3; ++i) state.fMe_translation[i] = fMe_value;
  const double q[4] = {1.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < 4; ++i) state.fMe_quaternion_wxyz[i] = q[i];
  return state;
}

eyeloop_msgs::velocity_command_t Command(std::int64_t utime, double value) {
  eyeloop_msgs::velocity_command_t command;
  command.version = 1;
  command.utime = utime;
  command.seq = 1;
  command.session_id = "bench_lcm_flood";
  command.frame = 0;
  for (int i = 0; i < 3; ++i) command.linear_velocity[i] = command.angular_velocity[i] = value;
  return command;
}

eyeloop_msgs::servo_status_t Status(std::int64_t utime) {
  eyeloop_msgs::servo_status_t status;
  status.version = 1;
  status.utime = utime;
  status.iteration = 1;
  status.error_norm = 0.0;
  status.task_rank = 6;
  status.state = 0;
  status.goal_name = "flood";
  return status;
}

eyeloop_msgs::handeye_estimate_t HandEye(std::int64_t utime) {
  eyeloop_msgs::handeye_estimate_t estimate{};
  estimate.version = 1;
  estimate.utime = utime;
  estimate.eMc_quaternion_wxyz[0] = 1.0;
  estimate.scale = 1.0;
  return estimate;
}

eyeloop_msgs::tag_detections_t Detections(std::int64_t utime) {
  eyeloop_msgs::tag_detections_t detections;
  detections.version = 1;
  detections.utime = utime;
  detections.image_seq = 1;
  detections.count = 1;
  detections.tag_id = {0};
  detections.corners_px = {std::vector<double>(8, 1.0)};
  detections.cMo_translation = {std::vector<double>(3, 0.5)};
  detections.cMo_quaternion_wxyz = {{1.0, 0.0, 0.0, 0.0}};
  return detections;
}

struct Options {
  std::string lcm_url;
  double rate_hz = 200.0;
  double seconds = 10.0;
  std::uint32_t seed = 1;
};

bool ParseOptions(int argc, char** argv, Options* options) {
  for (int i = 1; i < argc; ++i) {
    const std::string name = argv[i];
    if (name == "--help") return false;
    if (i + 1 >= argc) return false;
    const std::string value = argv[++i];
    try {
      size_t used = 0;
      if (name == "--lcm-url") {
        options->lcm_url = value;
        used = value.size();
      } else if (name == "--rate") {
        options->rate_hz = std::stod(value, &used);
      } else if (name == "--seconds") {
        options->seconds = std::stod(value, &used);
      } else if (name == "--seed") {
        options->seed = static_cast<std::uint32_t>(std::stoul(value, &used));
      } else {
        return false;
      }
      if (used != value.size()) return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  return options->rate_hz > 0.0 && options->rate_hz <= 1e5 && options->seconds >= 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (!ParseOptions(argc, argv, &options)) {
    std::cerr << "usage: bench_lcm_flood [--lcm-url URL] [--rate HZ (default 200, <= 1e5)]\n"
                 "                       [--seconds S (default 10)] [--seed N (default 1)]\n"
                 "Publishes malformed messages on every eyeloop LCM channel (see the source).\n";
    return 2;
  }
  lcm::LCM lcm(options.lcm_url);
  if (!lcm.good()) {
    std::cerr << "bench_lcm_flood: cannot open LCM '" << options.lcm_url << "'\n";
    return 1;
  }
  const char* const channels[] = {
      eyeloop::messages::kRobotStateChannel,     eyeloop::messages::kVelocityCommandChannel,
      eyeloop::messages::kCameraImageChannel,    eyeloop::messages::kTagDetectionsChannel,
      eyeloop::messages::kHandEyeEstimateChannel, eyeloop::messages::kServoStatusChannel};
  std::mt19937 rng(options.seed);
  std::map<std::string, long> sent;
  const auto start = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(1.0 / options.rate_hz);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (long tick = 0;; ++tick) {
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - start).count() >= options.seconds) break;
    const std::int64_t utime = std::chrono::duration_cast<std::chrono::microseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count();
    const std::string channel = channels[tick % 6];
    // A valid message of the channel's own type, to be broken.
    Bytes valid;
    if (channel == eyeloop::messages::kRobotStateChannel) {
      valid = Encode(RobotState(utime, tick, 0.1));
    }
    if (channel == eyeloop::messages::kVelocityCommandChannel) valid = Encode(Command(utime, 0.0));
    if (channel == eyeloop::messages::kCameraImageChannel) valid = Encode(Image(utime));
    if (channel == eyeloop::messages::kTagDetectionsChannel) valid = Encode(Detections(utime));
    if (channel == eyeloop::messages::kHandEyeEstimateChannel) valid = Encode(HandEye(utime));
    if (channel == eyeloop::messages::kServoStatusChannel) valid = Encode(Status(utime));

    Bytes bytes;
    std::string kind;
    switch (std::uniform_int_distribution<int>(0, 5)(rng)) {
      case 0: {
        kind = "random bytes";
        bytes.resize(std::uniform_int_distribution<size_t>(0, 2000)(rng));
        for (std::uint8_t& byte : bytes) byte = static_cast<std::uint8_t>(rng());
        break;
      }
      case 1: {
        kind = "truncated";
        bytes = valid;
        bytes.resize(std::uniform_int_distribution<size_t>(0, valid.size() - 1)(rng));
        break;
      }
      case 2: {
        kind = "bytes flipped";
        bytes = valid;
        const int flips = std::uniform_int_distribution<int>(1, 8)(rng);
        for (int k = 0; k < flips; ++k) {
          bytes[std::uniform_int_distribution<size_t>(0, bytes.size() - 1)(rng)] ^=
              static_cast<std::uint8_t>(1u << (rng() % 8));
        }
        break;
      }
      case 3: {
        // The size fields the findings name: an image's `size` (offset 53: after the
        // version, utime, seq, session_id "lcm-flood" and four fields) and a robot
        // state's `num_joints` (offset 45: after the version, utime, seq and the two session
        // strings); elsewhere any 4 bytes after the fingerprint.
        kind = "size field 2^31-1 or negative";
        bytes = valid;
        size_t offset = std::uniform_int_distribution<size_t>(8, bytes.size() - 4)(rng);
        if (channel == eyeloop::messages::kCameraImageChannel) offset = 53;
        if (channel == eyeloop::messages::kRobotStateChannel) offset = 45;
        PutInt32(&bytes, offset, rng() % 2 ? std::numeric_limits<std::int32_t>::max() : -5);
        break;
      }
      case 4: {
        kind = "non-finite values";
        if (channel == eyeloop::messages::kRobotStateChannel) {
          // Non-finite fMe, or a valid state of another robot: idle, or obeying another servo.
          switch (rng() % 4) {
            case 0:
              bytes = Encode(RobotState(utime, tick, nan));
              break;
            case 1:
              bytes = Encode(RobotState(utime, tick, 1e300));
              break;
            case 2:
              bytes = valid;
              kind = "valid message of a foreign sender";
              break;
            default:
              bytes = Encode(RobotState(utime, tick, 0.1, "servo-elsewhere"));
              kind = "valid message of a foreign sender";
              break;
          }
        } else if (channel == eyeloop::messages::kVelocityCommandChannel) {
          bytes = Encode(Command(utime, nan));
        } else {
          bytes = valid;
          kind = "valid message of a foreign sender";
        }
        break;
      }
      default: {
        kind = "wrong type on the channel";
        bytes = Encode(Status(utime));
        if (channel == eyeloop::messages::kServoStatusChannel) bytes = Encode(Image(utime));
        break;
      }
    }
    lcm.publish(channel, bytes.data(), static_cast<unsigned int>(bytes.size()));
    ++sent[kind];
    std::this_thread::sleep_until(start + (tick + 1) * period);
  }
  long total = 0;
  for (const auto& [kind, count] : sent) {
    std::cout << kind << ": " << count << "\n";
    total += count;
  }
  std::cout << "total: " << total << " messages\n";
  return 0;
}
