// Decoding eyeloop's LCM messages (messages/*.lcm) from bytes received off the network or read
// from a log, without trusting them. lcm-gen's decoders allocate whatever a message's size
// fields say (a robot_state_t claiming 2^31-1 joints asks for 16 GiB; a negative count throws
// from std::vector), so every declared size and count is checked against the received length
// and the limits below BEFORE anything is allocated; only then is the message decoded, and its
// contents checked (finite numbers, unit quaternions, enums in range).
//
// The LCM encoding walked here (LCM's type specification): an 8-byte fingerprint of the type
// (big-endian int64, the generated getHash()), then the fields in their .lcm order, big-endian,
// with no padding: int8/boolean 1 byte, int16 2, int32 4, int64 and double 8; a string is an
// int32 byte count including its terminating NUL, then those bytes; an array `T a[n]` is the n
// elements, n being an earlier int32 field (not repeated in front of the array).
//
// Frames and units are those of the .lcm files: fMe (end-effector e in the robot base f), cMo
// (tag o in the camera c), eMc (camera c on the end-effector e), metres, radians, seconds,
// utime in microseconds.
#pragma once

#include <eyeloop_msgs/camera_image_t.hpp>
#include <eyeloop_msgs/camera_info_t.hpp>
#include <eyeloop_msgs/handeye_estimate_t.hpp>
#include <eyeloop_msgs/robot_state_t.hpp>
#include <eyeloop_msgs/servo_status_t.hpp>
#include <eyeloop_msgs/tag_detections_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace eyeloop::messages {

/// The documented limits of a valid message. An image outside [kMinImageSide, kMaxImageSide]
/// on either side is refused: the detector (ViSP's AprilTag) crashes on images 2 rows high or
/// less, and no camera of this project is larger.
inline constexpr int kMinImageSide = 16;      ///< pixels, both width and height
inline constexpr int kMaxImageSide = 4096;    ///< pixels, both width and height
inline constexpr int kMaxJoints = 16;         ///< robot_state_t::num_joints
inline constexpr int kMaxStringBytes = 256;   ///< a string field, its terminating NUL included
inline constexpr int kMaxTagDetections = 64;  ///< tag_detections_t::count
/// |translation| of a pose (fMe, cMo, eMc), each component, m: no arm or camera reaches further.
inline constexpr double kMaxTranslationM = 100.0;

/// The message types of messages/*.lcm.
enum class MessageType {
  kCameraImage,
  kRobotState,
  kVelocityCommand,
  kServoStatus,
  kTagDetections,
  kHandEyeEstimate,
  kCameraInfo,
};
inline constexpr int kMessageTypeCount = 7;

/// "camera_image_t", "robot_state_t", ...: the .lcm name.
const char* ToString(MessageType type);

/// The type whose fingerprint the first 8 bytes of `data` are; none when too short or unknown.
std::optional<MessageType> TypeOfFingerprint(const void* data, std::size_t size);

/// The type eyeloop publishes on `channel` (messages/channels.h); none for another channel.
std::optional<MessageType> ChannelType(const std::string& channel);

/// Why a message was refused. The names (ToString) are JSON keys of the servo's report.
enum class RejectionKind {
  kFingerprint,    ///< "fingerprint": not a message of the expected type (or not LCM at all)
  kTruncated,      ///< "truncated": shorter than its fields (fixed ones and declared arrays)
  kTrailingBytes,  ///< "trailing_bytes": longer than its fields
  kSizeField,      ///< "size_field": a size or count negative, or inconsistent with the others
  kTooLarge,       ///< "too_large": a size or count above its documented limit
  kTooSmall,       ///< "too_small": an image side below kMinImageSide
  kVersion,        ///< "version": not the CURRENT_VERSION this build knows
  kNotFinite,      ///< "not_finite": a NaN or infinite number
  kOutOfRange,     ///< "out_of_range": an enum, a quaternion norm or a value off its range
  // Given by the receiver's messages::SessionLock, not by decoding:
  kForeignSession,  ///< "foreign_session": a valid message of a sender the node does not follow
  kReplayed,        ///< "replayed": seq not greater than the sender's last accepted one
};
inline constexpr int kRejectionKindCount = 11;

