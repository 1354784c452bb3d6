// SimRobotNode on memq://: the rates in simulated time, the images (size, and the tag seen at
// the true pose), commands over LCM, the lockstep protocol in process and in RunLockstep,
// determinism, and a short real-time run.
#include "sim/sim_robot_node.h"

#include "calib/input_error.h"
#include "messages/channels.h"
#include "vision/apriltag_estimator.h"
#include "vision/camera_intrinsics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace eyeloop::sim {
namespace {

using Command = eyeloop_msgs::velocity_command_t;
using Image = eyeloop_msgs::camera_image_t;
using State = eyeloop_msgs::robot_state_t;

void Drain(lcm::LCM& lcm) {
  while (lcm.handleTimeout(0) > 0) {
  }
}

// Records what the node publishes.
struct Recorder {
  void OnState(const lcm::ReceiveBuffer*, const std::string&, const State* state) {
    std::lock_guard<std::mutex> lock(mutex);
    states.push_back(*state);
  }
  void OnImage(const lcm::ReceiveBuffer*, const std::string&, const Image* image) {
    std::lock_guard<std::mutex> lock(mutex);
    images.push_back(*image);
  }
  std::mutex mutex;
  std::vector<State> states;
  std::vector<Image> images;
};

// A stand-in for the servo: answers each image with a command stamped at the image's utime plus
// `processing_us`, turning slowly about the optical axis.
struct FakeServo {
  explicit FakeServo(lcm::LCM& lcm) : lcm(lcm) {}
  void OnImage(const lcm::ReceiveBuffer*, const std::string&, const Image* image) {
    if (on_image) on_image(*image);
    Command command{};
    command.version = Command::CURRENT_VERSION;
    command.utime = image->utime + processing_us;
    command.seq = ++seq;
    command.session_id = "fake-servo";
    command.frame = Command::FRAME_CAMERA;
    command.linear_velocity[0] = 0.01;
    command.angular_velocity[2] = 0.1;
    lcm.publish(messages::kVelocityCommandChannel, &command);
  }
  lcm::LCM& lcm;
  int64_t processing_us = 5000;
  int64_t seq = 0;
  std::function<void(const Image&)> on_image;
};

SimRobotOptions FastOptions() {
  SimRobotOptions options;
  options.camera.samples_per_pixel = 1;
  return options;
}

TEST(SimRobotNodeTest, PublishesStatesAt200HzAndImagesAt30HzOfSimulatedTime) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  Recorder recorder;
  lcm.subscribe(messages::kRobotStateChannel, &Recorder::OnState, &recorder);
  lcm.subscribe(messages::kCameraImageChannel, &Recorder::OnImage, &recorder);
  SimRobotNode node(lcm, FastOptions());
  const int64_t start = node.robot().now_utime();
  // 31 images: the ones at 0 s and 1 s and the 29 between.
  for (int k = 0; k <= 30; ++k) {
    node.AdvanceToNextImage();
    Drain(lcm);
  }
  ASSERT_EQ(node.robot().now_utime(), start + 1'000'000);
  int states_in_first_second = 0, images_in_first_second = 0;
  for (const State& state : recorder.states)
    states_in_first_second += state.utime < start + 1'000'000;
  for (const Image& image : recorder.images)
    images_in_first_second += image.utime < start + 1'000'000;
  EXPECT_EQ(states_in_first_second, 200);
  EXPECT_EQ(images_in_first_second, 30);
  for (size_t k = 0; k < recorder.states.size(); ++k) {
    EXPECT_EQ(recorder.states[k].seq, static_cast<int64_t>(k) + 1);
    EXPECT_EQ(recorder.states[k].utime, start + 5000 * static_cast<int64_t>(k));
  }
  // Each image at the first physics step (1 ms) at or after k / 30 s.
  for (size_t k = 0; k < recorder.images.size(); ++k) {
    const double due_us = static_cast<double>(k) * 1e6 / 30.0;
    EXPECT_EQ(recorder.images[k].utime,
              start + static_cast<int64_t>(std::ceil(due_us / 1000.0)) * 1000)
        << "image " << k;
  }
  EXPECT_EQ(node.states_published(), static_cast<int64_t>(recorder.states.size()));
  EXPECT_EQ(node.images_published(), 31);
}

