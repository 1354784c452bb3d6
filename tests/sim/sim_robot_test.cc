// SimRobot in simulated time: the default scene, refused commands never move the arm, the
// watchdog, the command latency, camera-frame commands, encoder noise, the camera bumped on its
// mount and the camera's clock offset, option checks.
#include "sim/sim_robot.h"

#include "core/input_error.h"
#include "core/pose.h"
#include "core/rotation.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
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
  const Eigen::Matrix3d K = eyeloop::Skew(w);
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  if (angle > 0.0) {
    V += (1.0 - std::cos(angle)) / (angle * angle) * K +
         (angle - std::sin(angle)) / (angle * angle * angle) * K * K;
  }
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  aMb.linear() = eyeloop::RotationExp(w);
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
  EXPECT_TRUE(MatricesNear(robot.TrueEndEffectorPose().linear(),
                           Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal().toDenseMatrix(), 1e-12));
  EXPECT_TRUE(PosesNear(robot.TrueTagInCamera(), NominalTagInCamera(), 1e-12, 1e-12));
  EXPECT_TRUE(PosesNear(robot.TrueEndEffectorPose() * robot.TrueHandEye() * robot.TrueTagInCamera(),
                        robot.fMo(), 1e-12, 1e-12));
  EXPECT_TRUE(MatricesNear(robot.TrueHandEye().matrix(), DefaultHandEye(1).matrix(), 0.0));
  EXPECT_TRUE(MatricesNear(robot.tool_eMc().matrix(), robot.TrueHandEye().matrix(), 0.0));
  // The camera is a plausible offset off the flange (10.3 cm for DefaultHandEye(1)).
  EXPECT_GT(robot.TrueHandEye().translation().norm(), 0.03);
  EXPECT_LT(robot.TrueHandEye().translation().norm(), 0.12);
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
  const Eigen::Isometry3d fMe0 = robot.TrueEndEffectorPose();
  Drive(robot, twist, 0.5, Command::FRAME_END_EFFECTOR, &seq);
  EXPECT_TRUE(robot.IsMoving());
  EXPECT_EQ(robot.gate().accepted(), seq);
  EXPECT_TRUE(PosesNear(fMe0.inverse() * robot.TrueEndEffectorPose(),
                        BodyTwistDisplacement(twist, 0.5), 1e-5, 1e-5));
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
  const Eigen::Isometry3d fMc0 = robot.TrueEndEffectorPose() * robot.TrueHandEye();
  int64_t seq = 0;
  Drive(robot, c_twist, 0.3, Command::FRAME_CAMERA, &seq);
  const Eigen::Isometry3d c0Mc1 =
      fMc0.inverse() * robot.TrueEndEffectorPose() * robot.TrueHandEye();
  EXPECT_TRUE(PosesNear(c0Mc1, BodyTwistDisplacement(c_twist, 0.3), 1e-5, 1e-5));

  // The same numbers as an end-effector twist move the camera differently (eMc is not the
  // identity): the frame field is obeyed.
  SimRobot other;
  seq = 0;
  Drive(other, c_twist, 0.3, Command::FRAME_END_EFFECTOR, &seq);
  const Eigen::Isometry3d other_c0Mc1 =
      fMc0.inverse() * other.TrueEndEffectorPose() * other.TrueHandEye();
  EXPECT_FALSE(PosesNear(other_c0Mc1, BodyTwistDisplacement(c_twist, 0.3), 1e-3, 1e-3));
}

