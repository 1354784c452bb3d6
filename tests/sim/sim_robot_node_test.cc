// SimRobotNode on memq://: the rates in simulated time, the images (size, and the tag seen at
// the true pose), commands over LCM, the lockstep protocol in process and in RunLockstep,
// determinism, a camera bumped on its mount and a camera clock offset, and a short real-time
// run.
#include "sim/sim_robot_node.h"

#include "core/input_error.h"
#include "messages/channels.h"
#include "vision/apriltag_estimator.h"
#include "vision/camera_intrinsics.h"

#include <gtest/gtest.h>

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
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
  const Eigen::Isometry3d cMo = node.robot().TrueTagInCamera();
  const double translation_error_m = (observation.cMo.translation() - cMo.translation()).norm();
  const double rotation_error_rad =
      Eigen::AngleAxisd(observation.cMo.linear() * cMo.linear().transpose()).angle();
  std::printf("tag at home: translation error %.3f mm, rotation error %.3f deg\n",
              1e3 * translation_error_m, rotation_error_rad * 180.0 / M_PI);
  EXPECT_LT(translation_error_m, 3e-3);
  EXPECT_LT(rotation_error_rad, 1.0 * M_PI / 180.0);
}

vision::TargetObservation DetectTag(const Image& message, const SimRobotOptions& options) {
  vision::GrayImage image;
  image.width = message.width;
  image.height = message.height;
  image.pixels = message.data;
  image.name = "sim image " + std::to_string(message.seq);
  vision::AprilTagOptions tag;
  tag.tag_size_m = options.camera.tag_size_m;
  return vision::EstimateAprilTagPose(
      image,
      vision::MakeIntrinsicsWithoutDistortion(options.camera.px, options.camera.py,
                                              options.camera.u0, options.camera.v0),
      tag);
}

