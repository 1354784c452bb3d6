// The servo node closing the loop with the simulated robot on memq://, in lockstep simulated
// time (the in-process integration test), and its answers to what real loops meet.
#include "servo/servo_node.h"

#include "core/units.h"
#include "messages/camera_info_message.h"
#include "messages/channels.h"
#include "messages/validated_decode.h"
#include "servo/decay_fit.h"
#include "sim/in_process_loop.h"
#include "sim/sim_robot_node.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <eyeloop_msgs/servo_status_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace eyeloop::servo {
namespace {

ServoNodeOptions NodeOptions(const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& cdMo) {
  ServoNodeOptions options;
  options.intrinsics = vision::MakeIntrinsicsWithoutDistortion(600.0, 600.0, 320.0, 240.0);
  options.eMc = eMc;
  options.mission = {Goal{"goal", cdMo}};
  options.servo.law.smooth_start_s = 0.2;  // as eyeloop servo's default
  // The first state or image takes the session locks (the robot's states here are numbered by
  // their time, not one by one).
  options.robot_session_takeover_states = 1;
  options.camera_session_takeover_images = 1;
  return options;
}

struct LoopOutcome {
  bool complete = false;
  TagPoseError true_error;
  DecayFit decay;
  double initial_error = 0.0;
  long refused = 0;
  std::string camera_mismatch;  ///< ServoNode::camera_mismatch() at the end
};

LoopOutcome RunToGoal(const sim::SimRobotOptions& robot_options, ServoNodeOptions options) {
  lcm::LCM lcm("memq://");
  sim::SimRobotNode robot(lcm, robot_options);
  ServoNode node(lcm, options);
  std::vector<double> times, errors;
  node.OnIteration([&](const ServoIteration& iteration) {
    if (iteration.state != ServoState::kServoing) return;
    times.push_back(1e-6 * static_cast<double>(iteration.image_utime));
    errors.push_back(iteration.step.error_norm);
  });
  sim::RunInProcess(lcm, robot, 25.0,
                    [&]() { return node.MissionComplete() || !node.camera_mismatch().empty(); });
  LoopOutcome outcome;
  outcome.complete = node.MissionComplete();
  outcome.true_error =
      MeasureTagPoseError(robot.robot().TrueTagInCamera(), options.mission[0].cdMo);
  for (double& t : times) t -= times.front();
  outcome.initial_error = errors.empty() ? 0.0 : errors.front();
  outcome.decay = FitExponentialDecay(times, errors, options.servo.law.gain.lambda);
  outcome.refused = robot.robot().gate().refused_total();
  outcome.camera_mismatch = node.camera_mismatch();
  return outcome;
}

// The robot starting at `joints`, the tag where the default scene puts it (the nominal view,
// tag centred 0.5 m ahead, at the home joints).
sim::SimRobotOptions StartingAt(const sim::Vector6d& joints) {
  sim::SimRobotOptions options;
  options.fMo = sim::SimRobot(options).fMo();
  options.initial_joints = joints;
  return options;
}

// Starting poses around the home pose; the goal is the nominal view.
std::vector<sim::Vector6d> StartingJoints() {
  const sim::Vector6d home = sim::HomeJoints();
  sim::Vector6d a, b, c;
  a << 0.06, -0.05, 0.04, 0.10, -0.06, 0.15;
  b << -0.05, 0.04, -0.06, -0.12, 0.08, -0.20;
  c << 0.03, 0.07, 0.05, 0.05, 0.05, 0.30;
  return {home + a, home + b, home + c};
}

TEST(ServoNodeLoopTest, PositionBasedServoConvergesFromSeveralStartsWithExponentialDecay) {
  for (const sim::Vector6d& start : StartingJoints()) {
    const sim::SimRobotOptions robot = StartingAt(start);
    const sim::SimRobot reference(robot);
    const LoopOutcome outcome =
        RunToGoal(robot, NodeOptions(reference.TrueHandEye(), sim::NominalTagInCamera()));
    ASSERT_TRUE(outcome.complete) << "start " << start.transpose();
    EXPECT_LE(outcome.true_error.translation_m, 0.5e-3);
    EXPECT_LE(outcome.true_error.rotation_rad, 0.1 * kDegree);
    ASSERT_GT(outcome.decay.samples, 30);
    // 30 Hz zero-order hold makes the discrete rate -ln(1 - lambda / 30) * 30 = 1.017 lambda.
    EXPECT_LT(outcome.decay.relative_rate_error, 0.05) << outcome.decay.rate_per_s;
    // Within a few % of an exponential; the largest deviation is early, where the arm's joint
    // velocity limit scales the commanded twist down.
    EXPECT_LT(outcome.decay.rms_log_deviation, 0.05) << "initial error " << outcome.initial_error;
    EXPECT_LT(outcome.decay.max_log_deviation, 0.2) << "initial error " << outcome.initial_error;
    EXPECT_EQ(outcome.refused, 0);
  }
}

TEST(ServoNodeLoopTest, ImageBasedServoConvergesToo) {
  const sim::SimRobotOptions robot = StartingAt(StartingJoints()[0]);
  const sim::SimRobot reference(robot);
  ServoNodeOptions options = NodeOptions(reference.TrueHandEye(), sim::NominalTagInCamera());
  options.servo.features = FeatureKind::kImagePoints;
  const LoopOutcome outcome = RunToGoal(robot, options);
  ASSERT_TRUE(outcome.complete);
  EXPECT_LE(outcome.true_error.translation_m, 0.5e-3);
  EXPECT_LE(outcome.true_error.rotation_rad, 0.1 * kDegree);
}

// Through a strongly distorted lens (k1 = -0.3) the servo with the lens's model reaches the goal
// as through a pinhole; with the distortion dropped it stops measurably off the goal, in both
// the position- and the image-based servo, when the camera does not state its intrinsics; when
// it does (camera_info_t, as the simulator and eyeloop camera do), the servo without the model
// refuses its images instead.
TEST(ServoNodeLoopTest, ThroughADistortedLensTheLensModelReachesTheGoal) {
  sim::SimRobotOptions robot = StartingAt(StartingJoints()[1]);
  robot.camera.distortion.model = vision::DistortionModel::kRadialTangential;
  robot.camera.distortion.coefficients = {-0.3, 0.08, 0.001, -0.0005, 0.0};
  const sim::SimRobot reference(robot);
  for (const FeatureKind features : {FeatureKind::kPose, FeatureKind::kImagePoints}) {
    ServoNodeOptions with_model = NodeOptions(reference.TrueHandEye(), sim::NominalTagInCamera());
    with_model.servo.features = features;
    with_model.intrinsics.distortion = robot.camera.distortion;
    const LoopOutcome modelled = RunToGoal(robot, with_model);
    ServoNodeOptions pinhole = NodeOptions(reference.TrueHandEye(), sim::NominalTagInCamera());
    pinhole.servo.features = features;
    const LoopOutcome refused = RunToGoal(robot, pinhole);
    EXPECT_FALSE(refused.complete);
    EXPECT_NE(refused.camera_mismatch.find("radial-tangential distortion k1 -0.3"),
              std::string::npos)
        << refused.camera_mismatch;
    sim::SimRobotOptions unstated = robot;
    unstated.publish_camera_info = false;
    const LoopOutcome dropped = RunToGoal(unstated, pinhole);
    EXPECT_TRUE(dropped.camera_mismatch.empty());
    std::printf("%s: with the lens model %.3f mm, %.3f deg; without %.3f mm, %.3f deg\n",
                features == FeatureKind::kPose ? "pose" : "image points",
                1e3 * modelled.true_error.translation_m, modelled.true_error.rotation_rad / kDegree,
                1e3 * dropped.true_error.translation_m, dropped.true_error.rotation_rad / kDegree);
    ASSERT_TRUE(modelled.complete);
    EXPECT_TRUE(modelled.camera_mismatch.empty()) << modelled.camera_mismatch;
    EXPECT_LE(modelled.true_error.translation_m, 0.5e-3);
    EXPECT_LE(modelled.true_error.rotation_rad, 0.1 * kDegree);
    // The goal is the tag at the image centre, where a radial lens moves the corners least:
    // still more than twice the 0.5 mm tolerance (1.2 mm measured).
    EXPECT_GT(dropped.true_error.translation_m, 1e-3);
  }
}

TEST(ServoNodeLoopTest, AWrongHandEyeStillConvergesButTheDecayIsNotTheIdealOne) {
  const sim::SimRobotOptions robot = StartingAt(StartingJoints()[1]);
  const sim::SimRobot reference(robot);
  Eigen::Isometry3d wrong = reference.TrueHandEye();
  wrong.linear() =
      wrong.linear() * Eigen::AngleAxisd(10.0 * kDegree, Eigen::Vector3d(1, 1, 0).normalized());
  wrong.translation() += Eigen::Vector3d(0.03, -0.03, 0.02);
  const LoopOutcome outcome = RunToGoal(robot, NodeOptions(wrong, sim::NominalTagInCamera()));
  ASSERT_TRUE(outcome.complete);
  EXPECT_LE(outcome.true_error.translation_m, 0.5e-3);
  EXPECT_GT(outcome.decay.max_log_deviation + outcome.decay.relative_rate_error, 0.05);
}

// What the node does with each kind of input, on memq without a simulator loop.
class ServoNodeInputTest : public ::testing::Test {
 protected:
  ServoNodeInputTest() : lcm_("memq://"), camera_(sim::SimRobotOptions().camera) {
    lcm_.subscribe(messages::kVelocityCommandChannel, &ServoNodeInputTest::OnCommand, this);
    lcm_.subscribe(messages::kServoStatusChannel, &ServoNodeInputTest::OnStatus, this);
  }
  void OnCommand(const lcm::ReceiveBuffer*, const std::string&,
                 const eyeloop_msgs::velocity_command_t* command) {
    commands_.push_back(*command);
  }
  void OnStatus(const lcm::ReceiveBuffer*, const std::string&,
                const eyeloop_msgs::servo_status_t* status) {
    states_.push_back(status->state);
  }
  void Drain() {
    while (lcm_.handleTimeout(0) > 0) {
    }
  }
  void PublishState(int64_t utime) {
    eyeloop_msgs::robot_state_t state;
    state.version = eyeloop_msgs::robot_state_t::CURRENT_VERSION;
    state.utime = utime;
    state.seq = utime;
    state.session_id = "robot-1";
    state.num_joints = 0;
    for (int i = 0; i < 3; ++i) state.fMe_translation[i] = 0.0;
    for (int i = 0; i < 4; ++i) state.fMe_quaternion_wxyz[i] = i == 0 ? 1.0 : 0.0;
    lcm_.publish(messages::kRobotStateChannel, &state);
  }
  void PublishImage(int64_t utime, const Eigen::Isometry3d& cMo) {
    eyeloop_msgs::camera_image_t image;
    const vision::GrayImage rendered = camera_.Render(cMo);
    image.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
    image.utime = utime;
    image.seq = ++image_seq_;
    image.session_id = "camera-1";
    image.width = rendered.width;
    image.height = rendered.height;
    image.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
    image.row_stride = rendered.width;
    image.data = rendered.pixels;
    image.size = static_cast<int32_t>(image.data.size());
    lcm_.publish(messages::kCameraImageChannel, &image);
  }
  static Eigen::Isometry3d Seen() {
    Eigen::Isometry3d cMo = sim::NominalTagInCamera();
    cMo.translation() += Eigen::Vector3d(0.02, -0.01, 0.05);
    return cMo;
  }