TEST(SimRobotNodeTest, ImageAtHomeDecodesAndShowsTheTagAtTheTruePose) {
  lcm::LCM lcm("memq://");
  Recorder recorder;
  lcm.subscribe(messages::kCameraImageChannel, &Recorder::OnImage, &recorder);
  SimRobotOptions options;  // default camera: 16 rays per pixel, noise 2 grey levels
  SimRobotNode node(lcm, options);
  node.AdvanceToNextImage();
  Drain(lcm);
  ASSERT_EQ(recorder.images.size(), 1u);
  const Image& message = recorder.images[0];
  ASSERT_EQ(message.width, 640);
  ASSERT_EQ(message.height, 480);
  ASSERT_EQ(message.row_stride, 640);
  ASSERT_EQ(message.size, 640 * 480);
  ASSERT_EQ(message.data.size(), 640u * 480u);
  vision::GrayImage image;
  image.width = message.width;
  image.height = message.height;
  image.pixels = message.data;
  image.name = "sim image";
  vision::AprilTagOptions tag;
  tag.tag_size_m = options.camera.tag_size_m;
  const vision::TargetObservation observation = vision::EstimateAprilTagPose(
      image,
      vision::MakeIntrinsicsWithoutDistortion(options.camera.px, options.camera.py,
                                              options.camera.u0, options.camera.v0),
      tag);
  ASSERT_TRUE(observation.detected) << observation.reason;
  const Eigen::Isometry3d cMo = node.robot().TruecMo();
  const double translation_error_m = (observation.cMo.translation() - cMo.translation()).norm();
  const double rotation_error_rad =
      Eigen::AngleAxisd(observation.cMo.linear() * cMo.linear().transpose()).angle();
  std::printf("tag at home: translation error %.3f mm, rotation error %.3f deg\n",
              1e3 * translation_error_m, rotation_error_rad * 180.0 / M_PI);
  EXPECT_LT(translation_error_m, 3e-3);
  EXPECT_LT(rotation_error_rad, 1.0 * M_PI / 180.0);
}

TEST(SimRobotNodeTest, CommandsOverLcmMoveTheArmAndBadOnesAreCounted) {
  lcm::LCM lcm("memq://");
  SimRobotNode node(lcm, FastOptions());
  const Vector6d q0 = node.robot().TrueJoints();

  // Bytes that are no velocity command, and a NaN command: refused, counted, no motion.
  const char garbage[] = "not a velocity command";
  lcm.publish(messages::kVelocityCommandChannel, garbage, sizeof garbage);
  Command nan{};
  nan.version = Command::CURRENT_VERSION;
  nan.utime = node.robot().now_utime();
  nan.seq = 1;
  nan.session_id = "x";
  nan.linear_velocity[2] = std::numeric_limits<double>::quiet_NaN();
  lcm.publish(messages::kVelocityCommandChannel, &nan);
  Drain(lcm);
  for (int k = 0; k < 5; ++k) {
    node.AdvanceToNextImage();
    Drain(lcm);
  }
  EXPECT_EQ(node.robot().gate().refused(RefusalReason::kMalformed), 1);
  EXPECT_EQ(node.robot().gate().refused(RefusalReason::kNonFinite), 1);
  EXPECT_TRUE(node.robot().TrueJoints() == q0);

  FakeServo servo(lcm);
  lcm.subscribe(messages::kCameraImageChannel, &FakeServo::OnImage, &servo);
  for (int k = 0; k < 10; ++k) {
    node.AdvanceToNextImage();
    Drain(lcm);
  }
  EXPECT_EQ(node.robot().gate().accepted(), 10);
  EXPECT_GT((node.robot().TrueJoints() - q0).norm(), 1e-3);
  EXPECT_TRUE(node.robot().IsMoving());
  EXPECT_EQ(node.last_accepted_command_utime(), node.robot().now_utime() + servo.processing_us);
}

// Two lockstep runs with the same options and the same servo publish identical messages.
TEST(SimRobotNodeTest, LockstepRunsAreDeterministic) {
  auto run = [](std::vector<State>* states, std::vector<Image>* images) {
    lcm::LCM lcm("memq://");
    Recorder recorder;
    lcm.subscribe(messages::kRobotStateChannel, &Recorder::OnState, &recorder);
    lcm.subscribe(messages::kCameraImageChannel, &Recorder::OnImage, &recorder);
    FakeServo servo(lcm);
    lcm.subscribe(messages::kCameraImageChannel, &FakeServo::OnImage, &servo);
    SimRobotNode node(lcm, FastOptions());
    for (int k = 0; k < 15; ++k) {
      node.AdvanceToNextImage();
      Drain(lcm);
    }
    *states = recorder.states;
    *images = recorder.images;
  };
  std::vector<State> states_a, states_b;
  std::vector<Image> images_a, images_b;
  run(&states_a, &images_a);
  run(&states_b, &images_b);
  ASSERT_EQ(states_a.size(), states_b.size());
  ASSERT_EQ(images_a.size(), 15u);
  ASSERT_EQ(images_b.size(), 15u);
  for (size_t k = 0; k < states_a.size(); ++k) {
    EXPECT_EQ(states_a[k].utime, states_b[k].utime);
    EXPECT_EQ(states_a[k].joint_position, states_b[k].joint_position) << "state " << k;
    EXPECT_EQ(states_a[k].joint_velocity, states_b[k].joint_velocity) << "state " << k;
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(states_a[k].fMe_translation[i], states_b[k].fMe_translation[i]);
  }
  for (size_t k = 0; k < images_a.size(); ++k) {
    EXPECT_EQ(images_a[k].data, images_b[k].data) << "image " << k;
  }
  // The servo did move the arm: the runs are identical, not trivially still.
  EXPECT_NE(states_a.front().fMe_translation[0], states_a.back().fMe_translation[0]);
}

