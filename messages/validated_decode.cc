#include "messages/validated_decode.h"

#include "core/input_error.h"
#include "core/internal_error.h"
#include "core/pose.h"
#include "messages/camera_info_message.h"
#include "messages/channels.h"

#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace eyeloop::messages {
namespace {

// Reads the big-endian fields of one message in order, never past its end.
class Walker {
 public:
  Walker(MessageType type, const void* data, std::size_t size)
      : type_(ToString(type)), data_(static_cast<const unsigned char*>(data)), size_(size) {}

  // The next `bytes` (1, 2, 4 or 8) as a signed big-endian integer; none past the end.
  std::optional<std::int64_t> Integer(int bytes) {
    if (remaining() < static_cast<std::size_t>(bytes)) return std::nullopt;
    std::uint64_t value = 0;
    for (int i = 0; i < bytes; ++i) value = (value << 8) | data_[position_++];
    const int shift = 64 - 8 * bytes;
    return static_cast<std::int64_t>(value << shift) >> shift;  // sign-extended
  }
  bool Skip(std::size_t bytes) {
    if (remaining() < bytes) return false;
    position_ += bytes;
    return true;
  }
  std::size_t remaining() const { return size_ - position_; }
  std::size_t position() const { return position_; }
  const unsigned char* here() const { return data_ + position_; }

  Rejection Reject(RejectionKind kind, const std::string& what) const {
    return {kind, std::string(type_) + ": " + what};
  }
  Rejection Truncated(const char* field) const {
    return Reject(RejectionKind::kTruncated, "the message (" + std::to_string(size_) +
                                                 " bytes) ends before its field " + field);
  }

