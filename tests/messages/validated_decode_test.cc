// The validated decoding of received LCM bytes: every message kind the black-box tester found
// fatal is refused with its kind before anything is allocated, and every valid message (the
// control: real encodes) passes.
#include "messages/validated_decode.h"

#include "messages/channels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace eyeloop::messages {
namespace {

using Bytes = std::vector<unsigned char>;

template <typename Message>
Bytes Encode(const Message& message) {
  Bytes bytes(static_cast<std::size_t>(message.getEncodedSize()));
  EXPECT_EQ(message.encode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  return bytes;
}

// Overwrites the big-endian int32 at `offset`.
void PutInt32(Bytes* bytes, std::size_t offset, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  for (int i = 0; i < 4; ++i) (*bytes)[offset + i] = static_cast<unsigned char>(u >> (24 - 8 * i));
}

// Byte offsets of fields after the 8-byte fingerprint (version int16, utime, seq int64).
constexpr std::size_t kAfterSeq = 8 + 2 + 8 + 8;
// After Image()'s session_id "camera-1" (length and 9 bytes).
constexpr std::size_t kImageWidth = kAfterSeq + 4 + 9, kImageHeight = kImageWidth + 4,
                      kImageSize = kImageWidth + 4 + 4 + 1 + 4;
// After RobotState()'s session_id "robot-1" (length and 8 bytes) and empty commander_session_id
// (length and its NUL).
constexpr std::size_t kNumJoints = kAfterSeq + 4 + 8 + 4 + 1;
constexpr std::size_t kDetectionCount = kAfterSeq;

eyeloop_msgs::camera_image_t Image(int width, int height) {
  eyeloop_msgs::camera_image_t image;
  image.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
  image.utime = 1'000'000;
  image.seq = 1;
  image.session_id = "camera-1";
  image.width = width;
  image.height = height;
  image.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
  image.row_stride = width;
  image.size = width * height;
  image.data.assign(static_cast<std::size_t>(image.size), 128);
  return image;
}

eyeloop_msgs::robot_state_t RobotState() {
  eyeloop_msgs::robot_state_t state;
  state.version = eyeloop_msgs::robot_state_t::CURRENT_VERSION;
  state.utime = 1'000'000;
  state.seq = 1;
  state.session_id = "robot-1";
  state.num_joints = 6;
  state.joint_position.assign(6, 0.1);
  state.joint_velocity.assign(6, 0.0);
  const double t[3] = {0.4, 0.1, 0.6};
  const double q[4] = {0.0, 1.0, 0.0, 0.0};
  for (int i = 0; i < 3; ++i) state.fMe_translation[i] = t[i];
  for (int i = 0; i < 4; ++i) state.fMe_quaternion_wxyz[i] = q[i];
  return state;
}

eyeloop_msgs::velocity_command_t Command() {
  eyeloop_msgs::velocity_command_t command;
  command.version = eyeloop_msgs::velocity_command_t::CURRENT_VERSION;
  command.utime = 1'000'000;
  command.seq = 3;
  command.session_id = "servo-1";
  command.frame = eyeloop_msgs::velocity_command_t::FRAME_END_EFFECTOR;
  for (int i = 0; i < 3; ++i) {
    command.linear_velocity[i] = 0.01;
    command.angular_velocity[i] = -0.02;
  }
  return command;
}

eyeloop_msgs::servo_status_t Status() {
  eyeloop_msgs::servo_status_t status;
  status.version = eyeloop_msgs::servo_status_t::CURRENT_VERSION;
  status.utime = 1'000'000;
  status.iteration = 7;
  status.error_norm = 0.01;
  status.task_rank = 6;
  status.state = eyeloop_msgs::servo_status_t::STATE_SERVOING;
  status.goal_name = "goal 1";
  return status;
}

eyeloop_msgs::tag_detections_t Detections(int count) {
  eyeloop_msgs::tag_detections_t detections;
  detections.version = eyeloop_msgs::tag_detections_t::CURRENT_VERSION;
  detections.utime = 1'000'000;
  detections.image_seq = 1;
  detections.count = count;
  detections.tag_id.assign(count, 0);
  detections.corners_px.assign(count, std::vector<double>(8, 100.0));
  detections.cMo_translation.assign(count, std::vector<double>{0.0, 0.0, 0.5});
  detections.cMo_quaternion_wxyz.assign(count, std::vector<double>{0.0, 1.0, 0.0, 0.0});
  return detections;
}

eyeloop_msgs::handeye_estimate_t Estimate() {
  eyeloop_msgs::handeye_estimate_t estimate{};
  estimate.version = eyeloop_msgs::handeye_estimate_t::CURRENT_VERSION;
  estimate.utime = 1'000'000;
  estimate.eMc_translation[2] = 0.05;
  estimate.eMc_quaternion_wxyz[0] = 1.0;
  estimate.observability = eyeloop_msgs::handeye_estimate_t::OBSERVABILITY_FULL;
  estimate.motions_used = 4;
  estimate.scale = 1.0;
  estimate.scale_observable = true;
  return estimate;
}

template <typename Message>
::testing::AssertionResult RefusedAs(const Bytes& bytes, RejectionKind kind) {
  const Decoded<Message> decoded = DecodeValid<Message>(bytes.data(), bytes.size());
  if (decoded) return ::testing::AssertionFailure() << "accepted; expected " << ToString(kind);
  if (decoded.rejection.kind != kind) {
    return ::testing::AssertionFailure()
           << "refused as " << ToString(decoded.rejection.kind) << " (" << decoded.rejection.reason
           << "), expected " << ToString(kind);
  }
  return ::testing::AssertionSuccess() << decoded.rejection.reason;
}

template <typename Message>
::testing::AssertionResult Accepted(const Bytes& bytes) {
  const Decoded<Message> decoded = DecodeValid<Message>(bytes.data(), bytes.size());
  if (decoded) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "refused as " << ToString(decoded.rejection.kind) << ": " << decoded.rejection.reason;
}

// The control of every test below: real encodes pass, and decode to what was encoded.
TEST(ValidatedDecodeTest, ValidMessagesOfEveryTypePass) {
  EXPECT_TRUE(Accepted<eyeloop_msgs::camera_image_t>(Encode(Image(640, 480))));
  EXPECT_TRUE(Accepted<eyeloop_msgs::camera_image_t>(Encode(Image(kMinImageSide, kMinImageSide))));
  EXPECT_TRUE(Accepted<eyeloop_msgs::robot_state_t>(Encode(RobotState())));
  EXPECT_TRUE(Accepted<eyeloop_msgs::velocity_command_t>(Encode(Command())));
  EXPECT_TRUE(Accepted<eyeloop_msgs::servo_status_t>(Encode(Status())));
  EXPECT_TRUE(Accepted<eyeloop_msgs::tag_detections_t>(Encode(Detections(0))));
  EXPECT_TRUE(Accepted<eyeloop_msgs::tag_detections_t>(Encode(Detections(3))));
  EXPECT_TRUE(Accepted<eyeloop_msgs::handeye_estimate_t>(Encode(Estimate())));
  const Bytes state = Encode(RobotState());
  const auto decoded = DecodeValid<eyeloop_msgs::robot_state_t>(state.data(), state.size());
  ASSERT_TRUE(decoded);
  EXPECT_EQ(decoded.message->joint_position, RobotState().joint_position);
  EXPECT_EQ(decoded.message->fMe_translation[2], 0.6);
}

TEST(ValidatedDecodeTest, ARobotStateClaiming2To31JointsIsTooLarge) {
  Bytes bytes = Encode(RobotState());
  PutInt32(&bytes, kNumJoints, std::numeric_limits<std::int32_t>::max());
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(bytes, RejectionKind::kTooLarge));
  PutInt32(&bytes, kNumJoints, kMaxJoints + 1);
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(bytes, RejectionKind::kTooLarge));
}