  lcm::LCM lcm_;
  sim::TargetCamera camera_;
  int64_t image_seq_ = 0;
  std::vector<eyeloop_msgs::velocity_command_t> commands_;
  std::vector<int8_t> states_;
};

TEST_F(ServoNodeInputTest, WithoutRobotStateTheServoWaitsAndCommandsNothing) {
  ServoNode node(lcm_, NodeOptions(sim::DefaultHandEye(1), sim::NominalTagInCamera()));
  PublishImage(1'000'000, Seen());
  Drain();
  EXPECT_TRUE(commands_.empty());
  EXPECT_EQ(node.counters().waiting, 1);
  ASSERT_EQ(states_.size(), 1u);
  EXPECT_EQ(states_[0], eyeloop_msgs::servo_status_t::STATE_WAITING);
}

TEST_F(ServoNodeInputTest, ACommandPerImageStampedAtTheImageOneSessionIncreasingSeq) {
  ServoNode node(lcm_, NodeOptions(sim::DefaultHandEye(1), sim::NominalTagInCamera()));
  for (int k = 0; k < 3; ++k) {
    PublishState(1'000'000 + 33'333 * k);
    PublishImage(1'000'000 + 33'333 * k, Seen());
    Drain();
  }
  ASSERT_EQ(commands_.size(), 3u);
  for (size_t k = 0; k < commands_.size(); ++k) {
    EXPECT_GE(commands_[k].utime, 1'000'000 + 33'333 * static_cast<int64_t>(k));
    EXPECT_LT(commands_[k].utime, 1'000'000 + 33'333 * static_cast<int64_t>(k) + 100'000);
    EXPECT_EQ(commands_[k].session_id, node.session_id());
    EXPECT_EQ(commands_[k].seq, static_cast<int64_t>(k) + 1);
    EXPECT_EQ(commands_[k].frame, eyeloop_msgs::velocity_command_t::FRAME_END_EFFECTOR);
  }
  // The tag is 5 cm farther than the goal: the camera moves towards it (the smooth start makes
  // the first command zero).
  const Eigen::Vector3d c_v(commands_[2].linear_velocity[0], commands_[2].linear_velocity[1],
                            commands_[2].linear_velocity[2]);
  EXPECT_GT(c_v.norm(), 1e-3);
}

// A camera's statement of its intrinsics (camera_info_t) decides whether its images are used:
// agreeing, they are (and the node says confirmed); stating another image size than it sends,
// or intrinsics that are not valid, none is.
TEST_F(ServoNodeInputTest, ACameraIsUsedOnlyWhenItsStatedIntrinsicsAreTheNodes) {
  const vision::CameraIntrinsics own =
      vision::MakeIntrinsicsWithoutDistortion(600.0, 600.0, 320.0, 240.0);
  const auto state = [&](vision::CameraIntrinsics stated, int width, int height,
                         const std::function<void(eyeloop_msgs::camera_info_t*)>& spoil = {}) {
    ServoNode node(lcm_, NodeOptions(sim::DefaultHandEye(1), sim::NominalTagInCamera()));
    eyeloop_msgs::camera_info_t info =
        messages::CameraInfoMessage(stated, width, height, "camera-1", 1'000'000);
    if (spoil) spoil(&info);
    lcm_.publish(messages::kCameraInfoChannel, &info);
    PublishState(1'000'000);
    PublishImage(1'000'000, Seen());
    Drain();
    return std::pair(node.camera_mismatch(), node.camera_intrinsics_confirmed());
  };
  const auto [agreed, confirmed] = state(own, 640, 480);
  EXPECT_EQ(agreed, "");
  EXPECT_TRUE(confirmed);
  EXPECT_THAT(state(own, 1280, 720).first,
              testing::HasSubstr("it states 1280x720 images but sends 640x480"));
  // k1 = -2 folds over inside the image: the statement fails validation, the camera is refused.
  EXPECT_THAT(state(own, 640, 480,
                    [](eyeloop_msgs::camera_info_t* info) {
                      info->distortion_model =
                          eyeloop_msgs::camera_info_t::DISTORTION_RADIAL_TANGENTIAL;
                      info->distortion[0] = -2.0;
                    })
                  .first,
              testing::HasSubstr("states intrinsics that are not valid"));
  commands_.clear();
  const auto [unstated_mismatch, unstated_confirmed] = [&] {
    ServoNode node(lcm_, NodeOptions(sim::DefaultHandEye(1), sim::NominalTagInCamera()));
    PublishState(2'000'000);
    PublishImage(2'000'000, Seen());
    Drain();
    return std::pair(node.camera_mismatch(), node.camera_intrinsics_confirmed());
  }();
  EXPECT_EQ(unstated_mismatch, "");
  EXPECT_FALSE(unstated_confirmed);
  EXPECT_EQ(commands_.size(), 1u) << "a camera that states nothing is taken on the node's model";
}

TEST_F(ServoNodeInputTest, LateAndMalformedFramesAreDroppedAndCounted) {
  ServoNode node(lcm_, NodeOptions(sim::DefaultHandEye(1), sim::NominalTagInCamera()));
  PublishState(2'000'000);
  PublishImage(2'000'000, Seen());
  Drain();
  ASSERT_EQ(commands_.size(), 1u);
  PublishImage(1'990'000, Seen());  // older than the previous image
  PublishState(2'300'000);
  PublishImage(2'100'000, Seen());  // 200 ms older than the robot's state
  Drain();
  EXPECT_EQ(node.counters().late, 2);
  eyeloop_msgs::camera_image_t broken;
  broken.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
  broken.utime = 2'310'000;
  broken.width = 640;
  broken.height = 480;
  broken.row_stride = 640;
  broken.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
  broken.size = 10;
  broken.data.assign(10, 0);
  lcm_.publish(messages::kCameraImageChannel, &broken);
  Drain();
  // Its size field disagrees with its width and height: refused before decoding, and counted.
  EXPECT_EQ(node.drops().count(messages::kCameraImageChannel, messages::RejectionKind::kSizeField),
            1);
  EXPECT_EQ(commands_.size(), 1u);
}

TEST_F(ServoNodeInputTest, ALostTagGivesZeroVelocityThenTheServoResumes) {
  ServoNode node(lcm_, NodeOptions(sim::DefaultHandEye(1), sim::NominalTagInCamera()));
  Eigen::Isometry3d behind = Seen();
  behind.translation().z() = -0.5;
  const std::vector<Eigen::Isometry3d> poses = {Seen(), Seen(), behind, Seen(), Seen()};
  for (size_t k = 0; k < poses.size(); ++k) {
    PublishState(1'000'000 + 33'333 * static_cast<int64_t>(k));
    PublishImage(1'000'000 + 33'333 * static_cast<int64_t>(k), poses[k]);
    Drain();
  }
  ASSERT_EQ(commands_.size(), 5u);
  const auto speed = [](const eyeloop_msgs::velocity_command_t& c) {
    return std::hypot(c.linear_velocity[0], c.linear_velocity[1], c.linear_velocity[2]);
  };
  EXPECT_GT(speed(commands_[1]), 0.0);
  EXPECT_EQ(speed(commands_[2]), 0.0);
  EXPECT_EQ(states_[2], eyeloop_msgs::servo_status_t::STATE_TARGET_LOST);
  EXPECT_EQ(speed(commands_[3]), 0.0);  // the smooth start again
  EXPECT_GT(speed(commands_[4]), 0.0);
  EXPECT_EQ(node.counters().not_detected, 1);
}

}  // namespace
}  // namespace eyeloop::servo