 private:
  const char* type_;
  const unsigned char* data_;
  std::size_t size_;
  std::size_t position_ = 0;
};

// The fixed-size fields of a message, in order: each an element size (bytes) and a count.
struct Field {
  const char* name;
  std::size_t bytes;
};

std::optional<Rejection> SkipFields(Walker& walker, std::initializer_list<Field> fields) {
  for (const Field& field : fields) {
    if (!walker.Skip(field.bytes)) return walker.Truncated(field.name);
  }
  return std::nullopt;
}

// An int32 count or size field, read and checked against [0, limit]; sets `value`.
std::optional<Rejection> ReadCount(Walker& walker, const char* name, std::int64_t limit,
                                   std::int64_t* value) {
  const std::optional<std::int64_t> read = walker.Integer(4);
  if (!read) return walker.Truncated(name);
  *value = *read;
  if (*read < 0) {
    return walker.Reject(RejectionKind::kSizeField,
                         std::string(name) + " " + std::to_string(*read) + " is negative");
  }
  if (*read > limit) {
    return walker.Reject(RejectionKind::kTooLarge, std::string(name) + " " + std::to_string(*read) +
                                                       " is above the limit " +
                                                       std::to_string(limit));
  }
  return std::nullopt;
}

// An array of `count` elements of `bytes` each (count already bounded by its limit).
std::optional<Rejection> SkipArray(Walker& walker, const char* name, std::int64_t count,
                                   std::size_t bytes) {
  if (!walker.Skip(static_cast<std::size_t>(count) * bytes)) return walker.Truncated(name);
  return std::nullopt;
}

std::optional<Rejection> SkipString(Walker& walker, const char* name) {
  std::int64_t length = 0;
  if (auto rejection = ReadCount(walker, name, kMaxStringBytes, &length)) return rejection;
  if (length == 0) {
    return walker.Reject(RejectionKind::kSizeField,
                         std::string(name) + ": length 0 (it counts the terminating NUL)");
  }
  if (walker.remaining() < static_cast<std::size_t>(length)) return walker.Truncated(name);
  // Exactly one NUL, at the end: lcm-gen's encoder counts a string up to its first NUL, so one
  // inside would not survive a re-encode (the fuzzer's finding).
  const void* nul = std::memchr(walker.here(), '\0', static_cast<std::size_t>(length));
  if (nul != walker.here() + length - 1) {
    return walker.Reject(RejectionKind::kSizeField, std::string(name) + ": its " +
                                                        std::to_string(length) +
                                                        " bytes do not end with their only NUL");
  }
  walker.Skip(static_cast<std::size_t>(length));
  return std::nullopt;
}

std::optional<Rejection> WalkCameraImage(Walker& walker) {
  if (auto rejection = SkipFields(walker, {{"version", 2}, {"utime", 8}, {"seq", 8}})) {
    return rejection;
  }
  if (auto rejection = SkipString(walker, "session_id")) return rejection;
  std::int64_t side[2];
  const char* names[2] = {"width", "height"};
  for (int i = 0; i < 2; ++i) {
    const std::optional<std::int64_t> read = walker.Integer(4);
    if (!read) return walker.Truncated(names[i]);
    side[i] = *read;
  }
  for (int i = 0; i < 2; ++i) {
    const std::string value = std::string(names[i]) + " " + std::to_string(side[i]);
    if (side[i] > kMaxImageSide) {
      return walker.Reject(RejectionKind::kTooLarge,
                           value + " is above the limit " + std::to_string(kMaxImageSide));
    }
    if (side[i] < kMinImageSide) {
      return walker.Reject(RejectionKind::kTooSmall,
                           value + " is below the minimum " + std::to_string(kMinImageSide));
    }
  }
  const std::optional<std::int64_t> format = walker.Integer(1);
  if (!format) return walker.Truncated("pixel_format");
  std::int64_t bytes_per_pixel = 0;
  if (*format == eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8) {
    bytes_per_pixel = 1;
  } else if (*format == eyeloop_msgs::camera_image_t::PIXEL_FORMAT_RGB8) {
    bytes_per_pixel = 3;
  } else {
    return walker.Reject(RejectionKind::kOutOfRange,
                         "pixel_format " + std::to_string(*format) + " is not GRAY8 or RGB8");
  }
  const std::optional<std::int64_t> row_stride = walker.Integer(4);
  if (!row_stride) return walker.Truncated("row_stride");
  const std::int64_t row_bytes = side[0] * bytes_per_pixel;
  if (*row_stride < row_bytes || *row_stride > 3 * kMaxImageSide) {
    return walker.Reject(RejectionKind::kSizeField,
                         "row_stride " + std::to_string(*row_stride) + " is not in [" +
                             std::to_string(row_bytes) + ", " + std::to_string(3 * kMaxImageSide) +
                             "] (width x bytes per pixel, the largest row)");
  }
  const std::optional<std::int64_t> size = walker.Integer(4);
  if (!size) return walker.Truncated("size");
  if (*size != *row_stride * side[1]) {
    return walker.Reject(RejectionKind::kSizeField, "size " + std::to_string(*size) +
                                                        " is not row_stride x height = " +
                                                        std::to_string(*row_stride * side[1]));
  }
  return SkipArray(walker, "data", *size, 1);
}

std::optional<Rejection> WalkRobotState(Walker& walker) {
  if (auto rejection = SkipFields(walker, {{"version", 2}, {"utime", 8}, {"seq", 8}})) {
    return rejection;
  }
  if (auto rejection = SkipString(walker, "session_id")) return rejection;
  if (auto rejection = SkipString(walker, "commander_session_id")) return rejection;
  std::int64_t joints = 0;
  if (auto rejection = ReadCount(walker, "num_joints", kMaxJoints, &joints)) return rejection;
  if (auto rejection = SkipArray(walker, "joint_position", joints, 8)) return rejection;
  if (auto rejection = SkipArray(walker, "joint_velocity", joints, 8)) return rejection;
  if (auto rejection =
          SkipFields(walker, {{"fMe_translation", 3 * 8}, {"fMe_quaternion_wxyz", 4 * 8}})) {
    return rejection;
  }
  return SkipString(walker, "fault");
}

std::optional<Rejection> WalkVelocityCommand(Walker& walker) {
  if (auto rejection = SkipFields(walker, {{"version", 2}, {"utime", 8}, {"seq", 8}})) {
    return rejection;
  }
  if (auto rejection = SkipString(walker, "session_id")) return rejection;
  return SkipFields(walker,
                    {{"frame", 1}, {"linear_velocity", 3 * 8}, {"angular_velocity", 3 * 8}});
}

std::optional<Rejection> WalkServoStatus(Walker& walker) {
  if (auto rejection = SkipFields(walker, {{"version", 2},
                                           {"utime", 8},
                                           {"iteration", 8},
                                           {"error_norm", 8},
                                           {"task_rank", 4},
                                           {"state", 1}})) {
    return rejection;
  }
  return SkipString(walker, "goal_name");
}

std::optional<Rejection> WalkTagDetections(Walker& walker) {
  if (auto rejection = SkipFields(walker, {{"version", 2}, {"utime", 8}, {"image_seq", 8}})) {
    return rejection;
  }
  std::int64_t count = 0;
  if (auto rejection = ReadCount(walker, "count", kMaxTagDetections, &count)) return rejection;
  if (auto rejection = SkipArray(walker, "tag_id", count, 4)) return rejection;
  if (auto rejection = SkipArray(walker, "corners_px", count, 8 * 8)) return rejection;
  if (auto rejection = SkipArray(walker, "cMo_translation", count, 3 * 8)) return rejection;
  return SkipArray(walker, "cMo_quaternion_wxyz", count, 4 * 8);
}

std::optional<Rejection> WalkHandEyeEstimate(Walker& walker) {
  return SkipFields(walker, {{"version", 2},
                             {"utime", 8},
                             {"eMc_translation", 3 * 8},
                             {"eMc_quaternion_wxyz", 4 * 8},
                             {"free_translation_axis", 3 * 8},
                             {"covariance", 36 * 8},
                             {"observability", 1},
                             {"motions_used", 4},
                             {"scale", 8},
                             {"scale_observable", 1}});
}

std::optional<Rejection> WalkCameraInfo(Walker& walker) {
  if (auto rejection = SkipFields(walker, {{"version", 2}, {"utime", 8}})) return rejection;
  if (auto rejection = SkipString(walker, "session_id")) return rejection;
  return SkipFields(walker, {{"width", 4},
                             {"height", 4},
                             {"px", 8},
                             {"py", 8},
                             {"u0", 8},
                             {"v0", 8},
                             {"distortion_model", 1},
                             {"distortion", 12 * 8}});
}

std::int64_t Fingerprint(MessageType type) {
  switch (type) {
    case MessageType::kCameraImage:
      return eyeloop_msgs::camera_image_t::getHash();
    case MessageType::kRobotState:
      return eyeloop_msgs::robot_state_t::getHash();
    case MessageType::kVelocityCommand:
      return eyeloop_msgs::velocity_command_t::getHash();
    case MessageType::kServoStatus:
      return eyeloop_msgs::servo_status_t::getHash();
    case MessageType::kTagDetections:
      return eyeloop_msgs::tag_detections_t::getHash();
    case MessageType::kHandEyeEstimate:
      return eyeloop_msgs::handeye_estimate_t::getHash();
    case MessageType::kCameraInfo:
      return eyeloop_msgs::camera_info_t::getHash();
  }
  return 0;
}

template <typename Message>
constexpr MessageType TypeOf();
template <>
constexpr MessageType TypeOf<eyeloop_msgs::camera_image_t>() {
  return MessageType::kCameraImage;
}
template <>
constexpr MessageType TypeOf<eyeloop_msgs::robot_state_t>() {
  return MessageType::kRobotState;
}
template <>
constexpr MessageType TypeOf<eyeloop_msgs::velocity_command_t>() {
  return MessageType::kVelocityCommand;
}
template <>
constexpr MessageType TypeOf<eyeloop_msgs::servo_status_t>() {
  return MessageType::kServoStatus;
}
template <>
constexpr MessageType TypeOf<eyeloop_msgs::tag_detections_t>() {
  return MessageType::kTagDetections;
}
template <>
constexpr MessageType TypeOf<eyeloop_msgs::handeye_estimate_t>() {
  return MessageType::kHandEyeEstimate;
}

template <>
constexpr MessageType TypeOf<eyeloop_msgs::camera_info_t>() {
  return MessageType::kCameraInfo;
}

// A number for a reason, short ("1e+300", not 300 digits).
std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

// The contents' checks, on a decoded message of a sound structure.
class ContentCheck {
 public:
  explicit ContentCheck(MessageType type) : type_(ToString(type)) {}

