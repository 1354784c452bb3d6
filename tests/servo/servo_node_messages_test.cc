// What the servo node does with what arrives over LCM: each malformed message the black-box
// tester sent (a robot state claiming 2^31-1 joints or a negative count, NaN or 1e300 in fMe,
// an image whose size claims 2^31-1 bytes, images 640x2 and 1x1 that crash AprilTag) is dropped
// and counted by channel and kind, and the node goes on: the controls are the valid messages
// sent after each, which it handles. Robot states are followed from one robot session at a time
// (another robot's, an arm obeying another servo, replays: refused and counted). And its Run loop:
// a signal is not an LCM failure, and a stop commands zero velocity.
#include "servo/servo_node.h"

#include "core/input_error.h"
#include "messages/channels.h"
#include "messages/lcm_wait.h"
#include "vision/camera_intrinsics.h"

#include <gtest/gtest.h>
#include <eyeloop_msgs/camera_image_t.hpp>
#include <eyeloop_msgs/robot_state_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <thread>
#include <vector>

namespace eyeloop::servo {
namespace {

using messages::RejectionKind;
using Bytes = std::vector<unsigned char>;

ServoNodeOptions NodeOptions() {
  ServoNodeOptions options;
  options.intrinsics = vision::MakeIntrinsicsWithoutDistortion(600.0, 600.0, 320.0, 240.0);
  options.mission = {Goal{"goal", Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 0.5))}};
  options.session_id = "test-session";
  // One state or image takes a free session lock here (the session tests set the real counts).
  options.robot_session_takeover_states = 1;
  options.camera_session_takeover_images = 1;
  return options;
}

eyeloop_msgs::robot_state_t RobotState(std::int64_t utime) {
  eyeloop_msgs::robot_state_t state;
  state.version = eyeloop_msgs::robot_state_t::CURRENT_VERSION;
  state.utime = utime;
  state.seq = utime;
  state.session_id = "robot-1";
  state.num_joints = 6;
  state.joint_position.assign(6, 0.0);
  state.joint_velocity.assign(6, 0.0);
  for (double& t : state.fMe_translation) t = 0.3;
  state.fMe_quaternion_wxyz[0] = 1.0;
  for (int i = 1; i < 4; ++i) state.fMe_quaternion_wxyz[i] = 0.0;
  return state;
}

eyeloop_msgs::camera_image_t Image(std::int64_t utime, int width, int height) {
  eyeloop_msgs::camera_image_t image;
  image.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
  image.utime = utime;
  image.seq = utime;
  image.session_id = "camera-1";
  image.width = width;
  image.height = height;
  image.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
  image.row_stride = width;
  image.size = width * height;
  image.data.assign(static_cast<std::size_t>(image.size), 90);  // no tag in it
  return image;
}