/// "fingerprint", "truncated", "trailing_bytes", "size_field", "too_large", "too_small",
/// "version", "not_finite", "out_of_range", "foreign_session", "replayed".
const char* ToString(RejectionKind kind);

/// A refused message: the kind, and a reason naming the type, the field and the value, e.g.
/// "robot_state_t: num_joints 2147483647 is above the limit 16".
struct Rejection {
  RejectionKind kind = RejectionKind::kFingerprint;
  std::string reason;
};

/// The outcome of a decode: the message, or why there is none.
template <typename Message>
struct Decoded {
  std::optional<Message> message;  ///< set when the bytes passed every check
  Rejection rejection;             ///< meaningful only when `message` is empty
  explicit operator bool() const { return message.has_value(); }
};

/// Checks that `data` (`size` bytes, as received) is a well-formed encoding of `type`: its
/// fingerprint, every size and count against the limits above and the received length, exactly
/// `size` bytes. Allocates nothing that depends on the message. When this returns none,
/// lcm-gen's decode of `type` succeeds on these bytes and allocates less than `size` bytes.
/// Checks no contents (numbers, enums, version).
std::optional<Rejection> CheckEncoding(MessageType type, const void* data, std::size_t size);

/// CheckEncoding, then lcm-gen's decode: a message whose structure is sound, its contents
/// unchecked (the robot's command gate, sim/command_gate.h, judges a command's contents itself).
/// Message: one of the eyeloop_msgs types above.
template <typename Message>
Decoded<Message> DecodeWellFormed(const void* data, std::size_t size);

/// DecodeWellFormed, then the contents:
///  - every type: version == CURRENT_VERSION, every double finite, every string NUL-terminated;
///  - camera_image_t: session_id not empty; width and height in [kMinImageSide, kMaxImageSide],
///    pixel_format GRAY8 or
///    RGB8, width * bytes per pixel <= row_stride <= kMaxImageSide * 3, size == row_stride *
///    height (these checked before decoding);
///  - robot_state_t: num_joints in [0, kMaxJoints] (before decoding); session_id not empty; fMe
///    a rigid transform: |translation| <= kMaxTranslationM per component, quaternion of norm 1
///    within core/pose.h's kQuaternionNormTolerance;
///  - velocity_command_t: frame FRAME_END_EFFECTOR or FRAME_CAMERA;
///  - servo_status_t: state a STATE_*, error_norm >= 0, task_rank in [0, 6];
///  - tag_detections_t: count in [0, kMaxTagDetections] (before decoding); each cMo as fMe;
///  - handeye_estimate_t: eMc as fMe, observability an OBSERVABILITY_*, motions_used >= 0,
///    scale > 0;
///  - camera_info_t: session_id not empty; the intrinsics pass vision::ValidateIntrinsics for
///    an image of width x height (messages/camera_info_message.h), which must be in
///    [kMinImageSide, kMaxImageSide].
template <typename Message>
Decoded<Message> DecodeValid(const void* data, std::size_t size);

/// Messages refused, counted by channel and kind.
class DropCounts {
 public:
  using KindCounts = std::array<long, kRejectionKindCount>;

  void Add(const std::string& channel, RejectionKind kind);
  long total() const { return total_; }
  long count(const std::string& channel, RejectionKind kind) const;
  /// The channels with at least one drop, each with its counts indexed by RejectionKind.
  const std::map<std::string, KindCounts>& by_channel() const { return by_channel_; }

 private:
  std::map<std::string, KindCounts> by_channel_;
  long total_ = 0;
};

}  // namespace eyeloop::messages
