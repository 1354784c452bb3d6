// libFuzzer target: arbitrary bytes as an LCM log (recording/lcm_log_reader.h), each event on
// one of eyeloop's channels validated as its type (messages/validated_decode.h), as
// `eyeloop calibrate --lcm-log` reads a log. Nothing may crash, leak or allocate beyond the
// input's size; every byte of the input is either in an event returned or counted as skipped.
#include "messages/validated_decode.h"
#include "recording/lcm_log_reader.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

namespace {

void Validate(const eyeloop::recording::LogEvent& event) {
  namespace messages = eyeloop::messages;
  const std::optional<messages::MessageType> type = messages::ChannelType(event.channel);
  if (!type) return;
  const unsigned char* data = event.data.data();
  const std::size_t size = event.data.size();
  switch (*type) {
    case messages::MessageType::kCameraImage:
      messages::DecodeValid<eyeloop_msgs::camera_image_t>(data, size);
      break;
    case messages::MessageType::kRobotState:
      messages::DecodeValid<eyeloop_msgs::robot_state_t>(data, size);
      break;
    case messages::MessageType::kVelocityCommand:
      messages::DecodeValid<eyeloop_msgs::velocity_command_t>(data, size);
      break;
    case messages::MessageType::kServoStatus:
      messages::DecodeValid<eyeloop_msgs::servo_status_t>(data, size);
      break;
    case messages::MessageType::kTagDetections:
      messages::DecodeValid<eyeloop_msgs::tag_detections_t>(data, size);
      break;
    case messages::MessageType::kHandEyeEstimate:
      messages::DecodeValid<eyeloop_msgs::handeye_estimate_t>(data, size);
      break;
    case messages::MessageType::kCameraInfo:
      messages::DecodeValid<eyeloop_msgs::camera_info_t>(data, size);
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  eyeloop::recording::LcmLogReader reader(in);
  std::int64_t event_bytes = 0;
  while (const eyeloop::recording::LogEvent* event = reader.Next()) {
    event_bytes += 28 + static_cast<std::int64_t>(event->channel.size() + event->data.size());
    Validate(*event);
  }
  if (event_bytes + reader.counts().bytes_skipped != static_cast<std::int64_t>(size)) std::abort();
  return 0;
}