  void Version(int version, int current) {
    if (!rejection_ && version != current) {
      Fail(RejectionKind::kVersion,
           "version " + std::to_string(version) + ", this build reads " + std::to_string(current));
    }
  }
  void Finite(const char* name, const double* values, std::size_t count) {
    for (std::size_t i = 0; i < count && !rejection_; ++i) {
      if (!std::isfinite(values[i])) {
        Fail(RejectionKind::kNotFinite,
             std::string(name) + "[" + std::to_string(i) + "] is " + Number(values[i]));
      }
    }
  }
  // `what` makes the reason, only for a refusal (valid messages cost no text).
  template <typename What>
  void Range(bool within, What&& what) {
    if (!rejection_ && !within) Fail(RejectionKind::kOutOfRange, what());
  }
  // A rigid transform aMb from its translation (m) and unit quaternion (w, x, y, z).
  void Pose(const char* name, const double* translation, const double* wxyz) {
    const std::string prefix(name);
    Finite((prefix + "_translation").c_str(), translation, 3);
    Finite((prefix + "_quaternion_wxyz").c_str(), wxyz, 4);
    for (int i = 0; i < 3; ++i) {
      Range(std::abs(translation[i]) <= kMaxTranslationM, [&] {
        return prefix + "_translation[" + std::to_string(i) + "] " + Number(translation[i]) +
               " m is beyond " + Number(kMaxTranslationM) + " m";
      });
    }
    if (rejection_) return;
    double squared = 0.0;
    for (int i = 0; i < 4; ++i) squared += wxyz[i] * wxyz[i];
    const double norm = std::sqrt(squared);
    Range(std::abs(norm - 1.0) <= kQuaternionNormTolerance, [&] {
      return prefix + "_quaternion_wxyz has norm " + Number(norm) + " (expected 1 within " +
             Number(kQuaternionNormTolerance) + ")";
    });
  }
  const std::optional<Rejection>& rejection() const { return rejection_; }

