#include "recording/lcm_recorder.h"

#include "core/input_error.h"
#include "messages/validated_decode.h"

#include <algorithm>
#include <cstdio>
#include <optional>

namespace eyeloop::recording {
namespace {

// The message's utime when it is a well-formed eyeloop_msgs message (its type known by its
// fingerprint; messages/validated_decode.h: nothing allocated before its sizes are checked).
template <typename Message>
std::optional<std::int64_t> UtimeAs(const lcm::ReceiveBuffer& buffer) {
  const messages::Decoded<Message> decoded =
      messages::DecodeWellFormed<Message>(buffer.data, buffer.data_size);
  if (!decoded) return std::nullopt;
  return decoded.message->utime;
}

std::optional<std::int64_t> MessageUtime(const lcm::ReceiveBuffer& buffer) {
  const std::optional<messages::MessageType> type =
      messages::TypeOfFingerprint(buffer.data, buffer.data_size);
  if (!type) return std::nullopt;
  switch (*type) {
    case messages::MessageType::kCameraImage:
      return UtimeAs<eyeloop_msgs::camera_image_t>(buffer);
    case messages::MessageType::kRobotState:
      return UtimeAs<eyeloop_msgs::robot_state_t>(buffer);
    case messages::MessageType::kVelocityCommand:
      return UtimeAs<eyeloop_msgs::velocity_command_t>(buffer);
    case messages::MessageType::kServoStatus:
      return UtimeAs<eyeloop_msgs::servo_status_t>(buffer);
    case messages::MessageType::kTagDetections:
      return UtimeAs<eyeloop_msgs::tag_detections_t>(buffer);
    case messages::MessageType::kHandEyeEstimate:
      return UtimeAs<eyeloop_msgs::handeye_estimate_t>(buffer);
    case messages::MessageType::kCameraInfo:
      return UtimeAs<eyeloop_msgs::camera_info_t>(buffer);
  }
  return std::nullopt;
}

}  // namespace

LcmRecorder::LcmRecorder(lcm::LCM& lcm, const std::string& path, RecordTimestamp timestamp)
    : lcm_(lcm), log_(std::make_unique<lcm::LogFile>(path, "w")), timestamp_(timestamp) {
  if (!log_->good()) throw InputError(path + ": cannot be opened for writing");
  subscription_ = lcm_.subscribe(".*", &LcmRecorder::Handle, this);
}

LcmRecorder::~LcmRecorder() {
  if (subscription_ != nullptr) lcm_.unsubscribe(subscription_);
}

void LcmRecorder::Flush() { std::fflush(log_->getFilePtr()); }

void LcmRecorder::Handle(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
  std::int64_t timestamp = buffer->recv_utime;
  if (timestamp_ == RecordTimestamp::kMessageUtime) {
    const std::optional<std::int64_t> utime = MessageUtime(*buffer);
    if (utime) {
      timestamp = *utime;
    } else if (any_written_) {
      timestamp = last_timestamp_;
    }
  }
  if (any_written_) timestamp = std::max(timestamp, last_timestamp_);
  lcm::LogEvent event;
  event.eventnum = 0;  // numbered by LogFile
  event.timestamp = timestamp;
  event.channel = channel;
  event.datalen = static_cast<std::int32_t>(buffer->data_size);
  event.data = buffer->data;
  if (log_->writeEvent(&event) != 0) {
    ++write_failures_;
    return;
  }
  last_timestamp_ = timestamp;
  any_written_ = true;
  ++events_written_;
}

}  // namespace eyeloop::recording
