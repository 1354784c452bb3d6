// SimRobot in simulated time: the default scene, refused commands never move the arm, the
// watchdog, the command latency, camera-frame commands, encoder noise, option checks.
#include "sim/sim_robot.h"

#include "calib/input_error.h"
#include "calib/rotation.h"
#include "calib/station_io.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace eyeloop::sim {
namespace {

using Command = eyeloop_msgs::velocity_command_t;
using test::MatricesNear;
using test::PosesNear;

Vector6d Twist(double vx, double vy, double vz, double wx, double wy, double wz) {
  Vector6d twist;
  twist << vx, vy, vz, wx, wy, wz;
  return twist;
}

Command MakeCommand(int64_t seq, int64_t utime, const Vector6d& twist,
                    int8_t frame = Command::FRAME_END_EFFECTOR,
                    const std::string& session = "servo") {
  Command command{};
  command.version = Command::CURRENT_VERSION;
  command.utime = utime;
  command.seq = seq;
  command.session_id = session;
  command.frame = frame;
  for (int i = 0; i < 3; ++i) {
    command.linear_velocity[i] = twist(i);
    command.angular_velocity[i] = twist(3 + i);
  }
  return command;
}

// exp of the constant body twist (v, w) applied for `duration_s`: the displacement aMb of a
// frame moving with that twist expressed in itself, from a to b.
Eigen::Isometry3d BodyTwistDisplacement(const Vector6d& twist, double duration_s) {
  const Eigen::Vector3d v = twist.head<3>() * duration_s;
  const Eigen::Vector3d w = twist.tail<3>() * duration_s;
  const double angle = w.norm();
  const Eigen::Matrix3d K = calib::Skew(w);
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  if (angle > 0.0) {
    V += (1.0 - std::cos(angle)) / (angle * angle) * K +
         (angle - std::sin(angle)) / (angle * angle * angle) * K * K;
  }
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  aMb.linear() = calib::RotationExp(w);
  aMb.translation() = V * v;
  return aMb;
}

// Sends `twist` every 20 ms (well within the watchdog) for `duration_s`.
void Drive(SimRobot& robot, const Vector6d& twist, double duration_s, int8_t frame, int64_t* seq) {
  const int64_t end = robot.now_utime() + std::llround(duration_s * 1e6);
  while (robot.now_utime() < end) {
    const Verdict verdict =
        robot.ReceiveCommand(MakeCommand(++*seq, robot.now_utime(), twist, frame));
    ASSERT_TRUE(verdict.accepted) << ToString(verdict.reason);
    robot.StepUntil(std::min(end, robot.now_utime() + 20'000));
  }
}

TEST(SimRobotTest, DefaultSceneShowsTheTagCentredHalfAMetreAway) {
  SimRobot robot;
  EXPECT_EQ(robot.now_utime(), SimRobot::kStartUtime);
  EXPECT_TRUE(MatricesNear(robot.TrueJoints(), HomeJoints(), 0.0));
  // HomeJoints points the flange straight down.
  EXPECT_TRUE(MatricesNear(robot.TruefMe().linear(),
                           Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal().toDenseMatrix(), 1e-12));
  EXPECT_TRUE(PosesNear(robot.TruecMo(), NominalcMo(), 1e-12, 1e-12));
  EXPECT_TRUE(
      PosesNear(robot.TruefMe() * robot.TrueeMc() * robot.TruecMo(), robot.fMo(), 1e-12, 1e-12));
  EXPECT_TRUE(MatricesNear(robot.TrueeMc().matrix(), DefaultHandEye(1).matrix(), 0.0));
  EXPECT_TRUE(MatricesNear(robot.tool_eMc().matrix(), robot.TrueeMc().matrix(), 0.0));
  // The camera is a plausible offset off the flange (10.3 cm for DefaultHandEye(1)).
  EXPECT_GT(robot.TrueeMc().translation().norm(), 0.03);
  EXPECT_LT(robot.TrueeMc().translation().norm(), 0.12);
  EXPECT_FALSE(robot.IsMoving());
}

TEST(SimRobotTest, HomeJointsAreWellInsideTheLimits) {
  const ViperArm arm(HomeJoints());
  for (int i = 0; i < 6; ++i) {
    EXPECT_GE(HomeJoints()(i) - arm.JointMin()(i), 0.7) << "joint " << i + 1;
    EXPECT_GE(arm.JointMax()(i) - HomeJoints()(i), 0.7) << "joint " << i + 1;
  }
}

TEST(SimRobotTest, RefusedCommandsNeverMoveTheArm) {
  SimRobot robot;
  const Vector6d twist = Twist(0.05, 0.0, 0.0, 0.0, 0.0, 0.2);
  const Vector6d q0 = robot.TrueJoints();
  const int64_t now = robot.now_utime();
  std::vector<std::pair<Command, RefusalReason>> bad;
  Command wrong_version = MakeCommand(1, now, twist);
  wrong_version.version = 99;
  bad.emplace_back(wrong_version, RefusalReason::kMalformed);
  Command unknown_frame = MakeCommand(1, now, twist);
  unknown_frame.frame = 7;
  bad.emplace_back(unknown_frame, RefusalReason::kMalformed);
  Command nan = MakeCommand(1, now, twist);
  nan.angular_velocity[1] = std::numeric_limits<double>::quiet_NaN();
  bad.emplace_back(nan, RefusalReason::kNonFinite);
  bad.emplace_back(MakeCommand(1, now - 150'000, twist), RefusalReason::kStale);
  bad.emplace_back(MakeCommand(1, now + 2'000'000, twist), RefusalReason::kFromTheFuture);
  for (const auto& [command, reason] : bad) {
    const Verdict verdict = robot.ReceiveCommand(command);
    EXPECT_FALSE(verdict.accepted);
    EXPECT_EQ(verdict.reason, reason) << ToString(verdict.reason);
    robot.StepUntil(robot.now_utime() + 50'000);
  }
  EXPECT_TRUE(MatricesNear(robot.TrueJoints(), q0, 0.0));
  EXPECT_FALSE(robot.IsMoving());
  EXPECT_EQ(robot.gate().refused(RefusalReason::kMalformed), 2);
  EXPECT_EQ(robot.gate().refused(RefusalReason::kNonFinite), 1);
  EXPECT_EQ(robot.gate().refused(RefusalReason::kStale), 1);
  EXPECT_EQ(robot.gate().refused(RefusalReason::kFromTheFuture), 1);
  EXPECT_EQ(robot.gate().accepted(), 0);

  // A held session: a replay and another session's command change nothing either, while the
  // holder's zero-velocity commands keep the arm (still) in its hands.
  int64_t seq = 10;
  ASSERT_TRUE(robot.ReceiveCommand(MakeCommand(seq, robot.now_utime(), Vector6d::Zero())).accepted);
  robot.StepUntil(robot.now_utime() + 20'000);
  const Verdict replay = robot.ReceiveCommand(MakeCommand(seq, robot.now_utime(), twist));
  EXPECT_EQ(replay.reason, RefusalReason::kReplayed);
  const Verdict foreign = robot.ReceiveCommand(
      MakeCommand(100, robot.now_utime(), twist, Command::FRAME_END_EFFECTOR, "intruder"));
  EXPECT_EQ(foreign.reason, RefusalReason::kForeignSession);
  robot.StepUntil(robot.now_utime() + 50'000);
  EXPECT_TRUE(MatricesNear(robot.TrueJoints(), q0, 0.0));
  EXPECT_EQ(robot.gate().refused(RefusalReason::kReplayed), 1);
  EXPECT_EQ(robot.gate().refused(RefusalReason::kForeignSession), 1);
}

TEST(SimRobotTest, ValidStreamMovesTheArm) {
  SimRobot robot;
  int64_t seq = 0;
  const Vector6d twist = Twist(0.02, -0.01, 0.0, 0.0, 0.0, 0.1);
  const Eigen::Isometry3d fMe0 = robot.TruefMe();
  Drive(robot, twist, 0.5, Command::FRAME_END_EFFECTOR, &seq);
  EXPECT_TRUE(robot.IsMoving());
  EXPECT_EQ(robot.gate().accepted(), seq);
  EXPECT_TRUE(
      PosesNear(fMe0.inverse() * robot.TruefMe(), BodyTwistDisplacement(twist, 0.5), 1e-5, 1e-5));
}

TEST(SimRobotTest, ForeignSessionMovesTheArmOnlyAfterTheHolderIsReleased) {
  SimRobot robot;  // session_release_s = 1
  const Vector6d twist = Twist(0.0, 0.0, 0.01, 0.0, 0.0, 0.0);
  const int64_t t0 = robot.now_utime();
  ASSERT_TRUE(robot.ReceiveCommand(MakeCommand(1, t0, Vector6d::Zero())).accepted);
  robot.StepUntil(t0 + 999'000);
  const Vector6d q_held = robot.TrueJoints();
  const Verdict foreign = robot.ReceiveCommand(
      MakeCommand(1, robot.now_utime(), twist, Command::FRAME_END_EFFECTOR, "restarted"));
  EXPECT_EQ(foreign.reason, RefusalReason::kForeignSession);
  robot.StepUntil(t0 + 1'000'000);
  EXPECT_TRUE(MatricesNear(robot.TrueJoints(), q_held, 0.0));
  const Verdict taken = robot.ReceiveCommand(
      MakeCommand(2, robot.now_utime(), twist, Command::FRAME_END_EFFECTOR, "restarted"));
  EXPECT_TRUE(taken.accepted) << ToString(taken.reason);
  robot.StepUntil(robot.now_utime() + 10'000);
  EXPECT_TRUE(robot.IsMoving());
  EXPECT_GT((robot.TrueJoints() - q_held).norm(), 0.0);
}

TEST(SimRobotTest, WatchdogStopsTheArm100MsAfterTheLastCommand) {
  SimRobot robot;
  const int64_t t0 = robot.now_utime();
  ASSERT_TRUE(robot.ReceiveCommand(MakeCommand(1, t0, Twist(0.02, 0, 0, 0, 0, 0))).accepted);
  robot.StepUntil(t0 + 100'000);  // the step from t0 + 99 ms to t0 + 100 ms still moved
  EXPECT_TRUE(robot.IsMoving());
  EXPECT_EQ(robot.watchdog_stops(), 0);
  robot.Step();  // from t0 + 100 ms: no command for 100 ms
  EXPECT_FALSE(robot.IsMoving());
  EXPECT_EQ(robot.watchdog_stops(), 1);
  const Vector6d q_stopped = robot.TrueJoints();
  robot.StepUntil(robot.now_utime() + 500'000);
  EXPECT_TRUE(MatricesNear(robot.TrueJoints(), q_stopped, 0.0));
  EXPECT_EQ(robot.watchdog_stops(), 1);
  // A new command moves it again.
  ASSERT_TRUE(
      robot.ReceiveCommand(MakeCommand(2, robot.now_utime(), Twist(0.02, 0, 0, 0, 0, 0))).accepted);
  robot.Step();
  EXPECT_TRUE(robot.IsMoving());
}

TEST(SimRobotTest, WatchdogTimeIsConfigurable) {
  SimRobotOptions options;
  options.watchdog_s = 0.03;
  SimRobot robot(options);
  const int64_t t0 = robot.now_utime();
  ASSERT_TRUE(robot.ReceiveCommand(MakeCommand(1, t0, Twist(0.02, 0, 0, 0, 0, 0))).accepted);
  robot.StepUntil(t0 + 30'000);
  EXPECT_TRUE(robot.IsMoving());
  robot.Step();
  EXPECT_FALSE(robot.IsMoving());
}

TEST(SimRobotTest, LatencyDelaysTheEffectByTheConfiguredTime) {
  SimRobotOptions delayed_options;
  delayed_options.command_latency_s = 0.05;
  SimRobot delayed(delayed_options);
  SimRobot prompt;
  const Vector6d twist = Twist(0.01, 0.02, -0.01, 0.05, 0.0, -0.1);
  const int64_t t0 = delayed.now_utime();
  ASSERT_TRUE(delayed.ReceiveCommand(MakeCommand(1, t0, twist)).accepted);
  ASSERT_TRUE(prompt.ReceiveCommand(MakeCommand(1, t0, twist)).accepted);
  delayed.StepUntil(t0 + 50'000);
  EXPECT_TRUE(MatricesNear(delayed.TrueJoints(), HomeJoints(), 0.0));
  EXPECT_FALSE(delayed.IsMoving());
  // From then on the delayed arm does what the prompt one did 50 ms earlier, watchdog included.
  for (int64_t dt = 10'000; dt <= 200'000; dt += 10'000) {
    prompt.StepUntil(t0 + dt);
    delayed.StepUntil(t0 + 50'000 + dt);
    EXPECT_TRUE(MatricesNear(delayed.TrueJoints(), prompt.TrueJoints(), 1e-15)) << dt << " us";
  }
  EXPECT_EQ(delayed.watchdog_stops(), 1);
}

TEST(SimRobotTest, CameraFrameTwistMovesTheCameraAsCommanded) {
  SimRobot robot;
  const Vector6d c_twist = Twist(0.02, -0.01, 0.03, 0.1, -0.05, 0.2);
  const Eigen::Isometry3d fMc0 = robot.TruefMe() * robot.TrueeMc();
  int64_t seq = 0;
  Drive(robot, c_twist, 0.3, Command::FRAME_CAMERA, &seq);
  const Eigen::Isometry3d c0Mc1 = fMc0.inverse() * robot.TruefMe() * robot.TrueeMc();
  EXPECT_TRUE(PosesNear(c0Mc1, BodyTwistDisplacement(c_twist, 0.3), 1e-5, 1e-5));

  // The same numbers as an end-effector twist move the camera differently (eMc is not the
  // identity): the frame field is obeyed.
  SimRobot other;
  seq = 0;
  Drive(other, c_twist, 0.3, Command::FRAME_END_EFFECTOR, &seq);
  const Eigen::Isometry3d other_c0Mc1 = fMc0.inverse() * other.TruefMe() * other.TrueeMc();
  EXPECT_FALSE(PosesNear(other_c0Mc1, BodyTwistDisplacement(c_twist, 0.3), 1e-3, 1e-3));
}

TEST(SimRobotTest, CameraFrameTwistUsesTheControllersToolFrame) {
  SimRobotOptions options;
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() = Eigen::Vector3d(0.01, -0.02, 0.005);
  offset.linear() = calib::RotationExp(Eigen::Vector3d(0.05, 0.0, -0.03));
  options.tool_eMc = options.eMc * offset;
  SimRobot robot(options);
  const Vector6d c_twist = Twist(0.0, 0.02, 0.0, 0.0, 0.1, 0.1);
  const Eigen::Isometry3d fMt0 = robot.TruefMe() * robot.tool_eMc();
  int64_t seq = 0;
  Drive(robot, c_twist, 0.3, Command::FRAME_CAMERA, &seq);
  EXPECT_TRUE(PosesNear(fMt0.inverse() * robot.TruefMe() * robot.tool_eMc(),
                        BodyTwistDisplacement(c_twist, 0.3), 1e-5, 1e-5));
}

TEST(SimRobotTest, JointVelocityLimitHolds) {
  SimRobotOptions options;
  options.joint_velocity_limit_rad_s = 0.3;
  SimRobot robot(options);
  ASSERT_TRUE(robot.ReceiveCommand(MakeCommand(1, robot.now_utime(), Twist(1.0, 0, 0, 0, 0, 2.0)))
                  .accepted);
  robot.Step();
  EXPECT_NEAR(robot.TrueJointVelocities().cwiseAbs().maxCoeff(), 0.3, 1e-12);
}

TEST(SimRobotTest, EncoderNoiseHasTheConfiguredStandardDeviation) {
  SimRobotOptions options;
  options.encoder_noise_rad = 2e-5;
  options.seed = 7;
  SimRobot robot(options);
  const Vector6d q = robot.TrueJoints();
  constexpr int kStates = 5000;
  double sum = 0.0, sum_squares = 0.0;
  for (int k = 0; k < kStates; ++k) {
    const eyeloop_msgs::robot_state_t state = robot.State();
    ASSERT_EQ(state.num_joints, 6);
    ASSERT_EQ(state.seq, k + 1);
    for (int i = 0; i < 6; ++i) {
      const double error = state.joint_position[i] - q(i);
      sum += error;
      sum_squares += error * error;
      EXPECT_EQ(state.joint_velocity[i], 0.0);
    }
  }
  const double n = 6.0 * kStates;
  const double mean = sum / n;
  const double std_dev = std::sqrt(sum_squares / n - mean * mean);
  // The sample std of 30000 Gaussian draws is within 1.5 % of the true one with
  // overwhelming probability (its relative standard error is 1 / sqrt(2 n) = 0.4 %).
  EXPECT_NEAR(std_dev, 2e-5, 0.015 * 2e-5);
  EXPECT_NEAR(mean, 0.0, 5.0 * 2e-5 / std::sqrt(n));
}

TEST(SimRobotTest, PublishedPoseIsTheForwardKinematicsOfThePublishedJoints) {
  SimRobotOptions options;
  options.encoder_noise_rad = 1e-3;  // large, so that a pose of the true joints would differ
  SimRobot robot(options);
  const eyeloop_msgs::robot_state_t state = robot.State();
  EXPECT_EQ(state.version, eyeloop_msgs::robot_state_t::CURRENT_VERSION);
  EXPECT_EQ(state.utime, robot.now_utime());
  Vector6d q;
  for (int i = 0; i < 6; ++i) q(i) = state.joint_position[i];
  const Eigen::Isometry3d published = calib::PoseFromTranslationQuaternion(
      Eigen::Vector3d(state.fMe_translation),
      Eigen::Vector4d(state.fMe_quaternion_wxyz[0], state.fMe_quaternion_wxyz[1],
                      state.fMe_quaternion_wxyz[2], state.fMe_quaternion_wxyz[3]));
  EXPECT_TRUE(PosesNear(published, ViperArm(q).fMe(), 1e-12, 1e-12));
  EXPECT_FALSE(PosesNear(published, robot.TruefMe(), 1e-4, 1e-4));
}

TEST(SimRobotTest, EncoderNoiseIsSeeded) {
  SimRobotOptions options;
  options.seed = 3;
  SimRobot a(options), b(options);
  options.seed = 4;
  SimRobot c(options);
  for (int k = 0; k < 10; ++k) {
    const auto state_a = a.State(), state_b = b.State(), state_c = c.State();
    EXPECT_EQ(state_a.joint_position, state_b.joint_position);
    EXPECT_NE(state_a.joint_position, state_c.joint_position);
  }
  options.encoder_noise_rad = 0.0;
  SimRobot exact(options);
  const auto state = exact.State();
  for (int i = 0; i < 6; ++i) EXPECT_EQ(state.joint_position[i], HomeJoints()(i));
}

TEST(SimRobotTest, ImageIsGray8OfTheCameraSizeStampedNow) {
  SimRobotOptions options;
  options.camera.samples_per_pixel = 1;
  SimRobot robot(options);
  robot.StepUntil(robot.now_utime() + 5000);
  const eyeloop_msgs::camera_image_t image = robot.Image();
  EXPECT_EQ(image.version, eyeloop_msgs::camera_image_t::CURRENT_VERSION);
  EXPECT_EQ(image.utime, robot.now_utime());
  EXPECT_EQ(image.seq, 1);
  EXPECT_EQ(image.width, 640);
  EXPECT_EQ(image.height, 480);
  EXPECT_EQ(image.pixel_format, eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8);
  EXPECT_EQ(image.row_stride, 640);
  EXPECT_EQ(image.size, 640 * 480);
  EXPECT_EQ(image.data.size(), 640u * 480u);
  EXPECT_EQ(robot.Image().seq, 2);
}

TEST(SimRobotTest, ClockStepsAtThePhysicsRateWithoutDrift) {
  SimRobotOptions options;
  options.physics_rate_hz = 300.0;  // 3333.33 us per step
  SimRobot robot(options);
  for (int k = 0; k < 300; ++k) robot.Step();
  EXPECT_EQ(robot.now_utime(), SimRobot::kStartUtime + 1'000'000);
  robot.RestartClockAt(5'000'000);
  EXPECT_EQ(robot.now_utime(), 5'000'000);
  EXPECT_EQ(robot.NextStepUtime(), 5'003'333);
  EXPECT_THROW(robot.RestartClockAt(4'000'000), InputError);
}

// The message names the option.
void ExpectRefused(const SimRobotOptions& options, const std::string& option) {
  try {
    SimRobot robot(options);
    ADD_FAILURE() << option << ": no exception";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(option), std::string::npos) << error.what();
  }
}

TEST(SimRobotTest, InvalidOptionsAreRefusedByName) {
  SimRobotOptions options;
  options.initial_joints(1) = 3.0;  // beyond joint 2's limit
  ExpectRefused(options, "initial_joints");
  options = {};
  options.physics_rate_hz = 0.0;
  ExpectRefused(options, "physics_rate_hz");
  options = {};
  options.state_rate_hz = 2000.0;
  ExpectRefused(options, "state_rate_hz");
  options = {};
  options.camera_rate_hz = std::nan("");
  ExpectRefused(options, "camera_rate_hz");
  options = {};
  options.command_latency_s = -0.01;
  ExpectRefused(options, "command_latency_s");
  options = {};
  options.encoder_noise_rad = -1.0;
  ExpectRefused(options, "encoder_noise_rad");
  options = {};
  options.watchdog_s = 0.0;
  ExpectRefused(options, "watchdog_s");
  options = {};
  options.session_release_s = -1.0;
  ExpectRefused(options, "session_release_s");
  options = {};
  options.joint_velocity_limit_rad_s = 0.0;
  ExpectRefused(options, "joint_velocity_limit_rad_s");
  options = {};
  options.eMc.linear() *= 2.0;
  ExpectRefused(options, "eMc");
  options = {};
  options.camera.width = 0;
  ExpectRefused(options, "TagCameraOptions");
}

}  // namespace
}  // namespace eyeloop::sim