TEST(ValidatedDecodeTest, NegativeCountsAreSizeFields) {
  Bytes state = Encode(RobotState());
  PutInt32(&state, kNumJoints, -1);
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(state, RejectionKind::kSizeField));
  Bytes detections = Encode(Detections(2));
  PutInt32(&detections, kDetectionCount, -5);
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::tag_detections_t>(detections, RejectionKind::kSizeField));
  Bytes image = Encode(Image(64, 32));
  PutInt32(&image, kImageSize, -64);
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::camera_image_t>(image, RejectionKind::kSizeField));
}

TEST(ValidatedDecodeTest, AnImageWhoseSizeIsNotRowStrideTimesHeightIsASizeField) {
  Bytes bytes = Encode(Image(64, 32));
  PutInt32(&bytes, kImageSize, std::numeric_limits<std::int32_t>::max());
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::camera_image_t>(bytes, RejectionKind::kSizeField));
}

TEST(ValidatedDecodeTest, ImagesBelowTheMinimumOrAboveTheMaximumSideAreRefused) {
  EXPECT_TRUE(
      RefusedAs<eyeloop_msgs::camera_image_t>(Encode(Image(640, 2)), RejectionKind::kTooSmall));
  EXPECT_TRUE(
      RefusedAs<eyeloop_msgs::camera_image_t>(Encode(Image(1, 1)), RejectionKind::kTooSmall));
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::camera_image_t>(Encode(Image(kMinImageSide - 1, 480)),
                                                      RejectionKind::kTooSmall));
  // A header claiming a 5000 x 5000 image: refused before its (absent) pixels are looked for.
  Bytes bytes = Encode(Image(64, 32));
  PutInt32(&bytes, kImageWidth, kMaxImageSide + 1);
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::camera_image_t>(bytes, RejectionKind::kTooLarge));
  PutInt32(&bytes, kImageWidth, 64);
  PutInt32(&bytes, kImageHeight, std::numeric_limits<std::int32_t>::max());
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::camera_image_t>(bytes, RejectionKind::kTooLarge));
}