double RotationBetweenRad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// A knock at 0.5 s (image slot 15 exactly): the images up to slot 14 show the tag where the
// unbumped camera sees it, from slot 15 on where the bumped one does, 3 deg and about 20 mm away.
TEST(SimRobotNodeTest, ImagesShowTheBumpFromItsTimeOnAndNotBefore) {
  lcm::LCM lcm("memq://");
  Recorder recorder;
  lcm.subscribe(messages::kCameraImageChannel, &Recorder::OnImage, &recorder);
  SimRobotOptions options;  // default camera: 16 rays per pixel, for an accurate detection
  CameraBump bump;
  bump.time_s = 0.5;
  bump.rotation_e = 3.0 * M_PI / 180.0 * Eigen::Vector3d(0.0, 1.0, 1.0).normalized();
  bump.translation_e = Eigen::Vector3d(0.01, 0.0, -0.005);
  options.camera_bumps = {bump};
  SimRobotNode node(lcm, options);
  const Eigen::Isometry3d cMo_before = node.robot().TrueTagInCamera();
  const Eigen::Isometry3d cMo_after =
      BumpedHandEye(options.eMc, bump).inverse() * options.eMc * cMo_before;
  std::vector<int64_t> bumps_seen;
  for (int k = 0; k <= 15; ++k) {
    node.AdvanceToNextImage();
    Drain(lcm);
    bumps_seen.push_back(node.robot().camera_bumps_applied());
  }
  ASSERT_EQ(recorder.images.size(), 16u);
  const int64_t start = SimRobot::kStartUtime;
  EXPECT_EQ(recorder.images[14].utime, start + 467'000);
  EXPECT_EQ(recorder.images[15].utime, start + 500'000);
  for (int k = 0; k < 15; ++k) EXPECT_EQ(bumps_seen[k], 0) << "image " << k;
  EXPECT_EQ(bumps_seen[15], 1);
  EXPECT_GT(RotationBetweenRad(cMo_before, cMo_after), 2.9 * M_PI / 180.0);

  const vision::TargetObservation before = DetectTag(recorder.images[14], options);
  const vision::TargetObservation after = DetectTag(recorder.images[15], options);
  ASSERT_TRUE(before.detected) << before.reason;
  ASSERT_TRUE(after.detected) << after.reason;
  const auto expect_at = [](const vision::TargetObservation& seen, const Eigen::Isometry3d& cMo,
                            const char* which) {
    EXPECT_LT((seen.cMo.translation() - cMo.translation()).norm(), 3e-3) << which;
    EXPECT_LT(RotationBetweenRad(seen.cMo, cMo), 1.0 * M_PI / 180.0) << which;
  };
  expect_at(before, cMo_before, "image 14 at the unbumped pose");
  expect_at(after, cMo_after, "image 15 at the bumped pose");
}

// Images carry the camera's skewed stamp; states and the slots stay on the robot's clock; a
// servo-like client answering each image with its stamp plus its processing time runs in
// lockstep, every command accepted, for offsets the gate's staleness window allows.
TEST(SimRobotNodeTest, CameraTimeOffsetShiftsTheImageStampsAndLockstepStillRuns) {
  for (const double offset_s : {-0.05, 0.25, 0.9}) {
    SCOPED_TRACE("offset " + std::to_string(offset_s) + " s");
    lcm::LCM lcm("memq://");
    Recorder recorder;
    lcm.subscribe(messages::kRobotStateChannel, &Recorder::OnState, &recorder);
    lcm.subscribe(messages::kCameraImageChannel, &Recorder::OnImage, &recorder);
    FakeServo servo(lcm);
    lcm.subscribe(messages::kCameraImageChannel, &FakeServo::OnImage, &servo);
    SimRobotOptions options = FastOptions();
    options.camera_time_offset_s = offset_s;
    SimRobotNode node(lcm, options);
    const int64_t offset_us = std::llround(offset_s * 1e6);
    const int64_t start = node.robot().now_utime();
    const Vector6d q0 = node.robot().TrueJoints();
    for (int k = 0; k <= 30; ++k) {
      const int64_t stamp = node.AdvanceToNextImage();
      EXPECT_EQ(stamp, node.robot().now_utime() + offset_us);
      Drain(lcm);
    }
    ASSERT_EQ(node.robot().now_utime(), start + 1'000'000);
    ASSERT_EQ(recorder.images.size(), 31u);
    for (size_t k = 0; k < recorder.images.size(); ++k) {
      const double due_us = static_cast<double>(k) * 1e6 / 30.0;
      EXPECT_EQ(recorder.images[k].utime,
                start + static_cast<int64_t>(std::ceil(due_us / 1000.0)) * 1000 + offset_us)
          << "image " << k;
    }
    for (size_t k = 0; k < recorder.states.size(); ++k) {
      EXPECT_EQ(recorder.states[k].utime, start + 5000 * static_cast<int64_t>(k));
    }
    EXPECT_EQ(node.robot().gate().accepted(), 31);
    EXPECT_EQ(node.robot().gate().refused_total(), 0);
    EXPECT_EQ(node.robot().watchdog_stops(), 0);
    EXPECT_TRUE(node.robot().IsMoving());
    EXPECT_GT((node.robot().TrueJoints() - q0).norm(), 1e-3);
    EXPECT_EQ(node.last_accepted_command_utime(),
              node.robot().now_utime() + offset_us + servo.processing_us);
  }
}

// With the camera's clock more than the gate's staleness window behind the robot's, the
// servo-like client's commands are stale against the robot's clock: refused, counted, and the
// arm never moves (the fault a servo stamping with the image's utime must be told of).
TEST(SimRobotNodeTest, CameraClockFarBehindMakesCommandsStampedFromItsImagesStale) {
  lcm::LCM lcm("memq://");
  FakeServo servo(lcm);
  lcm.subscribe(messages::kCameraImageChannel, &FakeServo::OnImage, &servo);
  SimRobotOptions options = FastOptions();
  options.camera_time_offset_s = -0.2;
  SimRobotNode node(lcm, options);
  const Vector6d q0 = node.robot().TrueJoints();
  for (int k = 0; k < 10; ++k) {
    node.AdvanceToNextImage();
    Drain(lcm);
  }
  EXPECT_EQ(node.robot().gate().accepted(), 0);
  EXPECT_EQ(node.robot().gate().refused(RefusalReason::kStale), 10);
  EXPECT_TRUE(node.robot().TrueJoints() == q0);
}

// A command whose session_id length is negative or claims 2^31-1 bytes is refused as
// malformed before anything is allocated for it, and counted in drops() by kind; a well-formed
// command after them (the control) is judged by the gate.
TEST(SimRobotNodeTest, CommandsWithBadSizeFieldsAreMalformedAndCountedByKind) {
  lcm::LCM lcm("memq://");
  SimRobotNode node(lcm, FastOptions());
  Command command{};
  command.version = Command::CURRENT_VERSION;
  command.utime = node.robot().now_utime();
  command.seq = 1;
  command.session_id = "servo";
  std::vector<unsigned char> bytes(static_cast<size_t>(command.getEncodedSize()));
  command.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const size_t session_length = 8 + 2 + 8 + 8;
  for (const std::uint32_t length : {0xFFFFFFFFu, 0x7FFFFFFFu}) {
    std::vector<unsigned char> bad = bytes;
    for (int i = 0; i < 4; ++i) bad[session_length + i] = static_cast<unsigned char>(length >> (24 - 8 * i));
    lcm.publish(messages::kVelocityCommandChannel, bad.data(), static_cast<unsigned>(bad.size()));
  }
  lcm.publish(messages::kVelocityCommandChannel, &command);
  Drain(lcm);
  EXPECT_EQ(node.robot().gate().refused(RefusalReason::kMalformed), 2);
  EXPECT_EQ(node.drops().count(messages::kVelocityCommandChannel,
                               messages::RejectionKind::kSizeField), 1);
  EXPECT_EQ(node.drops().count(messages::kVelocityCommandChannel,
                               messages::RejectionKind::kTooLarge), 1);
  EXPECT_EQ(node.robot().gate().accepted(), 1);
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

// Runs `options` in lockstep with a servo-like client until it has seen `images` images; checks
// that each image came only after the answer to the one before had been accepted (the servo's
// handler runs inside RunLockstep's handling, on memq). A long max_wait_s: if the node did not
// see the answers, this would take minutes.
void ExpectLockstepAnswerPerImage(const SimRobotOptions& options, int images_wanted) {
  lcm::LCM lcm("memq://");
  SimRobotNode node(lcm, options);
  FakeServo servo(lcm);
  std::vector<int64_t> accepted_before_image;
  std::atomic<int> images{0};
  servo.on_image = [&](const Image&) {
    accepted_before_image.push_back(node.robot().gate().accepted());
    ++images;
  };
  lcm.subscribe(messages::kCameraImageChannel, &FakeServo::OnImage, &servo);
  std::atomic<bool> stop{false};
  std::thread runner([&] { node.RunLockstep(stop, 60.0); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (images < images_wanted && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stop = true;
  runner.join();
  ASSERT_GE(accepted_before_image.size(), static_cast<size_t>(images_wanted));
  for (size_t k = 0; k < accepted_before_image.size(); ++k) {
    EXPECT_EQ(accepted_before_image[k], static_cast<int64_t>(k)) << "image " << k;
  }
  EXPECT_EQ(node.robot().gate().refused_total(), 0);
  EXPECT_EQ(node.robot().watchdog_stops(), 0);
}

TEST(SimRobotNodeTest, RunLockstepWaitsForTheAnswerToEachImage) {
  ExpectLockstepAnswerPerImage(FastOptions(), 20);
}

// The lockstep wait compares the command's stamp with the image's, both on the camera's clock:
// with the camera's clock behind (commands stamped before the image's capture on the robot's
// clock) or ahead, RunLockstep still sees each answer at once.
TEST(SimRobotNodeTest, RunLockstepWaitsForTheAnswerToEachImageWithACameraTimeOffset) {
  for (const double offset_s : {-0.05, 0.3}) {
    SCOPED_TRACE("offset " + std::to_string(offset_s) + " s");
    SimRobotOptions options = FastOptions();
    options.camera_time_offset_s = offset_s;
    ExpectLockstepAnswerPerImage(options, 10);
  }
}

// A signal interrupting RunLockstep's wait for LCM messages (as Ctrl-C does in eyeloop simrobot
// before its handler's flag is seen) is no LCM failure: the run goes on until `stop`.
TEST(SimRobotNodeTest, RunLockstepGoesOnAfterASignalInterruptsItsWait) {
  struct sigaction ignore {};
  ignore.sa_handler = [](int) {};
  sigemptyset(&ignore.sa_mask);
  ignore.sa_flags = 0;  // no SA_RESTART: select returns EINTR
  struct sigaction previous {};
  ASSERT_EQ(sigaction(SIGUSR1, &ignore, &previous), 0);
  lcm::LCM lcm("memq://");
  SimRobotNode node(lcm, FastOptions());
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  RunEnd end = RunEnd::kLcmFailed;
  std::thread runner([&] {
    try {
      end = node.RunLockstep(stop, 10.0);  // no servo: it waits in LCM for the answer to image 1
    } catch (...) {
      error = std::current_exception();
    }
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (node.images_published() < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (int k = 0; k < 5; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    pthread_kill(runner.native_handle(), SIGUSR1);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  stop = true;
  runner.join();
  sigaction(SIGUSR1, &previous, nullptr);
  EXPECT_EQ(node.images_published(), 1);
  EXPECT_FALSE(error) << "RunLockstep threw on the signal";
  EXPECT_EQ(end, RunEnd::kStopped);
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

// In real time the renderers stamp the images with the camera's clock too: the first image,
// taken at the clock's start, carries the start plus the offset (plus the few milliseconds by
// which the snapshot follows its due time).
TEST(SimRobotNodeTest, RealTimeImagesCarryTheCameraTimeOffset) {
  lcm::LCM lcm("memq://");
  Recorder recorder;
  lcm.subscribe(messages::kRobotStateChannel, &Recorder::OnState, &recorder);
  lcm.subscribe(messages::kCameraImageChannel, &Recorder::OnImage, &recorder);
  SimRobotOptions options = FastOptions();
  options.camera_time_offset_s = 0.5;
  SimRobotNode node(lcm, options);
  std::atomic<bool> stop{false};
  std::thread runner([&] { node.RunRealTime(stop, 1); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (node.images_published() < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stop = true;
  runner.join();
  Drain(lcm);
  ASSERT_FALSE(recorder.states.empty());
  ASSERT_GE(recorder.images.size(), 3u);
  const int64_t start = node.robot().clock_start_utime();
  EXPECT_EQ(recorder.states.front().utime, start);
  const int64_t first_image_after_start = recorder.images.front().utime - start;
  EXPECT_GE(first_image_after_start, 500'000);  // the robot's clock is never before its start
  EXPECT_LE(first_image_after_start, 500'000 + 100'000);  // a loaded machine may be late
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
  // None refused but as stale: on cores shared with other jobs an image can be published more
  // than kCommandTimeoutS after its utime (renders of 65-114 ms were seen at a load of 6 on 2
  // cores), and the answer stamped from it is then rightly stale.
  EXPECT_EQ(node.robot().gate().refused_total(),
            node.robot().gate().refused(RefusalReason::kStale));
}

}  // namespace
}  // namespace eyeloop::sim