template <typename Message>
Bytes Encode(const Message& message) {
  Bytes bytes(static_cast<std::size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

void PutInt32(Bytes* bytes, std::size_t offset, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  for (int i = 0; i < 4; ++i) (*bytes)[offset + i] = static_cast<unsigned char>(u >> (24 - 8 * i));
}
// robot_state_t::num_joints: after the fingerprint, version, utime, seq, session_id "robot-1"
// (length and 8 bytes) and an empty commander_session_id (length and its NUL).
constexpr std::size_t kNumJoints = 8 + 2 + 8 + 8 + 4 + 8 + 4 + 1;
// camera_image_t::size: after the fingerprint, version, utime, seq, session_id "camera-1" (length
// and 9 bytes), width, height, pixel_format and row_stride.
constexpr std::size_t kImageSize = 8 + 2 + 8 + 8 + 4 + 9 + 13;

struct Commands {
  std::vector<eyeloop_msgs::velocity_command_t> received;
  void Handle(const lcm::ReceiveBuffer*, const std::string&,
              const eyeloop_msgs::velocity_command_t* command) {
    received.push_back(*command);
  }
};

class ServoNodeMessagesTest : public ::testing::Test {
 protected:
  void Publish(const char* channel, const Bytes& bytes) {
    lcm_.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
    messages::HandlePending(lcm_);
  }
  lcm::LCM lcm_{"memq://"};
  ServoNode node_{lcm_, NodeOptions()};
};

TEST_F(ServoNodeMessagesTest, MalformedRobotStatesAreDroppedAndCountedAndTheNodeGoesOn) {
  const char* channel = messages::kRobotStateChannel;
  Bytes huge = Encode(RobotState(1'000'000));
  PutInt32(&huge, kNumJoints, std::numeric_limits<std::int32_t>::max());
  Bytes negative = Encode(RobotState(1'000'000));
  PutInt32(&negative, kNumJoints, -3);
  eyeloop_msgs::robot_state_t nan_state = RobotState(1'000'000);
  nan_state.fMe_translation[0] = std::nan("");
  eyeloop_msgs::robot_state_t far_state = RobotState(1'000'000);
  far_state.fMe_translation[2] = 1e300;
  eyeloop_msgs::robot_state_t bad_quaternion = RobotState(1'000'000);
  bad_quaternion.fMe_quaternion_wxyz[3] = 1e300;
  std::int64_t utime = 1'000'000;
  for (const Bytes& bad :
       {huge, negative, Encode(nan_state), Encode(far_state), Encode(bad_quaternion)}) {
    Publish(channel, bad);
    Publish(channel, Encode(RobotState(utime += 5000)));  // the control: accepted
  }
  const messages::DropCounts& drops = node_.drops();
  EXPECT_EQ(drops.total(), 5);
  EXPECT_EQ(drops.count(channel, RejectionKind::kTooLarge), 1);
  EXPECT_EQ(drops.count(channel, RejectionKind::kSizeField), 1);
  EXPECT_EQ(drops.count(channel, RejectionKind::kNotFinite), 1);
  EXPECT_EQ(drops.count(channel, RejectionKind::kOutOfRange), 2);
  EXPECT_EQ(node_.counters().robot_states, 5);
}

eyeloop_msgs::robot_state_t StateOf(const std::string& session, std::int64_t seq,
                                    const std::string& commander = "") {
  eyeloop_msgs::robot_state_t state = RobotState(1'000'000 + 5000 * seq);
  state.session_id = session;
  state.seq = seq;
  state.commander_session_id = commander;
  return state;
}

TEST_F(ServoNodeMessagesTest, StatesOfAnotherRobotOrOutOfOrderAreRefusedWhileTheRobotIsAlive) {
  const char* channel = messages::kRobotStateChannel;
  Publish(channel, Encode(StateOf("robot-1", 1)));
  Publish(channel, Encode(StateOf("robot-2", 1)));                     // another robot, idle
  Publish(channel, Encode(StateOf("robot-2", 2, "servo-elsewhere")));  // another servo's arm
  Publish(channel, Encode(StateOf("robot-1", 1)));                     // a replay
  Publish(channel, Encode(StateOf("robot-1", 2)));
  // An arm that obeys another servo is refused even from the robot followed.
  Publish(channel, Encode(StateOf("robot-1", 3, "servo-elsewhere")));
  Publish(channel, Encode(StateOf("robot-1", 4, "test-session")));  // obeys this node
  const messages::DropCounts& drops = node_.drops();
  EXPECT_EQ(drops.count(channel, RejectionKind::kForeignSession), 3);
  EXPECT_EQ(drops.count(channel, RejectionKind::kReplayed), 1);
  EXPECT_EQ(drops.total(), 4);
  EXPECT_EQ(node_.counters().robot_states, 3);
  EXPECT_EQ(node_.robot_session(), "robot-1");
  EXPECT_EQ(node_.robot_sessions_followed(), 1);
}

TEST_F(ServoNodeMessagesTest, AnArmObeyingThisServoTakesOverAtOnce) {
  const char* channel = messages::kRobotStateChannel;
  Publish(channel, Encode(StateOf("intruder", 1)));  // first on the group: followed
  Publish(channel, Encode(StateOf("robot-1", 1, "test-session")));
  Publish(channel, Encode(StateOf("intruder", 2)));
  EXPECT_EQ(node_.robot_session(), "robot-1");
  EXPECT_EQ(node_.drops().count(channel, RejectionKind::kForeignSession), 1);
  EXPECT_EQ(node_.robot_sessions_followed(), 2);
}

TEST(ServoNodeRobotSessionTest, ARestartedRobotIsFollowedOnceTheOldSessionWentSilent) {
  lcm::LCM lcm("memq://");
  ServoNodeOptions options = NodeOptions();
  options.robot_session_release_s = 0.05;
  options.robot_session_takeover_states = 10;
  ServoNode node(lcm, options);
  const auto publish = [&lcm](const eyeloop_msgs::robot_state_t& state) {
    lcm.publish(messages::kRobotStateChannel, &state);
    messages::HandlePending(lcm);
  };
  for (std::int64_t seq = 1; seq <= 10; ++seq)
    publish(StateOf("robot-1", seq));  // the 10th takes it
  publish(StateOf("robot-2", 1));
  EXPECT_EQ(node.robot_session(), "robot-1");
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  EXPECT_EQ(node.robot_session(), "");
  // Followed from its tenth state in a row numbered one by one; the idle intruder never is.
  for (std::int64_t seq = 2; seq <= 11; ++seq) {
    publish(StateOf("intruder", 100 * seq));
    publish(StateOf("robot-2", seq));
  }
  EXPECT_EQ(node.robot_session(), "robot-2");
  EXPECT_EQ(node.robot_sessions_followed(), 2);
  EXPECT_EQ(node.counters().robot_states, 2);
  EXPECT_EQ(node.drops().count(messages::kRobotStateChannel, RejectionKind::kForeignSession),
            9 + 1 + 10 + 9);
}

TEST(ServoNodeRobotSessionTest, TheReleaseTimeIsChecked) {
  lcm::LCM lcm("memq://");
  ServoNodeOptions options = NodeOptions();
  for (const double bad : {0.0, -1.0, std::nan(""), 1e9}) {
    options.robot_session_release_s = bad;
    EXPECT_THROW(ServoNode(lcm, options), InputError) << bad;
  }
  options = NodeOptions();
  for (const int bad : {0, -1, 1001}) {
    options.robot_session_takeover_states = bad;
    EXPECT_THROW(ServoNode(lcm, options), InputError) << bad;
  }
}

TEST_F(ServoNodeMessagesTest, MalformedImagesAreDroppedBeforeTheDetectorAndTheNodeGoesOn) {
  const char* channel = messages::kCameraImageChannel;
  std::vector<std::string> dropped;
  node_.OnDrop([&](const std::string& on, const messages::Rejection& rejection) {
    EXPECT_EQ(on, channel);
    dropped.push_back(rejection.reason);
  });
  Bytes claims_2gb = Encode(Image(1'000'000, 64, 32));
  PutInt32(&claims_2gb, kImageSize, std::numeric_limits<std::int32_t>::max());
  std::int64_t utime = 1'000'000;
  Publish(messages::kRobotStateChannel, Encode(RobotState(utime)));
  for (const Bytes& bad : {claims_2gb, Encode(Image(utime, 640, 2)), Encode(Image(utime, 1, 1))}) {
    Publish(channel, bad);
    utime += 33'000;
    Publish(messages::kRobotStateChannel, Encode(RobotState(utime)));
    Publish(channel, Encode(Image(utime + 1000, 640, 480)));  // the control: handled
  }
  EXPECT_EQ(node_.drops().count(channel, RejectionKind::kSizeField), 1);
  EXPECT_EQ(node_.drops().count(channel, RejectionKind::kTooSmall), 2);
  ASSERT_EQ(dropped.size(), 3u);
  EXPECT_NE(dropped[1].find("height 2"), std::string::npos) << dropped[1];
  EXPECT_EQ(node_.counters().images, 3);
  EXPECT_EQ(node_.counters().not_detected, 3);
}

// Run goes on through signals (SIGUSR1 here, as the Ctrl-C that sets the stop flag does before
// the flag is seen), and once stopped commands a zero twist in the session, after the commands
// it made. The control: the command before the stop, answering an image, is there too.
TEST_F(ServoNodeMessagesTest, RunGoesOnThroughSignalsAndAStopCommandsZeroVelocity) {
  Commands commands;
  lcm_.subscribe(messages::kVelocityCommandChannel, &Commands::Handle, &commands);
  Publish(messages::kRobotStateChannel, Encode(RobotState(1'000'000)));
  Publish(messages::kCameraImageChannel, Encode(Image(1'001'000, 640, 480)));
  ASSERT_EQ(commands.received.size(), 1u) << "the image with a recent robot state is answered";

  struct sigaction handler {};
  handler.sa_handler = [](int) {};
  sigemptyset(&handler.sa_mask);
  struct sigaction previous {};
  ASSERT_EQ(sigaction(SIGUSR1, &handler, &previous), 0);
  std::atomic<bool> stop{false};
  ServoNode::RunResult result = ServoNode::RunResult::kMissionComplete;
  std::thread runner([&] { result = node_.Run(stop, 0.2, 0.0); });
  for (int k = 0; k < 5; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    pthread_kill(runner.native_handle(), SIGUSR1);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  stop = true;
  runner.join();
  sigaction(SIGUSR1, &previous, nullptr);
  EXPECT_EQ(result, ServoNode::RunResult::kStopped);
  messages::HandlePending(lcm_);
  ASSERT_EQ(commands.received.size(), 2u);
  const eyeloop_msgs::velocity_command_t& zero = commands.received.back();
  EXPECT_EQ(zero.seq, commands.received.front().seq + 1);
  EXPECT_EQ(zero.session_id, "test-session");
  EXPECT_GE(zero.utime, commands.received.front().utime);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(zero.linear_velocity[i], 0.0);
    EXPECT_EQ(zero.angular_velocity[i], 0.0);
  }
}

TEST_F(ServoNodeMessagesTest, AFaultOfTheFollowedRobotEndsTheRunWithAZeroCommandAndNoOther) {
  Commands commands;
  lcm_.subscribe(messages::kVelocityCommandChannel, &Commands::Handle, &commands);
  Publish(messages::kRobotStateChannel, Encode(RobotState(1'000'000)));
  Publish(messages::kCameraImageChannel, Encode(Image(1'001'000, 640, 480)));
  ASSERT_EQ(commands.received.size(), 1u);
  // Another robot's fault is not this one's.
  eyeloop_msgs::robot_state_t other = StateOf("robot-2", 1);
  other.fault = "joint 2 reached its lower limit";
  Publish(messages::kRobotStateChannel, Encode(other));
  EXPECT_EQ(node_.robot_fault(), "");
  eyeloop_msgs::robot_state_t faulted = RobotState(1'002'000);
  faulted.fault = std::string("joint 3 reached its upper limit\n\x1b[2J");
  Publish(messages::kRobotStateChannel, Encode(faulted));
  EXPECT_EQ(node_.robot_fault(),
            "robot session robot-1: joint 3 reached its upper limit\\x0A\\x1B[2J");
  Publish(messages::kCameraImageChannel, Encode(Image(1'003'000, 640, 480)));
  EXPECT_EQ(commands.received.size(), 1u) << "no command after the fault";
  std::atomic<bool> stop{false};
  EXPECT_EQ(node_.Run(stop, 0.2, 5.0), ServoNode::RunResult::kRobotFault);
  messages::HandlePending(lcm_);
  ASSERT_EQ(commands.received.size(), 2u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(commands.received.back().linear_velocity[i], 0.0);
    EXPECT_EQ(commands.received.back().angular_velocity[i], 0.0);
  }
}

}  // namespace
}  // namespace eyeloop::servo