TEST(ValidatedDecodeTest, ShortAndLongMessagesAreTruncatedOrHaveTrailingBytes) {
  for (const Bytes& valid : {Encode(Image(64, 32)), Encode(RobotState()), Encode(Command())}) {
    for (const std::size_t cut : {std::size_t{4}, std::size_t{12}, valid.size() - 1}) {
      const Bytes truncated(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(cut));
      const std::optional<MessageType> type = TypeOfFingerprint(valid.data(), valid.size());
      ASSERT_TRUE(type);
      const std::optional<Rejection> rejection =
          CheckEncoding(*type, truncated.data(), truncated.size());
      ASSERT_TRUE(rejection) << "cut at " << cut;
      EXPECT_EQ(rejection->kind, RejectionKind::kTruncated) << rejection->reason;
    }
    Bytes longer = valid;
    longer.push_back(0);
    const std::optional<Rejection> rejection =
        CheckEncoding(*TypeOfFingerprint(valid.data(), valid.size()), longer.data(), longer.size());
    ASSERT_TRUE(rejection);
    EXPECT_EQ(rejection->kind, RejectionKind::kTrailingBytes);
  }
  // A robot state whose count is within the limit but whose arrays are not there.
  Bytes state = Encode(RobotState());
  PutInt32(&state, kNumJoints, kMaxJoints);
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(state, RejectionKind::kTruncated));
}

TEST(ValidatedDecodeTest, AMessageOfAnotherTypeIsAFingerprintRefusal) {
  const Bytes command = Encode(Command());
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(command, RejectionKind::kFingerprint));
  const Bytes noise = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::camera_image_t>(noise, RejectionKind::kFingerprint));
  EXPECT_EQ(TypeOfFingerprint(command.data(), command.size()), MessageType::kVelocityCommand);
  EXPECT_FALSE(TypeOfFingerprint(noise.data(), noise.size()));
}

TEST(ValidatedDecodeTest, ARobotStateWithNaNOrAHugeTranslationInFMeIsRefused) {
  eyeloop_msgs::robot_state_t state = RobotState();
  state.fMe_translation[1] = std::nan("");
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(Encode(state), RejectionKind::kNotFinite));
  state = RobotState();
  state.fMe_translation[0] = 1e300;
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(Encode(state), RejectionKind::kOutOfRange));
  state = RobotState();
  state.fMe_quaternion_wxyz[0] = 1e300;
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(Encode(state), RejectionKind::kOutOfRange));
  state = RobotState();
  state.fMe_quaternion_wxyz[1] = 0.5;  // norm 0.5: not a rotation
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(Encode(state), RejectionKind::kOutOfRange));
  state = RobotState();
  state.joint_velocity[3] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(Encode(state), RejectionKind::kNotFinite));
}

TEST(ValidatedDecodeTest, ARobotStateCarriesAFaultOfUpTo255Bytes) {
  eyeloop_msgs::robot_state_t state = RobotState();
  state.fault = std::string(255, 'f');
  const Bytes bytes = Encode(state);
  const Decoded<eyeloop_msgs::robot_state_t> decoded =
      DecodeValid<eyeloop_msgs::robot_state_t>(bytes.data(), bytes.size());
  ASSERT_TRUE(decoded) << decoded.rejection.reason;
  EXPECT_EQ(decoded.message->fault, state.fault);
  state.fault = std::string(256, 'f');
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::robot_state_t>(Encode(state), RejectionKind::kTooLarge));
}

