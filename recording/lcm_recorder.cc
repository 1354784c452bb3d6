#include "recording/lcm_recorder.h"

#include "core/input_error.h"

#include <eyeloop_msgs/camera_image_t.hpp>
#include <eyeloop_msgs/handeye_estimate_t.hpp>
#include <eyeloop_msgs/robot_state_t.hpp>
#include <eyeloop_msgs/servo_status_t.hpp>
#include <eyeloop_msgs/tag_detections_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>

#include <algorithm>
#include <cstdio>
#include <optional>

namespace eyeloop::recording {
namespace {

// The message's utime when it decodes as `Message` (decode checks the type's fingerprint first,
// so a message of another type is refused after 8 bytes).
template <typename Message>
std::optional<std::int64_t> UtimeAs(const lcm::ReceiveBuffer& buffer) {
  Message message;
  if (message.decode(buffer.data, 0, static_cast<int>(buffer.data_size)) < 0) return std::nullopt;
  return message.utime;
}

std::optional<std::int64_t> MessageUtime(const lcm::ReceiveBuffer& buffer) {
  for (const auto& utime :
       {UtimeAs<eyeloop_msgs::robot_state_t>, UtimeAs<eyeloop_msgs::camera_image_t>,
        UtimeAs<eyeloop_msgs::velocity_command_t>, UtimeAs<eyeloop_msgs::servo_status_t>,
        UtimeAs<eyeloop_msgs::tag_detections_t>, UtimeAs<eyeloop_msgs::handeye_estimate_t>}) {
    if (const std::optional<std::int64_t> value = utime(buffer)) return value;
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
