// The LCM types of messages/: every field survives encode/decode, and a message published on
// memq:// reaches a subscriber of the same LCM instance on the documented channel.
#include "messages/channels.h"

#include <gtest/gtest.h>
#include <eyeloop_msgs/camera_image_t.hpp>
#include <eyeloop_msgs/handeye_estimate_t.hpp>
#include <eyeloop_msgs/robot_state_t.hpp>
#include <eyeloop_msgs/servo_status_t.hpp>
#include <eyeloop_msgs/tag_detections_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstring>
#include <vector>

namespace eyeloop::messages {
namespace {

template <typename Message>
Message RoundTrip(const Message& message) {
  std::vector<uint8_t> buffer(message.getEncodedSize());
  EXPECT_EQ(message.encode(buffer.data(), 0, static_cast<int>(buffer.size())),
            static_cast<int>(buffer.size()));
  Message decoded;
  EXPECT_EQ(decoded.decode(buffer.data(), 0, static_cast<int>(buffer.size())),
            static_cast<int>(buffer.size()));
  return decoded;
}

TEST(MessagesTest, RobotStateRoundTrip) {
  eyeloop_msgs::robot_state_t state{};
  state.version = eyeloop_msgs::robot_state_t::CURRENT_VERSION;
  state.utime = 1'700'000'000'123'456;
  state.seq = 42;
  state.session_id = "robot-1";
  state.commander_session_id = "servo-1";
  state.num_joints = 6;
  state.joint_position = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
  state.joint_velocity = {1, 2, 3, 4, 5, 6};
  const double t[3] = {0.5, -0.1, 0.4}, q[4] = {0.5, 0.5, -0.5, 0.5};
  std::memcpy(state.fMe_translation, t, sizeof t);
  std::memcpy(state.fMe_quaternion_wxyz, q, sizeof q);
  state.fault = "joint 3 reached its upper limit";
  const eyeloop_msgs::robot_state_t decoded = RoundTrip(state);
  EXPECT_EQ(decoded.version, 3);
  EXPECT_EQ(decoded.utime, state.utime);
  EXPECT_EQ(decoded.seq, 42);
  EXPECT_EQ(decoded.session_id, "robot-1");
  EXPECT_EQ(decoded.commander_session_id, "servo-1");
  EXPECT_EQ(decoded.joint_position, state.joint_position);
  EXPECT_EQ(decoded.joint_velocity, state.joint_velocity);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(decoded.fMe_translation[i], t[i]);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(decoded.fMe_quaternion_wxyz[i], q[i]);
  EXPECT_EQ(decoded.fault, state.fault);
}

TEST(MessagesTest, VelocityCommandRoundTrip) {
  eyeloop_msgs::velocity_command_t command{};
  command.version = eyeloop_msgs::velocity_command_t::CURRENT_VERSION;
  command.utime = 123;
  command.seq = 7;
  command.session_id = "servo-1234";
  command.frame = eyeloop_msgs::velocity_command_t::FRAME_CAMERA;
  const double v[3] = {0.01, -0.02, 0.03}, w[3] = {-0.1, 0.2, -0.3};
  std::memcpy(command.linear_velocity, v, sizeof v);
  std::memcpy(command.angular_velocity, w, sizeof w);
  const eyeloop_msgs::velocity_command_t decoded = RoundTrip(command);
  EXPECT_EQ(decoded.session_id, "servo-1234");
  EXPECT_EQ(decoded.frame, eyeloop_msgs::velocity_command_t::FRAME_CAMERA);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(decoded.linear_velocity[i], v[i]);
    EXPECT_EQ(decoded.angular_velocity[i], w[i]);
  }
}

TEST(MessagesTest, CameraImageRoundTrip) {
  eyeloop_msgs::camera_image_t image{};
  image.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
  image.width = 4;
  image.height = 3;
  image.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
  image.row_stride = 8;
  image.size = image.row_stride * image.height;
  for (int i = 0; i < image.size; ++i) image.data.push_back(static_cast<uint8_t>(i * 7));
  const eyeloop_msgs::camera_image_t decoded = RoundTrip(image);
  EXPECT_EQ(decoded.width, 4);
  EXPECT_EQ(decoded.row_stride, 8);
  EXPECT_EQ(decoded.data, image.data);
}

TEST(MessagesTest, TagDetectionsRoundTrip) {
  eyeloop_msgs::tag_detections_t detections{};
  detections.version = eyeloop_msgs::tag_detections_t::CURRENT_VERSION;
  detections.count = 2;
  detections.tag_id = {3, 11};
  detections.corners_px = {std::vector<double>(8, 1.5), std::vector<double>(8, 2.5)};
  detections.cMo_translation = {{0, 0, 0.5}, {0.1, 0, 0.6}};
  detections.cMo_quaternion_wxyz = {{1, 0, 0, 0}, {0, 1, 0, 0}};
  const eyeloop_msgs::tag_detections_t decoded = RoundTrip(detections);
  EXPECT_EQ(decoded.tag_id, detections.tag_id);
  EXPECT_EQ(decoded.corners_px, detections.corners_px);
  EXPECT_EQ(decoded.cMo_quaternion_wxyz, detections.cMo_quaternion_wxyz);
}

TEST(MessagesTest, HandEyeEstimateAndServoStatusRoundTrip) {
  eyeloop_msgs::handeye_estimate_t estimate{};
  estimate.version = eyeloop_msgs::handeye_estimate_t::CURRENT_VERSION;
  estimate.observability = eyeloop_msgs::handeye_estimate_t::OBSERVABILITY_TRANSLATION_UP_TO_LINE;
  for (int i = 0; i < 36; ++i) estimate.covariance[i] = i * 1e-6;
  estimate.motions_used = 62;
  estimate.scale = 1.25;
  estimate.scale_observable = true;
  const eyeloop_msgs::handeye_estimate_t decoded = RoundTrip(estimate);
  EXPECT_EQ(decoded.observability, 1);
  EXPECT_EQ(decoded.covariance[35], 35e-6);
  EXPECT_EQ(decoded.motions_used, 62);
  EXPECT_TRUE(decoded.scale_observable);

  eyeloop_msgs::servo_status_t status{};
  status.version = eyeloop_msgs::servo_status_t::CURRENT_VERSION;
  status.utime = 5;
  status.iteration = 9;
  status.error_norm = 0.25;
  status.task_rank = 6;
  status.state = eyeloop_msgs::servo_status_t::STATE_CONVERGED;
  status.goal_name = "goal 2";
  const eyeloop_msgs::servo_status_t decoded_status = RoundTrip(status);
  EXPECT_EQ(decoded_status.state, eyeloop_msgs::servo_status_t::STATE_CONVERGED);
  EXPECT_EQ(decoded_status.goal_name, "goal 2");
}

TEST(MessagesTest, TruncatedBufferIsRejected) {
  eyeloop_msgs::servo_status_t status{};
  status.goal_name = "a goal";
  std::vector<uint8_t> buffer(status.getEncodedSize());
  status.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
  eyeloop_msgs::servo_status_t decoded{};
  EXPECT_LT(decoded.decode(buffer.data(), 0, static_cast<int>(buffer.size()) - 3), 0);
}

struct StateReceiver {
  void Handle(const lcm::ReceiveBuffer*, const std::string& channel,
              const eyeloop_msgs::robot_state_t* message) {
    channels.push_back(channel);
    seqs.push_back(message->seq);
  }
  std::vector<std::string> channels;
  std::vector<int64_t> seqs;
};

TEST(MessagesTest, MemqDeliversOnTheDocumentedChannelInOrder) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  StateReceiver receiver;
  lcm.subscribe(kRobotStateChannel, &StateReceiver::Handle, &receiver);
  for (int64_t seq = 1; seq <= 3; ++seq) {
    eyeloop_msgs::robot_state_t state{};
    state.version = eyeloop_msgs::robot_state_t::CURRENT_VERSION;
    state.seq = seq;
    state.num_joints = 0;
    ASSERT_EQ(lcm.publish(kRobotStateChannel, &state), 0);
  }
  // handleTimeout dispatches one message per call: drain.
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(receiver.seqs.size(), 3u);
  EXPECT_EQ(receiver.seqs, (std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(receiver.channels.front(), "EYELOOP_ROBOT_STATE");
}

}  // namespace
}  // namespace eyeloop::messages