TEST(ValidatedDecodeTest, ContentsOfTheOtherTypesAreChecked) {
  eyeloop_msgs::velocity_command_t command = Command();
  command.angular_velocity[2] = std::nan("");
  EXPECT_TRUE(
      RefusedAs<eyeloop_msgs::velocity_command_t>(Encode(command), RejectionKind::kNotFinite));
  command = Command();
  command.frame = 7;
  EXPECT_TRUE(
      RefusedAs<eyeloop_msgs::velocity_command_t>(Encode(command), RejectionKind::kOutOfRange));
  command = Command();
  command.version = 2;
  EXPECT_TRUE(
      RefusedAs<eyeloop_msgs::velocity_command_t>(Encode(command), RejectionKind::kVersion));
  command = Command();
  command.session_id = std::string(kMaxStringBytes, 'x');  // + its NUL: one byte too many
  EXPECT_TRUE(
      RefusedAs<eyeloop_msgs::velocity_command_t>(Encode(command), RejectionKind::kTooLarge));

  eyeloop_msgs::servo_status_t status = Status();
  status.state = 9;
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::servo_status_t>(Encode(status), RejectionKind::kOutOfRange));

  eyeloop_msgs::tag_detections_t detections = Detections(2);
  detections.cMo_quaternion_wxyz[1][0] = 3.0;
  EXPECT_TRUE(
      RefusedAs<eyeloop_msgs::tag_detections_t>(Encode(detections), RejectionKind::kOutOfRange));
  Bytes many = Encode(Detections(2));
  PutInt32(&many, kDetectionCount, kMaxTagDetections + 1);
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::tag_detections_t>(many, RejectionKind::kTooLarge));

  eyeloop_msgs::handeye_estimate_t estimate = Estimate();
  estimate.covariance[20] = std::nan("");
  EXPECT_TRUE(
      RefusedAs<eyeloop_msgs::handeye_estimate_t>(Encode(estimate), RejectionKind::kNotFinite));
  estimate = Estimate();
  estimate.scale = 0.0;
  EXPECT_TRUE(
      RefusedAs<eyeloop_msgs::handeye_estimate_t>(Encode(estimate), RejectionKind::kOutOfRange));
}

// A string whose byte count does not end at its only NUL.
TEST(ValidatedDecodeTest, AStringNotEndingWithItsNulIsASizeField) {
  Bytes bytes = Encode(Command());
  const std::size_t session_length = kAfterSeq;
  PutInt32(&bytes, session_length, 3);  // "ser" of "servo-1\0": no NUL at its end
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::velocity_command_t>(bytes, RejectionKind::kSizeField));
  PutInt32(&bytes, session_length, 0);
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::velocity_command_t>(bytes, RejectionKind::kSizeField));
  // A NUL inside (found by the fuzzer): lcm-gen would re-encode a shorter string.
  eyeloop_msgs::servo_status_t status = Status();
  Bytes with_nul = Encode(status);
  with_nul[with_nul.size() - 4] = '\0';  // "goal 1\0" -> "goa\0 1\0"
  EXPECT_TRUE(RefusedAs<eyeloop_msgs::servo_status_t>(with_nul, RejectionKind::kSizeField));
}

// The robot's gate judges a command's contents itself: DecodeWellFormed passes a NaN command
// through, DecodeValid does not.
TEST(ValidatedDecodeTest, DecodeWellFormedChecksTheStructureOnly) {
  eyeloop_msgs::velocity_command_t command = Command();
  command.linear_velocity[0] = std::nan("");
  const Bytes bytes = Encode(command);
  EXPECT_TRUE(DecodeWellFormed<eyeloop_msgs::velocity_command_t>(bytes.data(), bytes.size()));
  EXPECT_FALSE(DecodeValid<eyeloop_msgs::velocity_command_t>(bytes.data(), bytes.size()));
  Bytes negative = Encode(Command());
  PutInt32(&negative, kAfterSeq, -1);
  EXPECT_FALSE(
      DecodeWellFormed<eyeloop_msgs::velocity_command_t>(negative.data(), negative.size()));
}

TEST(ValidatedDecodeTest, ChannelsNameTheirTypes) {
  EXPECT_EQ(ChannelType(kCameraImageChannel), MessageType::kCameraImage);
  EXPECT_EQ(ChannelType(kRobotStateChannel), MessageType::kRobotState);
  EXPECT_EQ(ChannelType(kVelocityCommandChannel), MessageType::kVelocityCommand);
  EXPECT_FALSE(ChannelType("ANOTHER_CHANNEL"));
}

TEST(DropCountsTest, CountsByChannelAndKind) {
  DropCounts drops;
  EXPECT_EQ(drops.total(), 0);
  drops.Add("A", RejectionKind::kTooLarge);
  drops.Add("A", RejectionKind::kTooLarge);
  drops.Add("B", RejectionKind::kNotFinite);
  EXPECT_EQ(drops.total(), 3);
  EXPECT_EQ(drops.count("A", RejectionKind::kTooLarge), 2);
  EXPECT_EQ(drops.count("A", RejectionKind::kNotFinite), 0);
  EXPECT_EQ(drops.count("B", RejectionKind::kNotFinite), 1);
  EXPECT_EQ(drops.count("C", RejectionKind::kNotFinite), 0);
  EXPECT_EQ(drops.by_channel().size(), 2u);
}

}  // namespace
}  // namespace eyeloop::messages