TEST(SimRobotTest, CameraFrameTwistUsesTheControllersToolFrame) {
  SimRobotOptions options;
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() = Eigen::Vector3d(0.01, -0.02, 0.005);
  offset.linear() = eyeloop::RotationExp(Eigen::Vector3d(0.05, 0.0, -0.03));
  options.tool_eMc = options.eMc * offset;
  SimRobot robot(options);
  const Vector6d c_twist = Twist(0.0, 0.02, 0.0, 0.0, 0.1, 0.1);
  const Eigen::Isometry3d fMt0 = robot.TrueEndEffectorPose() * robot.tool_eMc();
  int64_t seq = 0;
  Drive(robot, c_twist, 0.3, Command::FRAME_CAMERA, &seq);
  EXPECT_TRUE(PosesNear(fMt0.inverse() * robot.TrueEndEffectorPose() * robot.tool_eMc(),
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
  const Eigen::Isometry3d published = eyeloop::PoseFromTranslationQuaternion(
      Eigen::Vector3d(state.fMe_translation),
      Eigen::Vector4d(state.fMe_quaternion_wxyz[0], state.fMe_quaternion_wxyz[1],
                      state.fMe_quaternion_wxyz[2], state.fMe_quaternion_wxyz[3]));
  EXPECT_TRUE(PosesNear(published, ViperArm(q).fMe(), 1e-12, 1e-12));
  EXPECT_FALSE(PosesNear(published, robot.TrueEndEffectorPose(), 1e-4, 1e-4));
}

TEST(SimRobotTest, StatesCarryTheRobotSessionAndTheServoSessionTheArmObeys) {
  SimRobotOptions options;
  SimRobot robot(options);
  const eyeloop_msgs::robot_state_t idle = robot.State();
  EXPECT_EQ(idle.session_id.rfind("simrobot-", 0), 0u) << idle.session_id;
  EXPECT_EQ(idle.commander_session_id, "");
  EXPECT_NE(idle.session_id, SimRobot(options).session_id());  // a restart is a new session
  ASSERT_TRUE(robot.ReceiveCommand(MakeCommand(1, robot.now_utime(), Vector6d::Zero())).accepted);
  const eyeloop_msgs::robot_state_t commanded = robot.State();
  EXPECT_EQ(commanded.session_id, idle.session_id);
  EXPECT_EQ(commanded.commander_session_id, MakeCommand(1, 0, Vector6d::Zero()).session_id);
  options.session_id = "robot-7";
  EXPECT_EQ(SimRobot(options).State().session_id, "robot-7");
}

// An arm that obeys until it is told it failed (a driver's joint limit, as robot/visp_arm.h
// reports it), the simulated Viper 850 otherwise.
class FailingArm : public Arm {
 public:
  const Vector6d& q() const override { return arm_.q(); }
  const Vector6d& qdot() const override { return arm_.qdot(); }
  Eigen::Isometry3d FMeAt(const Vector6d& q) const override { return arm_.FMeAt(q); }
  void SetEndEffectorTwist(const Vector6d& e_twist) override { arm_.SetEndEffectorTwist(e_twist); }
  void Stop() override { arm_.Stop(); }
  void Step(double dt) override { arm_.Step(dt); }
  std::string fault() const override { return failed_ ? std::string(300, 'x') : ""; }
  void Fail() { failed_ = true; }

 private:
  ViperArm arm_{HomeJoints()};
  bool failed_ = false;
};

TEST(SimRobotTest, AnArmFaultStopsTheArmForGoodAndIsOnTheStates) {
  SimRobotOptions options;
  FailingArm* failing = nullptr;
  options.make_arm = [&failing]() {
    auto arm = std::make_unique<FailingArm>();
    failing = arm.get();
    return arm;
  };
  SimRobot robot(options);
  int64_t seq = 0;
  Drive(robot, Twist(0.02, 0, 0, 0, 0, 0), 0.1, Command::FRAME_END_EFFECTOR, &seq);
  ASSERT_TRUE(robot.IsMoving());
  EXPECT_EQ(robot.State().fault, "");
  failing->Fail();
  robot.StepUntil(robot.now_utime() + 5'000);
  EXPECT_FALSE(robot.IsMoving()) << "stopped at the step after the fault";
  EXPECT_EQ(robot.fault(), std::string(300, 'x'));
  EXPECT_GT(robot.fault_utime(), 0);
  EXPECT_EQ(robot.State().fault, std::string(255, 'x')) << "cut to the message's limit";
  const Verdict refused =
      robot.ReceiveCommand(MakeCommand(++seq, robot.now_utime(), Twist(0.02, 0, 0, 0, 0, 0)));
  EXPECT_FALSE(refused.accepted);
  EXPECT_EQ(refused.reason, RefusalReason::kArmFault);
  const Vector6d q = robot.TrueJoints();
  robot.StepUntil(robot.now_utime() + 50'000);
  EXPECT_EQ(robot.TrueJoints(), q);
  EXPECT_EQ(robot.gate().refused(RefusalReason::kArmFault), 1);
}

TEST(SimRobotTest, TheScheduledArmFaultComesAtItsTime) {
  SimRobotOptions options;
  options.arm_fault_s = 0.2;
  SimRobot robot(options);
  int64_t seq = 0;
  Drive(robot, Twist(0, 0, 0, 0, 0, 0.1), 0.15, Command::FRAME_END_EFFECTOR, &seq);
  EXPECT_EQ(robot.fault(), "");
  robot.StepUntil(robot.clock_start_utime() + 200'000);
  robot.StepUntil(robot.now_utime() + 1'000);
  EXPECT_EQ(robot.fault(), "an emergency stop (the simulated fault at 0.2 s)");
  EXPECT_NEAR(static_cast<double>(robot.fault_utime() - robot.clock_start_utime()), 200'000, 1'000);
  EXPECT_EQ(robot.State().fault, robot.fault());
  EXPECT_FALSE(
      robot.ReceiveCommand(MakeCommand(++seq, robot.now_utime(), Vector6d::Zero())).accepted);
  options.arm_fault_s = -1.0;
  EXPECT_THROW(SimRobot{options}, InputError);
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

// A bump of 2 deg about a stated axis of e and 3 mm along another.
CameraBump TwoDegreeThreeMillimetreBump(double time_s) {
  CameraBump bump;
  bump.time_s = time_s;
  bump.rotation_e = 2.0 * kDegree * Eigen::Vector3d(1.0, 2.0, -2.0).normalized();
  bump.translation_e = 3e-3 * Eigen::Vector3d(0.0, 0.6, 0.8);
  return bump;
}

TEST(SimRobotTest, BumpedHandEyeTurnsTheCameraAboutItsCentreAndMovesItInTheFlangeFrame) {
  const Eigen::Isometry3d eMc = DefaultHandEye(1);
  const CameraBump bump = TwoDegreeThreeMillimetreBump(0.0);
  const Eigen::Isometry3d bumped = BumpedHandEye(eMc, bump);
  EXPECT_NEAR(eyeloop::RotationAngle(eMc.linear().transpose() * bumped.linear()), 2.0 * kDegree,
              1e-14);
  EXPECT_TRUE(MatricesNear(bumped.linear() * eMc.linear().transpose(),
                           eyeloop::RotationExp(bump.rotation_e), 1e-15));
  EXPECT_TRUE(MatricesNear(bumped.translation(), eMc.translation() + bump.translation_e, 1e-16));
  // The composition the header states: T(etc + t) * R * T(-etc) * eMc.
  const Eigen::Isometry3d composed = Eigen::Translation3d(eMc.translation() + bump.translation_e) *
                                     Eigen::AngleAxisd(eyeloop::RotationExp(bump.rotation_e)) *
                                     Eigen::Translation3d(-eMc.translation()) * eMc;
  EXPECT_TRUE(MatricesNear(bumped.matrix(), composed.matrix(), 1e-15));
  // A given eMc replaces the pose.
  CameraBump absolute;
  absolute.eMc = DefaultHandEye(2);
  EXPECT_TRUE(MatricesNear(BumpedHandEye(eMc, absolute).matrix(), DefaultHandEye(2).matrix(), 0.0));
}

TEST(SimRobotTest, CameraBumpChangesTrueeMcAndTheImagedTagAtItsTimeAndNotBefore) {
  SimRobotOptions options;
  options.camera_bumps = {TwoDegreeThreeMillimetreBump(0.25)};
  SimRobot robot(options);
  const int64_t start = robot.now_utime();
  const Eigen::Isometry3d eMc0 = robot.TrueHandEye(), cMo0 = robot.TrueTagInCamera();
  const Eigen::Isometry3d fMe0 = robot.TrueEndEffectorPose(), tool_eMc0 = robot.tool_eMc();
  robot.StepUntil(start + 249'000);
  EXPECT_TRUE(MatricesNear(robot.TrueHandEye().matrix(), eMc0.matrix(), 0.0));
  EXPECT_TRUE(MatricesNear(robot.RenderedTagInCamera().matrix(), cMo0.matrix(), 0.0));
  EXPECT_EQ(robot.camera_bumps_applied(), 0);
  EXPECT_EQ(robot.last_camera_bump_utime(), 0);

  robot.Step();  // to start + 250 ms
  const Eigen::Isometry3d eMc1 = BumpedHandEye(eMc0, options.camera_bumps[0]);
  EXPECT_TRUE(MatricesNear(robot.TrueHandEye().matrix(), eMc1.matrix(), 0.0));
  EXPECT_EQ(robot.camera_bumps_applied(), 1);
  EXPECT_EQ(robot.last_camera_bump_utime(), start + 250'000);
  // The arm and the tag did not move: the camera's pose relative to them changed by the bump,
  // the tag turned by 2 deg in the camera frame: cMo1 = inv(eMc1) * eMc0 * cMo0.
  EXPECT_TRUE(MatricesNear(robot.TrueEndEffectorPose().matrix(), fMe0.matrix(), 0.0));
  EXPECT_TRUE(PosesNear(robot.RenderedTagInCamera(), eMc1.inverse() * eMc0 * cMo0, 1e-14, 1e-15));
  EXPECT_TRUE(PosesNear(robot.TrueEndEffectorPose() * robot.TrueHandEye() * robot.TrueTagInCamera(),
                        robot.fMo(), 1e-14, 1e-15));
  EXPECT_NEAR(
      eyeloop::RotationAngle(robot.RenderedTagInCamera().linear() * cMo0.linear().transpose()),
      2.0 * kDegree, 1e-14);
  // The controller's tool frame is as configured: it was not told of the knock.
  EXPECT_TRUE(MatricesNear(robot.tool_eMc().matrix(), tool_eMc0.matrix(), 0.0));
  EXPECT_TRUE(MatricesNear(robot.options().eMc.matrix(), eMc0.matrix(), 0.0));
  robot.StepUntil(start + 500'000);
  EXPECT_EQ(robot.camera_bumps_applied(), 1);
}

TEST(SimRobotTest, ADriftingCameraCreepsAtItsRateFromItsStartAndIsNoBump) {
  SimRobotOptions options;
  options.camera_drift = RandomCameraDrift(0.5, 1.0 * kDegree / 60.0, 1e-3 / 60.0, 7);
  EXPECT_NEAR(options.camera_drift->rotation_rate_e.norm(), kDegree / 60.0, 1e-15);
  EXPECT_NEAR(options.camera_drift->translation_rate_e.norm(), 1e-3 / 60.0, 1e-18);
  SimRobot robot(options);
  const int64_t start = robot.now_utime();
  const Eigen::Isometry3d eMc0 = robot.TrueHandEye();
  robot.StepUntil(start + 499'000);
  EXPECT_TRUE(MatricesNear(robot.TrueHandEye().matrix(), eMc0.matrix(), 0.0));
  robot.StepUntil(start + 30'500'000);  // 30 s of drift: 0.5 deg, 0.5 mm
  const Eigen::Isometry3d eMc1 = robot.TrueHandEye();
  EXPECT_NEAR(eyeloop::RotationAngle(eMc0.linear().transpose() * eMc1.linear()), 0.5 * kDegree,
              1e-3 * kDegree);
  EXPECT_NEAR((eMc1.translation() - eMc0.translation()).norm(), 0.5e-3, 1e-7);
  EXPECT_EQ(robot.camera_bumps_applied(), 0);
  // The tag stays where it is: the camera's pose on the flange is all that moved.
  EXPECT_TRUE(PosesNear(robot.TrueEndEffectorPose() * robot.TrueHandEye() * robot.TrueTagInCamera(),
                        robot.fMo(), 1e-12, 1e-11));
  SimRobotOptions bad;
  bad.camera_drift = CameraDrift{0.0, Eigen::Vector3d(0.2, 0.0, 0.0), Eigen::Vector3d::Zero()};
  EXPECT_THROW(SimRobot{bad}, InputError);
  EXPECT_THROW(RandomCameraDrift(-1.0, 0.01, 0.0, 1), InputError);
  EXPECT_THROW(RandomCameraDrift(0.0, std::nan(""), 0.0, 1), InputError);
}

TEST(SimRobotTest, CameraBumpBetweenPhysicsStepsTakesEffectAtTheNextStep) {
  SimRobotOptions options;
  options.camera_bumps = {TwoDegreeThreeMillimetreBump(0.1005)};  // physics at 1 ms
  SimRobot robot(options);
  const int64_t start = robot.now_utime();
  robot.StepUntil(start + 100'000);
  EXPECT_EQ(robot.camera_bumps_applied(), 0);
  robot.Step();
  EXPECT_EQ(robot.camera_bumps_applied(), 1);
  EXPECT_EQ(robot.last_camera_bump_utime(), start + 101'000);
}

TEST(SimRobotTest, CameraBumpsApplyInOrderEachOnTheLast) {
  SimRobotOptions options;
  CameraBump replace;
  replace.time_s = 0.1;
  replace.eMc = DefaultHandEye(5);
  const CameraBump turn = TwoDegreeThreeMillimetreBump(0.1);  // at the same time, after it
  CameraBump back;
  back.time_s = 0.2;
  back.rotation_e = -turn.rotation_e;
  options.camera_bumps = {replace, turn, back};
  SimRobot robot(options);
  const int64_t start = robot.now_utime();
  robot.StepUntil(start + 100'000);
  EXPECT_EQ(robot.camera_bumps_applied(), 2);
  EXPECT_TRUE(MatricesNear(robot.TrueHandEye().matrix(),
                           BumpedHandEye(DefaultHandEye(5), turn).matrix(), 0.0));
  robot.StepUntil(start + 200'000);
  EXPECT_EQ(robot.camera_bumps_applied(), 3);
  Eigen::Isometry3d expected = DefaultHandEye(5);
  expected.translation() += turn.translation_e;
  EXPECT_TRUE(PosesNear(robot.TrueHandEye(), expected, 1e-15, 1e-16));
}

TEST(SimRobotTest, CameraBumpAtZeroAppliesAtConstruction) {
  SimRobotOptions options;
  options.camera_bumps = {TwoDegreeThreeMillimetreBump(0.0)};
  const SimRobot robot(options);
  EXPECT_EQ(robot.camera_bumps_applied(), 1);
  EXPECT_TRUE(MatricesNear(robot.TrueHandEye().matrix(),
                           BumpedHandEye(options.eMc, options.camera_bumps[0]).matrix(), 0.0));
  // fMo is placed with the eMc as configured: the bumped camera does not see NominalTagInCamera.
  EXPECT_TRUE(PosesNear(
      robot.fMo(), robot.TrueEndEffectorPose() * options.eMc * NominalTagInCamera(), 1e-12, 1e-12));
  EXPECT_FALSE(PosesNear(robot.TrueTagInCamera(), NominalTagInCamera(), 1.0 * kDegree, 1e-3));
}

TEST(SimRobotTest, BumpCameraActsNowAndScheduledBumpsFollowOnTopOfIt) {
  SimRobotOptions options;
  options.camera_bumps = {TwoDegreeThreeMillimetreBump(0.2)};
  SimRobot robot(options);
  const int64_t start = robot.now_utime();
  robot.StepUntil(start + 50'000);
  const Eigen::Isometry3d cMo0 = robot.TrueTagInCamera();
  const Eigen::Isometry3d knocked = DefaultHandEye(3);
  robot.BumpCamera(knocked);
  EXPECT_TRUE(MatricesNear(robot.TrueHandEye().matrix(), knocked.matrix(), 0.0));
  EXPECT_EQ(robot.camera_bumps_applied(), 1);
  EXPECT_EQ(robot.last_camera_bump_utime(), start + 50'000);
  EXPECT_TRUE(
      PosesNear(robot.RenderedTagInCamera(), knocked.inverse() * options.eMc * cMo0, 1e-12, 1e-12));
  robot.StepUntil(start + 200'000);
  EXPECT_EQ(robot.camera_bumps_applied(), 2);
  EXPECT_TRUE(MatricesNear(robot.TrueHandEye().matrix(),
                           BumpedHandEye(knocked, options.camera_bumps[0]).matrix(), 0.0));

  Eigen::Isometry3d bad = knocked;
  bad.linear() *= 1.5;
  try {
    robot.BumpCamera(bad);
    ADD_FAILURE() << "no exception";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("SimRobot::BumpCamera: eMc"), std::string::npos)
        << error.what();
  }
  EXPECT_EQ(robot.camera_bumps_applied(), 2);
}

// The knock moves the camera, not the arm: camera-frame commands are converted with the
// controller's tool frame, which the knock does not change.
TEST(SimRobotTest, CameraBumpDoesNotChangeHowTheArmMoves) {
  SimRobotOptions bumped_options;
  bumped_options.camera_bumps = {TwoDegreeThreeMillimetreBump(0.1)};
  SimRobot bumped(bumped_options);
  SimRobot steady;
  const Vector6d c_twist = Twist(0.02, -0.01, 0.03, 0.1, -0.05, 0.2);
  int64_t seq_bumped = 0, seq_steady = 0;
  Drive(bumped, c_twist, 0.3, Command::FRAME_CAMERA, &seq_bumped);
  Drive(steady, c_twist, 0.3, Command::FRAME_CAMERA, &seq_steady);
  EXPECT_EQ(bumped.camera_bumps_applied(), 1);
  EXPECT_TRUE(MatricesNear(bumped.TrueJoints(), steady.TrueJoints(), 0.0));
  EXPECT_FALSE(MatricesNear(bumped.TrueHandEye().matrix(), steady.TrueHandEye().matrix(), 1e-3));
}

TEST(SimRobotTest, RestartClockAtTimesTheBumpsStillToComeFromTheNewStart) {
  SimRobotOptions options;
  options.camera_bumps = {TwoDegreeThreeMillimetreBump(0.1)};
  SimRobot robot(options);
  robot.StepUntil(robot.now_utime() + 50'000);
  robot.RestartClockAt(5'000'000);
  robot.StepUntil(5'099'000);
  EXPECT_EQ(robot.camera_bumps_applied(), 0);
  robot.StepUntil(5'100'000);
  EXPECT_EQ(robot.camera_bumps_applied(), 1);
  EXPECT_EQ(robot.last_camera_bump_utime(), 5'100'000);
}

TEST(SimRobotTest, RandomCameraBumpIsSeededAndHasTheStatedSize) {
  const CameraBump a = RandomCameraBump(1.5, 2.0 * kDegree, 4e-3, 7, 0);
  const CameraBump b = RandomCameraBump(1.5, 2.0 * kDegree, 4e-3, 7, 0);
  const CameraBump other_index = RandomCameraBump(1.5, 2.0 * kDegree, 4e-3, 7, 1);
  const CameraBump other_seed = RandomCameraBump(1.5, 2.0 * kDegree, 4e-3, 8, 0);
  EXPECT_EQ(a.time_s, 1.5);
  EXPECT_FALSE(a.eMc.has_value());
  EXPECT_TRUE(MatricesNear(a.rotation_e, b.rotation_e, 0.0));
  EXPECT_TRUE(MatricesNear(a.translation_e, b.translation_e, 0.0));
  EXPECT_FALSE(MatricesNear(a.rotation_e, other_index.rotation_e, 1e-6));
  EXPECT_FALSE(MatricesNear(a.rotation_e, other_seed.rotation_e, 1e-6));
  EXPECT_NEAR(a.rotation_e.norm(), 2.0 * kDegree, 1e-15);
  EXPECT_NEAR(a.translation_e.norm(), 4e-3, 1e-17);
  // The axis and the direction are independent draws.
  EXPECT_LT(std::abs(a.rotation_e.normalized().dot(a.translation_e.normalized())), 1.0 - 1e-6);
  const Eigen::Isometry3d eMc = DefaultHandEye(1);
  EXPECT_NEAR(eyeloop::RotationAngle(eMc.linear().transpose() * BumpedHandEye(eMc, a).linear()),
              2.0 * kDegree, 1e-14);

  // Uniform on the sphere: over 4000 draws the mean axis is near 0 (its standard error per
  // component is 1 / sqrt(3 * 4000) = 0.009) and each component's mean square near 1/3.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_squares = Eigen::Vector3d::Zero();
  constexpr int kDraws = 4000;
  for (int k = 0; k < kDraws; ++k) {
    const Eigen::Vector3d axis = RandomCameraBump(0.0, 1.0, 0.0, 1, k).rotation_e;
    sum += axis;
    sum_squares += axis.cwiseProduct(axis);
  }
  EXPECT_LT((sum / kDraws).cwiseAbs().maxCoeff(), 0.04);
  EXPECT_LT((sum_squares / kDraws - Eigen::Vector3d::Constant(1.0 / 3.0)).cwiseAbs().maxCoeff(),
            0.03);

  EXPECT_THROW(RandomCameraBump(-1.0, 0.1, 0.0, 1), InputError);
  EXPECT_THROW(RandomCameraBump(1.0, 4.0, 0.0, 1), InputError);
  EXPECT_THROW(RandomCameraBump(1.0, 0.1, -1e-3, 1), InputError);
  EXPECT_THROW(RandomCameraBump(1.0, std::nan(""), 0.0, 1), InputError);
  EXPECT_THROW(RandomCameraBump(1.0, 0.1, 0.0, 1, -1), InputError);
}

TEST(SimRobotTest, ImagesAreStampedWithTheCameraTimeOffsetAndStatesAreNot) {
  for (const double offset_s : {0.0375, -0.0125, 1.0, -1.0}) {
    SimRobotOptions options;
    options.camera.samples_per_pixel = 1;
    options.camera_time_offset_s = offset_s;
    SimRobot robot(options);
    const int64_t offset_us = std::llround(offset_s * 1e6);
    for (int k = 0; k < 3; ++k) {
      robot.StepUntil(robot.now_utime() + 33'000);
      EXPECT_EQ(robot.Image().utime, robot.now_utime() + offset_us) << offset_s << " s";
      EXPECT_EQ(robot.State().utime, robot.now_utime()) << offset_s << " s";
      EXPECT_EQ(robot.CameraStampUtime(1'234'567), 1'234'567 + offset_us);
    }
  }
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
  ExpectRefused(options, "TargetCameraOptions");
}

TEST(SimRobotTest, InvalidCameraBumpsAndTimeOffsetsAreRefusedByName) {
  SimRobotOptions options;
  options.camera_bumps = {TwoDegreeThreeMillimetreBump(-0.1)};
  ExpectRefused(options, "camera_bumps[0].time_s must be finite and >= 0");
  options.camera_bumps = {TwoDegreeThreeMillimetreBump(std::nan(""))};
  ExpectRefused(options, "camera_bumps[0].time_s must be finite and >= 0");
  options.camera_bumps = {TwoDegreeThreeMillimetreBump(2.0), TwoDegreeThreeMillimetreBump(0.5)};
  ExpectRefused(options,
                "camera_bumps[1].time_s (0.5) is before camera_bumps[0].time_s (2): list the "
                "bumps in time order");
  CameraBump bump = TwoDegreeThreeMillimetreBump(1.0);
  bump.rotation_e = Eigen::Vector3d(0.0, 0.0, 3.5);
  options.camera_bumps = {bump};
  ExpectRefused(options, "camera_bumps[0].rotation_e: angle must be <= pi rad");
  bump.rotation_e.x() = std::numeric_limits<double>::infinity();
  options.camera_bumps = {bump};
  ExpectRefused(options, "camera_bumps[0].rotation_e must be finite");
  bump = TwoDegreeThreeMillimetreBump(1.0);
  bump.translation_e.y() = std::nan("");
  options.camera_bumps = {bump};
  ExpectRefused(options, "camera_bumps[0].translation_e must be finite");
  bump = TwoDegreeThreeMillimetreBump(1.0);
  bump.eMc = DefaultHandEye(2);
  options.camera_bumps = {TwoDegreeThreeMillimetreBump(0.5), bump};
  ExpectRefused(options, "camera_bumps[1]: give either eMc or a change");
  bump = CameraBump();
  bump.eMc = DefaultHandEye(2);
  bump.eMc->linear() *= 2.0;
  options.camera_bumps = {bump};
  ExpectRefused(options, "SimRobotOptions: camera_bumps[0].eMc: rotation is not orthonormal");

  options = {};
  options.camera_time_offset_s = 1.5;
  ExpectRefused(options, "camera_time_offset_s must be in [-1, 1] s, got 1.5");
  options.camera_time_offset_s = -1.01;
  ExpectRefused(options, "camera_time_offset_s must be in [-1, 1] s");
  options.camera_time_offset_s = std::nan("");
  ExpectRefused(options, "camera_time_offset_s");
}

}  // namespace
}  // namespace eyeloop::sim