 private:
  void Fail(RejectionKind kind, const std::string& what) {
    rejection_ = Rejection{kind, std::string(type_) + ": " + what};
  }
  const char* type_;
  std::optional<Rejection> rejection_;
};

std::optional<Rejection> CheckContents(const eyeloop_msgs::camera_image_t& message) {
  ContentCheck check(MessageType::kCameraImage);
  check.Version(message.version, eyeloop_msgs::camera_image_t::CURRENT_VERSION);
  check.Range(!message.session_id.empty(), [] { return std::string("session_id is empty"); });
  return check.rejection();  // the sizes were checked with the structure
}

std::optional<Rejection> CheckContents(const eyeloop_msgs::robot_state_t& message) {
  ContentCheck check(MessageType::kRobotState);
  check.Version(message.version, eyeloop_msgs::robot_state_t::CURRENT_VERSION);
  check.Finite("joint_position", message.joint_position.data(), message.joint_position.size());
  check.Finite("joint_velocity", message.joint_velocity.data(), message.joint_velocity.size());
  check.Pose("fMe", message.fMe_translation, message.fMe_quaternion_wxyz);
  check.Range(!message.session_id.empty(), [] { return std::string("session_id is empty"); });
  return check.rejection();
}

std::optional<Rejection> CheckContents(const eyeloop_msgs::velocity_command_t& message) {
  using Type = eyeloop_msgs::velocity_command_t;
  ContentCheck check(MessageType::kVelocityCommand);
  check.Version(message.version, Type::CURRENT_VERSION);
  check.Finite("linear_velocity", message.linear_velocity, 3);
  check.Finite("angular_velocity", message.angular_velocity, 3);
  check.Range(message.frame == Type::FRAME_END_EFFECTOR || message.frame == Type::FRAME_CAMERA,
              [&] {
                return "frame " + std::to_string(message.frame) +
                       " is not FRAME_END_EFFECTOR or FRAME_CAMERA";
              });
  return check.rejection();
}

std::optional<Rejection> CheckContents(const eyeloop_msgs::servo_status_t& message) {
  using Type = eyeloop_msgs::servo_status_t;
  ContentCheck check(MessageType::kServoStatus);
  check.Version(message.version, Type::CURRENT_VERSION);
  check.Finite("error_norm", &message.error_norm, 1);
  check.Range(message.error_norm >= 0.0,
              [&] { return "error_norm " + Number(message.error_norm) + " is negative"; });
  check.Range(message.task_rank >= 0 && message.task_rank <= 6, [&] {
    return "task_rank " + std::to_string(message.task_rank) + " is not in [0, 6]";
  });
  check.Range(message.state >= Type::STATE_IDLE && message.state <= Type::STATE_FAILED,
              [&] { return "state " + std::to_string(message.state) + " is not a STATE_*"; });
  return check.rejection();
}

std::optional<Rejection> CheckContents(const eyeloop_msgs::tag_detections_t& message) {
  ContentCheck check(MessageType::kTagDetections);
  check.Version(message.version, eyeloop_msgs::tag_detections_t::CURRENT_VERSION);
  for (int k = 0; k < message.count && !check.rejection(); ++k) {
    check.Finite("corners_px", message.corners_px[k].data(), 8);
    check.Pose("cMo", message.cMo_translation[k].data(), message.cMo_quaternion_wxyz[k].data());
  }
  return check.rejection();
}

std::optional<Rejection> CheckContents(const eyeloop_msgs::handeye_estimate_t& message) {
  using Type = eyeloop_msgs::handeye_estimate_t;
  ContentCheck check(MessageType::kHandEyeEstimate);
  check.Version(message.version, Type::CURRENT_VERSION);
  check.Pose("eMc", message.eMc_translation, message.eMc_quaternion_wxyz);
  check.Finite("free_translation_axis", message.free_translation_axis, 3);
  check.Finite("covariance", message.covariance, 36);
  check.Finite("scale", &message.scale, 1);
  check.Range(message.observability >= Type::OBSERVABILITY_FULL &&
                  message.observability <= Type::OBSERVABILITY_UNOBSERVABLE,
              [&] {
                return "observability " + std::to_string(message.observability) +
                       " is not an OBSERVABILITY_*";
              });
  check.Range(message.motions_used >= 0, [&] {
    return "motions_used " + std::to_string(message.motions_used) + " is negative";
  });
  check.Range(message.scale > 0.0,
              [&] { return "scale " + Number(message.scale) + " is not > 0"; });
  return check.rejection();
}

std::optional<Rejection> CheckContents(const eyeloop_msgs::camera_info_t& message) {
  ContentCheck check(MessageType::kCameraInfo);
  check.Version(message.version, eyeloop_msgs::camera_info_t::CURRENT_VERSION);
  check.Range(!message.session_id.empty(), [] { return std::string("session_id is empty"); });
  if (check.rejection()) return check.rejection();
  // The camera model's own checks (vision::ValidateIntrinsics: finite values, focal lengths and
  // principal point in range, a lens that inverts over the whole image).
  try {
    IntrinsicsOfCameraInfo(message);
  } catch (const InputError& error) {
    return Rejection{RejectionKind::kOutOfRange, std::string("camera_info_t: ") + error.what()};
  }
  return std::nullopt;
}

}  // namespace