// RunLockstep publishes the next image only once the command answering the previous one has
// been accepted (the servo's handler runs inside RunLockstep's handling, on memq).
TEST(SimRobotNodeTest, RunLockstepWaitsForTheAnswerToEachImage) {
  lcm::LCM lcm("memq://");
  SimRobotNode node(lcm, FastOptions());
  FakeServo servo(lcm);
  std::vector<int64_t> accepted_before_image;
  std::atomic<int> images{0};
  servo.on_image = [&](const Image&) {
    accepted_before_image.push_back(node.robot().gate().accepted());
    ++images;
  };
  lcm.subscribe(messages::kCameraImageChannel, &FakeServo::OnImage, &servo);
  std::atomic<bool> stop{false};
  // A long max_wait_s: if the node did not see the answers, this test would take minutes.
  std::thread runner([&] { node.RunLockstep(stop, 60.0); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (images < 20 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stop = true;
  runner.join();
  ASSERT_GE(accepted_before_image.size(), 20u);
  for (size_t k = 0; k < accepted_before_image.size(); ++k) {
    EXPECT_EQ(accepted_before_image[k], static_cast<int64_t>(k)) << "image " << k;
  }
  EXPECT_EQ(node.robot().watchdog_stops(), 0);
}

TEST(SimRobotNodeTest, RunLockstepGoesOnWithoutAServo) {
  lcm::LCM lcm("memq://");
  SimRobotNode node(lcm, FastOptions());
  std::atomic<bool> stop{false};
  std::thread runner([&] { node.RunLockstep(stop, 0.01); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (node.images_published() < 5 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stop = true;
  runner.join();
  EXPECT_GE(node.images_published(), 5);
  EXPECT_EQ(node.robot().gate().accepted(), 0);
}

TEST(SimRobotNodeTest, InvalidArgumentsAreRefused) {
  lcm::LCM lcm("memq://");
  SimRobotNode node(lcm, FastOptions());
  const std::atomic<bool> stop{true};
  EXPECT_THROW(node.RunRealTime(stop, 0), InputError);
  EXPECT_THROW(node.RunLockstep(stop, 0.0), InputError);
  lcm::LCM bad("no-such-provider://");
  EXPECT_THROW(SimRobotNode(bad, FastOptions()), InputError);
}

// A measurement more than a test: the figures belong to a benchmark; the assertion is loose.
TEST(SimRobotNodeTest, RealTimeRunMeetsTheRates) {
  lcm::LCM lcm("memq://");
  Recorder recorder;
  lcm.subscribe(messages::kRobotStateChannel, &Recorder::OnState, &recorder);
  lcm.subscribe(messages::kCameraImageChannel, &Recorder::OnImage, &recorder);
  FakeServo servo(lcm);
  servo.processing_us = 2000;
  lcm.subscribe(messages::kCameraImageChannel, &FakeServo::OnImage, &servo);
  SimRobotNode node(lcm);  // the default camera: 640x480, 16 rays per pixel
  std::atomic<bool> stop{false};
  RealTimeStatistics statistics;
  std::thread runner([&] { statistics = node.RunRealTime(stop); });
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  stop = true;
  runner.join();
  Drain(lcm);  // what was published after the node's last handling
  std::printf(
      "real time: %.3f s, states %.1f Hz, images %.1f Hz (%lld skipped), render mean %.1f ms, "
      "max %.1f ms, commands accepted %lld\n",
      statistics.wall_s, statistics.state_rate_hz(), statistics.image_rate_hz(),
      static_cast<long long>(statistics.images_skipped), 1e3 * statistics.mean_render_s,
      1e3 * statistics.max_render_s, static_cast<long long>(node.robot().gate().accepted()));
  int64_t longest_gap_us = 0;
  for (size_t k = 1; k < recorder.images.size(); ++k) {
    longest_gap_us =
        std::max(longest_gap_us, recorder.images[k].utime - recorder.images[k - 1].utime);
  }
  std::printf("longest time between images %.1f ms\n", 1e-3 * longest_gap_us);
  // The real-time loop runs and publishes both streams at their order of magnitude; the rates
  // themselves (200 Hz, 30 Hz) are a measurement, printed above and by eyeloop simrobot, not a
  // pass mark for a unit test that may share its cores.
  EXPECT_GE(statistics.state_rate_hz(), 100.0);
  EXPECT_GE(statistics.image_rate_hz(), 10.0);
  EXPECT_EQ(statistics.states, static_cast<int64_t>(recorder.states.size()));
  // The clock is the wall clock, and the servo's commands stamped with it were accepted.
  const int64_t wall_utime = std::chrono::duration_cast<std::chrono::microseconds>(
                                 std::chrono::system_clock::now().time_since_epoch())
                                 .count();
  ASSERT_FALSE(recorder.states.empty());
  EXPECT_LT(std::abs(recorder.states.back().utime - wall_utime), 1'000'000);
  EXPECT_GT(node.robot().gate().accepted(), 0);
  EXPECT_EQ(node.robot().gate().refused_total(), 0);
}

}  // namespace
}  // namespace eyeloop::sim
