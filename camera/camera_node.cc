#include "camera/camera_node.h"

#include "core/input_error.h"
#include "messages/camera_info_message.h"
#include "messages/channels.h"
#include "messages/lcm_wait.h"
#include "messages/session_lock.h"

#include <eyeloop_msgs/camera_image_t.hpp>
#include <eyeloop_msgs/servo_status_t.hpp>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <utility>

namespace eyeloop::camera {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t WallUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string Size(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

CameraNode::CameraNode(lcm::LCM& lcm, std::unique_ptr<FrameSource> source,
                       CameraNodeOptions options)
    : lcm_(lcm), source_(std::move(source)), options_(std::move(options)) {
  if (!lcm_.good()) throw InputError("camera node: LCM is not initialized");
  if (!source_) throw InputError("camera node: no frame source");
  if (!(options_.rate_hz >= 0.0 && options_.rate_hz <= 1000.0)) {
    throw InputError("camera node: the rate must be in [0, 1000] Hz");
  }
  if (!(options_.subscriber_wait_s > 0.0 && options_.subscriber_wait_s <= 60.0)) {
    throw InputError("camera node: the subscriber wait must be in (0, 60] s");
  }
  if (options_.max_images < 0) throw InputError("camera node: max_images must be >= 0");
  session_id_ =
      options_.session_id.empty() ? messages::NewSessionId("camera") : options_.session_id;
  if (!source_->Live() && options_.rate_hz == 0.0 && source_->NominalRateHz() == 0.0) {
    subscription_ = lcm_.subscribe(messages::kServoStatusChannel, &CameraNode::HandleStatus, this);
  }
}

CameraNode::~CameraNode() {
  if (subscription_ != nullptr) lcm_.unsubscribe(subscription_);
}

void CameraNode::HandleStatus(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
  const auto decoded =
      messages::DecodeValid<eyeloop_msgs::servo_status_t>(buffer->data, buffer->data_size);
  if (!decoded) {
    drops_.Add(channel, decoded.rejection.kind);
    return;
  }
  // Only the answer to the image waited for counts: a status of another servo, or forged with
  // a far stamp, must not turn the pacing off.
  if (decoded.message->utime == awaited_utime_) answered_ = true;
}

std::optional<std::string> CameraNode::Admit(const vision::GrayImage& image) {
  if (statistics_.width == 0) {
    if (image.width < messages::kMinImageSide || image.height < messages::kMinImageSide ||
        image.width > messages::kMaxImageSide || image.height > messages::kMaxImageSide) {
      return image.name + ": " + Size(image.width, image.height) +
             " is outside the sizes receivers accept (each side in [" +
             std::to_string(messages::kMinImageSide) + ", " +
             std::to_string(messages::kMaxImageSide) + "])";
    }
    if (options_.intrinsics) {
      vision::CameraIntrinsics intrinsics = *options_.intrinsics;
      if (intrinsics.image_width != 0 &&
          (static_cast<int>(intrinsics.image_width) != image.width ||
           static_cast<int>(intrinsics.image_height) != image.height)) {
        throw InputError("the frames are " + Size(image.width, image.height) +
                         " but the intrinsics are for " +
                         Size(static_cast<int>(intrinsics.image_width),
                              static_cast<int>(intrinsics.image_height)) +
                         " images (" + image.name + ")");
      }
      intrinsics.image_width = static_cast<unsigned>(image.width);
      intrinsics.image_height = static_cast<unsigned>(image.height);
      intrinsics_ = vision::ValidateIntrinsics(
          intrinsics, "the intrinsics for " + Size(image.width, image.height) + " frames");
    }
    statistics_.width = image.width;
    statistics_.height = image.height;
    return std::nullopt;
  }
  if (image.width != statistics_.width || image.height != statistics_.height) {
    return image.name + ": " + Size(image.width, image.height) +
           ", but this session's images are " + Size(statistics_.width, statistics_.height);
  }
  return std::nullopt;
}

void CameraNode::PublishInfoIfDue(std::int64_t utime) {
  if (!intrinsics_) return;
  const std::int64_t period_us = std::llround(1e6 * messages::kCameraInfoPeriodS);
  if (statistics_.infos_published > 0 && utime - last_info_utime_ < period_us) return;
  const eyeloop_msgs::camera_info_t info = messages::CameraInfoMessage(
      *intrinsics_, statistics_.width, statistics_.height, session_id_, utime);
  lcm_.publish(messages::kCameraInfoChannel, &info);
  last_info_utime_ = utime;
  ++statistics_.infos_published;
}

void CameraNode::Publish(const vision::GrayImage& image, std::int64_t utime) {
  PublishInfoIfDue(utime);
  eyeloop_msgs::camera_image_t message;
  message.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
  message.utime = utime;
  message.seq = ++seq_;
  message.session_id = session_id_;
  message.width = image.width;
  message.height = image.height;
  message.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
  message.row_stride = image.width;
  message.size = static_cast<std::int32_t>(image.pixels.size());
  message.data = image.pixels;
  lcm_.publish(messages::kCameraImageChannel, &message);
  if (statistics_.published == 0) statistics_.first_utime = utime;
  statistics_.last_utime = utime;
  ++statistics_.published;
}

std::optional<CameraNode::RunEnd> CameraNode::WaitForSubscriber(std::int64_t utime,
                                                                const std::atomic<bool>& stop) {
  const Clock::time_point deadline =
      Clock::now() + std::chrono::microseconds(std::llround(1e6 * options_.subscriber_wait_s));
  awaited_utime_ = utime;
  answered_ = false;
  while (!stop) {
    if (answered_) return std::nullopt;
    const auto left =
        std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now());
    if (left.count() <= 0) {
      ++statistics_.subscriber_timeouts;
      return std::nullopt;
    }
    if (messages::WaitAndHandle(lcm_, std::min(left, std::chrono::microseconds(50'000))) ==
        messages::LcmWait::kFailed) {
      return RunEnd::kLcmFailed;
    }
  }
  return RunEnd::kStopped;
}

CameraNode::RunEnd CameraNode::Run(const std::atomic<bool>& stop,
                                   const std::function<void(const CameraStatistics&)>& progress,
                                   const std::function<void(const std::string&)>& bad_frame) {
  const bool live = source_->Live();
  const double rate_hz =
      live ? source_->NominalRateHz()
           : (options_.rate_hz > 0.0 ? options_.rate_hz : source_->NominalRateHz());
  const bool wait_for_subscriber = subscription_ != nullptr;
  const double period_s = rate_hz > 0.0 ? 1.0 / rate_hz : 0.0;
  Clock::time_point start;  // of a paced replay: when its first frame was ready
  Clock::time_point last_progress = Clock::now();
  long scheduled = 0;  // frames of a paced replay so far (each one's slot)
  while (!stop) {
    if (options_.max_images > 0 && statistics_.published >= options_.max_images) {
      return RunEnd::kMaxImages;
    }
    if (progress && Clock::now() - last_progress >= std::chrono::seconds(1)) {
      last_progress = Clock::now();
      progress(statistics_);
    }
    ReadResult read = source_->Read();
    // A signal during a device's blocking read may end it: that is a stop, not the source's end.
    if (stop) return RunEnd::kStopped;
    if (read.status == ReadStatus::kEnd) return RunEnd::kEndOfSource;
    ++statistics_.frames_read;
    if (read.status == ReadStatus::kBadFrame) {
      ++statistics_.bad_frames;
      if (bad_frame) bad_frame(read.problem);
      continue;
    }
    if (std::optional<std::string> refusal = Admit(read.image)) {
      ++statistics_.bad_frames;
      if (bad_frame) bad_frame(*refusal);
      continue;
    }
    std::int64_t utime = 0;
    if (live) {
      utime = read.capture_utime;
      if (read.driver_stamp) {
        ++statistics_.driver_stamps;
        if (last_driver_stamp_ > 0 && period_s > 0.0) {
          const double gap_periods =
              1e-6 * static_cast<double>(utime - last_driver_stamp_) / period_s;
          if (gap_periods > 1.5) statistics_.dropped += std::lround(gap_periods) - 1;
        }
        last_driver_stamp_ = utime;
      }
      if (period_s > 0.0 && WallUtime() - utime > std::llround(1e6 * period_s)) {
        ++statistics_.late;
      }
    } else if (period_s > 0.0) {
      if (scheduled == 0) start = Clock::now();
      const Clock::time_point due =
          start +
          std::chrono::microseconds(std::llround(1e6 * period_s * static_cast<double>(scheduled)));
      ++scheduled;
      while (!stop && Clock::now() < due) {
        std::this_thread::sleep_for(
            std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(10)));
      }
      if (stop) return RunEnd::kStopped;
      if (Clock::now() - due > std::chrono::microseconds(std::llround(1e6 * period_s))) {
        ++statistics_.late;
      }
      utime = WallUtime();
    } else {
      utime = WallUtime();
    }
    Publish(read.image, utime);
    if (wait_for_subscriber) {
      if (const std::optional<RunEnd> end = WaitForSubscriber(utime, stop)) return *end;
    }
  }
  return RunEnd::kStopped;
}

}  // namespace eyeloop::camera