const char* ToString(MessageType type) {
  switch (type) {
    case MessageType::kCameraImage:
      return "camera_image_t";
    case MessageType::kRobotState:
      return "robot_state_t";
    case MessageType::kVelocityCommand:
      return "velocity_command_t";
    case MessageType::kServoStatus:
      return "servo_status_t";
    case MessageType::kTagDetections:
      return "tag_detections_t";
    case MessageType::kHandEyeEstimate:
      return "handeye_estimate_t";
    case MessageType::kCameraInfo:
      return "camera_info_t";
  }
  return "unknown";
}

const char* ToString(RejectionKind kind) {
  switch (kind) {
    case RejectionKind::kFingerprint:
      return "fingerprint";
    case RejectionKind::kTruncated:
      return "truncated";
    case RejectionKind::kTrailingBytes:
      return "trailing_bytes";
    case RejectionKind::kSizeField:
      return "size_field";
    case RejectionKind::kTooLarge:
      return "too_large";
    case RejectionKind::kTooSmall:
      return "too_small";
    case RejectionKind::kVersion:
      return "version";
    case RejectionKind::kNotFinite:
      return "not_finite";
    case RejectionKind::kOutOfRange:
      return "out_of_range";
    case RejectionKind::kForeignSession:
      return "foreign_session";
    case RejectionKind::kReplayed:
      return "replayed";
  }
  return "unknown";
}

std::optional<MessageType> TypeOfFingerprint(const void* data, std::size_t size) {
  Walker walker(MessageType::kCameraImage, data, size);
  const std::optional<std::int64_t> fingerprint = walker.Integer(8);
  if (!fingerprint) return std::nullopt;
  for (int k = 0; k < kMessageTypeCount; ++k) {
    const auto type = static_cast<MessageType>(k);
    if (*fingerprint == Fingerprint(type)) return type;
  }
  return std::nullopt;
}

std::optional<MessageType> ChannelType(const std::string& channel) {
  if (channel == kCameraImageChannel) return MessageType::kCameraImage;
  if (channel == kRobotStateChannel) return MessageType::kRobotState;
  if (channel == kVelocityCommandChannel) return MessageType::kVelocityCommand;
  if (channel == kServoStatusChannel) return MessageType::kServoStatus;
  if (channel == kTagDetectionsChannel) return MessageType::kTagDetections;
  if (channel == kHandEyeEstimateChannel) return MessageType::kHandEyeEstimate;
  if (channel == kCameraInfoChannel) return MessageType::kCameraInfo;
  return std::nullopt;
}

