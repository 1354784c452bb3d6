// eyeloop's camera node: frames from a FrameSource (camera/frame_source.h) published on LCM as
// eyeloop_msgs::camera_image_t (GRAY8) on messages::kCameraImageChannel, with the camera's
// intrinsics as eyeloop_msgs::camera_info_t on messages::kCameraInfoChannel
// (messages/channels.h): what a real camera gives the servo in place of `eyeloop simrobot`'s.
//
// Session: the node's images carry one session id and seq 1, 2, 3, ... (the servo follows one
// camera session, messages/session_lock.h). Stamps (utime, microseconds since the Unix epoch):
// a device's frames carry their capture time (the driver's timestamp when it has one); a
// replayed file's frames the time they are published, which is when the replay "captures"
// them. Pacing:
//  - a device: each frame as soon as the driver delivers it;
//  - a file, at rate_hz (or, for 0, the video's own rate): frame k due k / rate after the first;
//  - image files with rate_hz 0, as fast as the subscriber takes them: each image after the
//    servo's status (messages::kServoStatusChannel) answering the one before it (stamped as
//    it: the servo stamps a status with its image's utime), at most subscriber_wait_s later.
// The intrinsics (when given) are published with the first image and then every
// messages::kCameraInfoPeriodS.
//
// A frame that cannot be decoded, or whose size differs from the session's first frame, or
// that no receiver would accept (a side outside messages::kMinImageSide..kMaxImageSide), is not
// published: it is counted and reported, and the node goes on.
#pragma once

#include "camera/frame_source.h"
#include "messages/validated_decode.h"
#include "vision/camera_intrinsics.h"

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace eyeloop::camera {

struct CameraNodeOptions {
  /// Replay rate of a file source, Hz, in [0, 1000]: 0 takes a video's own rate and, for image
  /// files, waits for the subscriber. Not used for a device (it runs at the driver's rate).
  double rate_hz = 0.0;
  /// The longest wait for the subscriber's answer to an image, s, in (0, 60].
  double subscriber_wait_s = 1.0;
  /// The camera's intrinsics, published as camera_info_t; none publishes none (consumers
  /// cannot then check their model). Their image size, when stated, must be the frames'.
  std::optional<vision::CameraIntrinsics> intrinsics;
  /// The session id of the images; empty: "camera-<pid>-<utime>".
  std::string session_id;
  /// Stop after publishing this many images; 0: all.
  long max_images = 0;
};

/// What the node did. Rates are counted between the first and the last image's utimes.
struct CameraStatistics {
  long frames_read = 0;          ///< frames the source gave, bad ones included
  long published = 0;            ///< images published
  long bad_frames = 0;           ///< frames not published: undecodable, or of another size
  long late = 0;                 ///< published more than one frame period after due (or captured)
  long dropped = 0;              ///< frames a device skipped, from the gaps between its stamps
  long driver_stamps = 0;        ///< images stamped with the driver's capture time
  long infos_published = 0;      ///< camera_info_t messages
  long subscriber_timeouts = 0;  ///< waits for the subscriber that ran out
  std::int64_t first_utime = 0;  ///< of the first image published
  std::int64_t last_utime = 0;   ///< of the last
  int width = 0;                 ///< the session's image size, pixels (0 before the first)
  int height = 0;
  double rate_hz() const {
    return published > 1 && last_utime > first_utime
               ? 1e6 * static_cast<double>(published - 1) /
                     static_cast<double>(last_utime - first_utime)
               : 0.0;
  }
};

class CameraNode {
 public:
  /// `lcm` must outlive the node.
  /// @throws InputError when `lcm` is not good(), the source is null, or an option is out of
  ///         range.
  CameraNode(lcm::LCM& lcm, std::unique_ptr<FrameSource> source, CameraNodeOptions options);
  ~CameraNode();
  CameraNode(const CameraNode&) = delete;
  CameraNode& operator=(const CameraNode&) = delete;

  enum class RunEnd {
    kEndOfSource,  ///< the source has no more frames
    kMaxImages,    ///< max_images were published
    kStopped,      ///< `stop` was set
    kLcmFailed,    ///< LCM cannot receive any more (waiting for the subscriber)
  };

  /// Publishes until one of RunEnd. `progress` is called about once a second, and `bad_frame`
  /// with the reason of each frame not published (both in this thread; the node prints
  /// nothing).
  /// @throws InputError when the first frame disagrees with the intrinsics: another image size
  ///         than theirs, or values that fail vision::ValidateIntrinsics for the frames' size.
  RunEnd Run(const std::atomic<bool>& stop,
             const std::function<void(const CameraStatistics&)>& progress = {},
             const std::function<void(const std::string&)>& bad_frame = {});

  const CameraStatistics& statistics() const { return statistics_; }
  const std::string& session_id() const { return session_id_; }
  const FrameSource& source() const { return *source_; }
  /// Messages on the servo status channel that failed validation (ack mode only).
  const messages::DropCounts& drops() const { return drops_; }

 private:
  // Whether `image` may be published; the reason when not. Fixes the session's size and checks
  // the intrinsics on the first good frame (throws InputError then).
  std::optional<std::string> Admit(const vision::GrayImage& image);
  void Publish(const vision::GrayImage& image, std::int64_t utime);
  void PublishInfoIfDue(std::int64_t utime);
  void HandleStatus(const lcm::ReceiveBuffer* buffer, const std::string& channel);
  // Handles LCM until the subscriber answered `utime` or the wait ran out (none: go on; a
  // timeout counted), or until `stop` or an LCM failure (that end).
  std::optional<RunEnd> WaitForSubscriber(std::int64_t utime, const std::atomic<bool>& stop);

  lcm::LCM& lcm_;
  std::unique_ptr<FrameSource> source_;
  CameraNodeOptions options_;
  std::string session_id_;
  CameraStatistics statistics_;
  messages::DropCounts drops_;
  lcm::Subscription* subscription_ = nullptr;
  std::optional<vision::CameraIntrinsics> intrinsics_;  ///< checked against the frames' size
  std::int64_t seq_ = 0;
  std::int64_t last_info_utime_ = 0;
  std::int64_t last_driver_stamp_ = 0;  ///< of the previous frame stamped by the driver
  std::int64_t awaited_utime_ = -1;     ///< the image whose answer (a status stamped so) is awaited
  bool answered_ = false;               ///< that answer has arrived
};

}  // namespace eyeloop::camera
