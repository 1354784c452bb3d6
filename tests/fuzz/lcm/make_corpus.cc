// Writes the seed corpora of the LCM fuzz targets from real encodes: one small valid message of
// each type (tests/fuzz/corpus/lcm_message_fuzzer/) and a short log of them on eyeloop's
// channels, written by lcm::LogFile (tests/fuzz/corpus/lcm_log_fuzzer/).
// Usage: lcm_fuzz_corpus <tests/fuzz/corpus> (the main build's messages_lcm_sample_log is the
// same program, for the Java types' test)
#include "messages/channels.h"
#include "messages/validated_decode.h"

#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace {

using Bytes = std::vector<unsigned char>;

template <typename Message>
Bytes Encode(const Message& message) {
  Bytes bytes(static_cast<std::size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

void Write(const std::string& path, const Bytes& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: lcm_fuzz_corpus CORPUS_DIR\n");
    return 2;
  }
  const std::string root = argv[1];
  eyeloop_msgs::camera_image_t image;
  image.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
  image.utime = 1'000'000;
  image.seq = 1;
  image.session_id = "camera-1";
  image.width = image.height = image.row_stride = eyeloop::messages::kMinImageSide;
  image.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
  image.size = image.width * image.height;
  image.data.assign(static_cast<std::size_t>(image.size), 100);
  eyeloop_msgs::robot_state_t state;
  state.version = eyeloop_msgs::robot_state_t::CURRENT_VERSION;
  state.utime = 1'000'000;
  state.seq = 1;
  state.session_id = "robot-1";
  state.num_joints = 6;
  state.joint_position.assign(6, 0.1);
  state.joint_velocity.assign(6, 0.0);
  state.fMe_translation[0] = 0.4;
  state.fMe_translation[1] = 0.0;
  state.fMe_translation[2] = 0.6;
  state.fMe_quaternion_wxyz[0] = 1.0;
  state.fMe_quaternion_wxyz[1] = state.fMe_quaternion_wxyz[2] = state.fMe_quaternion_wxyz[3] = 0;
  state.fault = "joint 3 reached its upper limit";
  eyeloop_msgs::velocity_command_t command;
  command.version = eyeloop_msgs::velocity_command_t::CURRENT_VERSION;
  command.utime = 1'001'000;
  command.seq = 1;
  command.session_id = "servo-1";
  command.frame = eyeloop_msgs::velocity_command_t::FRAME_END_EFFECTOR;
  for (int i = 0; i < 3; ++i) command.linear_velocity[i] = command.angular_velocity[i] = 0.01;
  eyeloop_msgs::servo_status_t status;
  status.version = eyeloop_msgs::servo_status_t::CURRENT_VERSION;
  status.utime = 1'000'000;
  status.iteration = 1;
  status.error_norm = 0.1;
  status.task_rank = 6;
  status.state = eyeloop_msgs::servo_status_t::STATE_SERVOING;
  status.goal_name = "goal";
  eyeloop_msgs::tag_detections_t detections;
  detections.version = eyeloop_msgs::tag_detections_t::CURRENT_VERSION;
  detections.utime = 1'000'000;
  detections.image_seq = 1;
  detections.count = 1;
  detections.tag_id = {0};
  detections.corners_px = {std::vector<double>(8, 100.0)};
  detections.cMo_translation = {{0.0, 0.0, 0.5}};
  detections.cMo_quaternion_wxyz = {{0.0, 1.0, 0.0, 0.0}};
  eyeloop_msgs::handeye_estimate_t estimate{};
  estimate.version = eyeloop_msgs::handeye_estimate_t::CURRENT_VERSION;
  estimate.utime = 1'000'000;
  estimate.eMc_quaternion_wxyz[0] = 1.0;
  estimate.scale = 1.0;
  eyeloop_msgs::camera_info_t info{};
  info.version = eyeloop_msgs::camera_info_t::CURRENT_VERSION;
  info.utime = 1'000'000;
  info.session_id = "camera-1";
  info.width = 640;
  info.height = 480;
  info.px = info.py = 600.0;
  info.u0 = 320.0;
  info.v0 = 240.0;
  info.distortion_model = eyeloop_msgs::camera_info_t::DISTORTION_RADIAL_TANGENTIAL;
  info.distortion[0] = -0.1;

  const std::string messages = root + "/lcm_message_fuzzer/";
  const std::vector<std::pair<std::string, Bytes>> encodes = {
      {"camera_image_t", Encode(image)},        {"robot_state_t", Encode(state)},
      {"velocity_command_t", Encode(command)},  {"servo_status_t", Encode(status)},
      {"tag_detections_t", Encode(detections)}, {"handeye_estimate_t", Encode(estimate)},
      {"camera_info_t", Encode(info)}};
  for (const auto& [name, bytes] : encodes) Write(messages + name + ".bin", bytes);

  const std::string log_path = root + "/lcm_log_fuzzer/mission.lcmlog";
  lcm::LogFile log(log_path, "w");
  const char* channels[] = {
      eyeloop::messages::kCameraImageChannel,     eyeloop::messages::kRobotStateChannel,
      eyeloop::messages::kVelocityCommandChannel, eyeloop::messages::kServoStatusChannel,
      eyeloop::messages::kTagDetectionsChannel,   eyeloop::messages::kHandEyeEstimateChannel,
      eyeloop::messages::kCameraInfoChannel};
  for (std::size_t k = 0; k < encodes.size(); ++k) {
    Bytes data = encodes[k].second;
    lcm::LogEvent event;
    event.eventnum = 0;
    event.timestamp = 1'000'000 + static_cast<std::int64_t>(k);
    event.channel = channels[k];
    event.datalen = static_cast<std::int32_t>(data.size());
    event.data = data.data();
    if (log.writeEvent(&event) != 0) return 1;
  }
  return 0;
}