std::optional<Rejection> CheckEncoding(MessageType type, const void* data, std::size_t size) {
  Walker walker(type, data, size);
  if (size > static_cast<std::size_t>(INT_MAX)) {
    // lcm-gen's decoders take an int length; no valid message comes near.
    return walker.Reject(RejectionKind::kTooLarge,
                         "the message has " + std::to_string(size) + " bytes");
  }
  const std::optional<std::int64_t> fingerprint = walker.Integer(8);
  if (!fingerprint) return walker.Truncated("fingerprint");
  if (*fingerprint != Fingerprint(type)) {
    const std::optional<MessageType> actual = TypeOfFingerprint(data, size);
    return walker.Reject(RejectionKind::kFingerprint,
                         actual ? std::string("the message is a ") + ToString(*actual)
                                : std::string("the fingerprint is of no eyeloop_msgs type"));
  }
  std::optional<Rejection> rejection;
  switch (type) {
    case MessageType::kCameraImage:
      rejection = WalkCameraImage(walker);
      break;
    case MessageType::kRobotState:
      rejection = WalkRobotState(walker);
      break;
    case MessageType::kVelocityCommand:
      rejection = WalkVelocityCommand(walker);
      break;
    case MessageType::kServoStatus:
      rejection = WalkServoStatus(walker);
      break;
    case MessageType::kTagDetections:
      rejection = WalkTagDetections(walker);
      break;
    case MessageType::kHandEyeEstimate:
      rejection = WalkHandEyeEstimate(walker);
      break;
    case MessageType::kCameraInfo:
      rejection = WalkCameraInfo(walker);
      break;
  }
  if (rejection) return rejection;
  if (walker.remaining() != 0) {
    return walker.Reject(RejectionKind::kTrailingBytes, std::to_string(walker.remaining()) +
                                                            " bytes after its last field (of " +
                                                            std::to_string(size) + ")");
  }
  return std::nullopt;
}

template <typename Message>
Decoded<Message> DecodeWellFormed(const void* data, std::size_t size) {
  Decoded<Message> decoded;
  if (std::optional<Rejection> rejection = CheckEncoding(TypeOf<Message>(), data, size)) {
    decoded.rejection = std::move(*rejection);
    return decoded;
  }
  Message message;
  const int length = static_cast<int>(size);
  // CheckEncoding walked these very fields: a decoder that disagrees is a bug of this file.
  EYELOOP_DEMAND(message.decode(data, 0, length) == length);
  decoded.message = std::move(message);
  return decoded;
}

template <typename Message>
Decoded<Message> DecodeValid(const void* data, std::size_t size) {
  Decoded<Message> decoded = DecodeWellFormed<Message>(data, size);
  if (!decoded) return decoded;
  if (std::optional<Rejection> rejection = CheckContents(*decoded.message)) {
    decoded.message.reset();
    decoded.rejection = std::move(*rejection);
  }
  return decoded;
}

#define EYELOOP_INSTANTIATE_DECODE(Message)                                      \
  template Decoded<Message> DecodeWellFormed<Message>(const void*, std::size_t); \
  template Decoded<Message> DecodeValid<Message>(const void*, std::size_t);
EYELOOP_INSTANTIATE_DECODE(eyeloop_msgs::camera_image_t)
EYELOOP_INSTANTIATE_DECODE(eyeloop_msgs::robot_state_t)
EYELOOP_INSTANTIATE_DECODE(eyeloop_msgs::velocity_command_t)
EYELOOP_INSTANTIATE_DECODE(eyeloop_msgs::servo_status_t)
EYELOOP_INSTANTIATE_DECODE(eyeloop_msgs::tag_detections_t)
EYELOOP_INSTANTIATE_DECODE(eyeloop_msgs::handeye_estimate_t)
EYELOOP_INSTANTIATE_DECODE(eyeloop_msgs::camera_info_t)
#undef EYELOOP_INSTANTIATE_DECODE

void DropCounts::Add(const std::string& channel, RejectionKind kind) {
  auto [entry, inserted] = by_channel_.try_emplace(channel);
  if (inserted) entry->second.fill(0);
  ++entry->second[static_cast<int>(kind)];
  ++total_;
}

long DropCounts::count(const std::string& channel, RejectionKind kind) const {
  const auto entry = by_channel_.find(channel);
  return entry == by_channel_.end() ? 0 : entry->second[static_cast<int>(kind)];
}

}  // namespace eyeloop::messages
