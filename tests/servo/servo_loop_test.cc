// The servo loop without transport: robot states and rendered images in, what to publish out.
#include "servo/servo_loop.h"

#include "core/input_error.h"
#include "sim/sim_robot.h"
#include "sim/target_camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace eyeloop::servo {
namespace {

constexpr std::int64_t kStart = 1'000'000;  // us
constexpr std::int64_t kFrame = 33'333;     // us, 30 images/s

ServoLoopOptions LoopOptions(std::vector<Goal> mission) {
  ServoLoopOptions options;
  options.intrinsics = vision::MakeIntrinsicsWithoutDistortion(600.0, 600.0, 320.0, 240.0);
  options.eMc = sim::DefaultHandEye(1);
  options.mission = std::move(mission);
  return options;
}

// The tag 5 cm farther and a little off the nominal goal.
Eigen::Isometry3d Seen() {
  Eigen::Isometry3d cMo = sim::NominalTagInCamera();
  cMo.translation() += Eigen::Vector3d(0.02, -0.01, 0.05);
  return cMo;
}

Eigen::Isometry3d Behind() {
  Eigen::Isometry3d cMo = Seen();
  cMo.translation().z() = -0.5;
  return cMo;
}

class ServoLoopTest : public ::testing::Test {
 protected:
  ServoLoopTest() : camera_(sim::SimRobotOptions().camera) {}

  // An image of the tag at cMo taken at `utime`; counts its decodings.
  ImageInput Image(std::int64_t utime, const Eigen::Isometry3d& cMo) {
    return ImageInput{utime, ++seq_, [this, cMo]() {
                        ++decoded_;
                        return camera_.Render(cMo);
                      }};
  }
  // A robot state and an image of the tag at cMo, both at `utime`.
  ServoLoopOutput Step(ServoLoop& loop, std::int64_t utime, const Eigen::Isometry3d& cMo) {
    loop.AddRobotState(utime, Eigen::Isometry3d::Identity());
    return loop.HandleImage(Image(utime, cMo));
  }

  sim::TargetCamera camera_;
  std::int64_t seq_ = 0;
  int decoded_ = 0;
};

TEST_F(ServoLoopTest, WithoutRobotStateTheLoopWaitsCommandsNothingAndDecodesNothing) {
  ServoLoop loop(LoopOptions({Goal{"goal", sim::NominalTagInCamera()}}));
  const ServoLoopOutput output = loop.HandleImage(Image(kStart, Seen()));
  EXPECT_FALSE(output.e_twist.has_value());
  EXPECT_FALSE(output.iteration.commanded);
  ASSERT_TRUE(output.status.has_value());
  EXPECT_EQ(output.status->state, ServoState::kWaiting);
  EXPECT_EQ(output.status->goal_name, "goal");
  EXPECT_EQ(decoded_, 0);
  EXPECT_EQ(loop.counters().waiting, 1);
  EXPECT_EQ(loop.counters().commands, 0);

  // Control: with the robot's state, the same image is decoded and commanded.
  const ServoLoopOutput commanded = Step(loop, kStart + kFrame, Seen());
  EXPECT_TRUE(commanded.e_twist.has_value());
  EXPECT_TRUE(commanded.iteration.commanded);
  EXPECT_EQ(decoded_, 1);
  EXPECT_EQ(loop.counters().commands, 1);
}

TEST_F(ServoLoopTest, AnUnseenTagGivesAZeroTwistAndASeenOneMovesTheArm) {
  ServoLoop loop(LoopOptions({Goal{"goal", sim::NominalTagInCamera()}}));
  const std::vector<Eigen::Isometry3d> poses = {Seen(), Seen(), Behind(), Seen(), Seen()};
  std::vector<ServoLoopOutput> outputs;
  for (size_t k = 0; k < poses.size(); ++k) {
    outputs.push_back(Step(loop, kStart + kFrame * static_cast<std::int64_t>(k), poses[k]));
    ASSERT_TRUE(outputs.back().e_twist.has_value()) << "image " << k;
    ASSERT_TRUE(outputs.back().status.has_value()) << "image " << k;
  }
  EXPECT_GT(outputs[1].e_twist->norm(), 1e-3);  // the control
  EXPECT_EQ(outputs[1].status->state, ServoState::kServoing);
  EXPECT_FALSE(outputs[2].iteration.detected);
  EXPECT_EQ(outputs[2].e_twist->norm(), 0.0);
  EXPECT_EQ(outputs[2].status->state, ServoState::kTargetLost);
  EXPECT_FALSE(outputs[2].iteration.reason.empty());
  EXPECT_GT(outputs[4].e_twist->norm(), 1e-3);  // the servo resumed
  EXPECT_EQ(loop.counters().not_detected, 1);
  EXPECT_EQ(loop.counters().detected, 4);
}

TEST_F(ServoLoopTest, AReachedGoalGivesTheNextOneAndTheLastCompletesTheMission) {
  ServoLoopOptions options = LoopOptions(
      {Goal{"first", Seen()}, Goal{"second", Seen()}, Goal{"far", sim::NominalTagInCamera()}});
  options.servo.converged_frames = 1;
  options.servo.converged_translation_m = 0.01;
  options.servo.converged_rotation_rad = 5.0 * M_PI / 180.0;
  ServoLoop loop(options);
  const ServoLoopOutput first = Step(loop, kStart, Seen());
  EXPECT_EQ(first.iteration.goal_index, 0);
  EXPECT_EQ(first.status->state, ServoState::kServoing);
  EXPECT_EQ(first.status->goal_name, "second");
  EXPECT_EQ(loop.goal_index(), 1);
  const ServoLoopOutput second = Step(loop, kStart + kFrame, Seen());
  EXPECT_EQ(second.iteration.goal_index, 1);
  EXPECT_EQ(second.status->goal_name, "far");
  // Control: a goal 5 cm away is not reached.
  const ServoLoopOutput far = Step(loop, kStart + 2 * kFrame, Seen());
  EXPECT_EQ(loop.goal_index(), 2);
  EXPECT_FALSE(far.iteration.step.converged);
  EXPECT_FALSE(loop.MissionComplete());
  EXPECT_EQ(far.status->goal_name, "far");

  ServoLoopOptions last = LoopOptions({Goal{"only", Seen()}});
  last.servo = options.servo;
  ServoLoop complete(last);
  const ServoLoopOutput done = Step(complete, kStart, Seen());
  EXPECT_TRUE(complete.MissionComplete());
  EXPECT_EQ(done.status->state, ServoState::kConverged);
  ASSERT_TRUE(done.e_twist.has_value());
  EXPECT_EQ(done.e_twist->norm(), 0.0);
  const ServoLoopOutput after = Step(complete, kStart + kFrame, Seen());
  EXPECT_EQ(after.status->state, ServoState::kConverged);
  EXPECT_EQ(after.e_twist->norm(), 0.0);
  EXPECT_EQ(after.status->goal_name, "only");
}

TEST_F(ServoLoopTest, RecalibrationFromNothingMakesTheTwoExcitationMotionsThenTheMission) {
  ServoLoopOptions options = LoopOptions({Goal{"goal", sim::NominalTagInCamera()}});
  options.recalibration.enabled = true;
  options.recalibration.excitation.max_time_s = 0.1;  // each motion given up after 0.1 s
  ServoLoop loop(options);
  ASSERT_NE(loop.updater(), nullptr);
  std::vector<int> excitation;
  std::vector<std::string> goal_names;
  for (int k = 0; k < 4; ++k) {
    const ServoLoopOutput output = Step(loop, kStart + 200'000 * k, Seen());
    ASSERT_TRUE(output.iteration.detected) << "image " << k;
    excitation.push_back(output.iteration.excitation);
    goal_names.push_back(output.status->goal_name);
  }
  // The first detection starts the first motion; each is given up at the next image (0.2 s).
  EXPECT_EQ(excitation, (std::vector<int>{0, 0, 1, -1}));
  EXPECT_EQ(goal_names,
            (std::vector<std::string>{"excitation 1", "excitation 2", "goal", "goal"}));
  EXPECT_EQ(loop.goal_index(), 0);

  // Control: without recalibration there is no excitation.
  ServoLoop plain(LoopOptions({Goal{"goal", sim::NominalTagInCamera()}}));
  EXPECT_EQ(Step(plain, kStart, Seen()).iteration.excitation, -1);
}

TEST_F(ServoLoopTest, LateAndMalformedFramesAreDroppedUndecodedAndCounted) {
  ServoLoop loop(LoopOptions({Goal{"goal", sim::NominalTagInCamera()}}));
  ASSERT_TRUE(Step(loop, 2'000'000, Seen()).e_twist.has_value());
  ASSERT_EQ(decoded_, 1);

  const ServoLoopOutput older = loop.HandleImage(Image(1'990'000, Seen()));
  EXPECT_FALSE(older.e_twist.has_value());
  EXPECT_FALSE(older.status.has_value());
  EXPECT_FALSE(older.iteration.reason.empty());
  loop.AddRobotState(2'300'000, Eigen::Isometry3d::Identity());
  const ServoLoopOutput behind_robot = loop.HandleImage(Image(2'100'000, Seen()));
  EXPECT_FALSE(behind_robot.e_twist.has_value());
  EXPECT_FALSE(behind_robot.status.has_value());
  EXPECT_EQ(loop.counters().late, 2);
  EXPECT_EQ(decoded_, 1);

  const ServoLoopOutput malformed = loop.HandleImage(ImageInput{
      2'310'000, ++seq_, []() -> vision::GrayImage { throw InputError("image too short"); }});
  EXPECT_FALSE(malformed.e_twist.has_value());
  EXPECT_FALSE(malformed.status.has_value());
  EXPECT_EQ(malformed.iteration.reason, "image refused: image too short");
  EXPECT_EQ(loop.counters().malformed, 1);

  // Control: a frame newer than the last and close to the robot's state is commanded.
  EXPECT_TRUE(Step(loop, 2'320'000, Seen()).e_twist.has_value());
  EXPECT_EQ(loop.counters().commands, 2);
  EXPECT_EQ(loop.counters().images, 5);
}

TEST_F(ServoLoopTest, ARobotStateThatIsNotARigidTransformIsDroppedAndCounted) {
  ServoLoop loop(LoopOptions({Goal{"goal", sim::NominalTagInCamera()}}));
  Eigen::Isometry3d nan_pose = Eigen::Isometry3d::Identity();
  nan_pose.translation().x() = std::nan("");
  Eigen::Isometry3d sheared = Eigen::Isometry3d::Identity();
  sheared.linear()(0, 1) = 0.5;
  loop.AddRobotState(kStart, nan_pose);
  loop.AddRobotState(kStart + 1, sheared);
  EXPECT_EQ(loop.counters().malformed_robot_states, 2);
  EXPECT_EQ(loop.counters().robot_states, 0);
  // Without a usable robot state the loop waits: nothing is commanded.
  const ServoLoopOutput waiting = loop.HandleImage(Image(kStart, Seen()));
  EXPECT_FALSE(waiting.e_twist.has_value());
  EXPECT_EQ(waiting.status->state, ServoState::kWaiting);
  // Control: a rigid robot state is taken and the image commanded.
  const ServoLoopOutput commanded = Step(loop, kStart + kFrame, Seen());
  ASSERT_TRUE(commanded.e_twist.has_value());
  EXPECT_TRUE(commanded.e_twist->allFinite());
  EXPECT_EQ(loop.counters().robot_states, 1);
  EXPECT_EQ(loop.counters().numerical_failures, 0);
  EXPECT_FALSE(loop.GaveUp());
}

TEST_F(ServoLoopTest, TheServoRefusesANonRigidHandEye) {
  ServoLoop loop(LoopOptions({Goal{"goal", sim::NominalTagInCamera()}}));
  Eigen::Isometry3d nan_eMc = sim::DefaultHandEye(1);
  nan_eMc.translation().z() = INFINITY;
  EXPECT_THROW(loop.servo().SetHandEye(nan_eMc), InputError);
  EXPECT_TRUE(loop.servo().eMc().matrix().allFinite());
}

// A recalibration state saved by a run whose clock was ahead, or a restarted camera: the images'
// clock goes back, and the updater's carries on instead of refusing every station.
TEST_F(ServoLoopTest, ImagesOlderThanTheUpdatersLastStationStillRecalibrate) {
  ServoLoopOptions options = LoopOptions({Goal{"goal", sim::NominalTagInCamera()}});
  options.recalibration.enabled = true;
  options.recalibration.excitation.angle_rad = 0.0;
  ServoLoop loop(options);
  for (int k = 0; k < 5; ++k) Step(loop, 100'000'000 + kFrame * k, Seen());
  // Each image but the first of a clock has robot states around it, so makes a station.
  const long before = loop.updater()->keyframes().counts().stations;
  ASSERT_EQ(before, 4);
  for (int k = 0; k < 5; ++k) {
    const ServoLoopOutput output = Step(loop, kStart + kFrame * k, Seen());
    EXPECT_TRUE(output.e_twist.has_value()) << "image " << k;
  }
  EXPECT_EQ(loop.counters().numerical_failures, 0);
  EXPECT_EQ(loop.updater()->keyframes().counts().stations, before + 4);
  EXPECT_GE(*loop.updater()->keyframes().LastTime(), 100.0);
}

TEST_F(ServoLoopTest, AnImageOfAnotherSizeThanTheCamerasIsRefused) {
  ServoLoopOptions options = LoopOptions({Goal{"goal", sim::NominalTagInCamera()}});
  options.intrinsics.image_width = 640;
  options.intrinsics.image_height = 480;
  ServoLoop loop(options);
  loop.AddRobotState(kStart, Eigen::Isometry3d::Identity());
  const ServoLoopOutput small = loop.HandleImage(ImageInput{kStart, ++seq_, []() {
    vision::GrayImage image;
    image.width = 64;
    image.height = 48;
    image.pixels.assign(64 * 48, 128);
    return image;
  }});
  EXPECT_FALSE(small.e_twist.has_value());
  EXPECT_EQ(small.iteration.reason,
            "image refused: 64x48 image, the camera's intrinsics are for 640x480");
  EXPECT_EQ(loop.counters().malformed, 1);
  // Control: the camera's own 640x480 image is servoed on.
  EXPECT_TRUE(Step(loop, kStart + kFrame, Seen()).e_twist.has_value());
  EXPECT_EQ(loop.counters().malformed, 1);
}

TEST(ServoLoopOptionsTest, AMissionWithoutGoalIsRefused) {
  EXPECT_THROW(ServoLoop(LoopOptions({})), InputError);
}

TEST(ServoLoopOptionsTest, TheDriftExtrapolationMustBePositive) {
  for (const double seconds : {0.0, -1.0, std::nan("")}) {
    ServoLoopOptions options = LoopOptions({Goal{"nominal", sim::NominalTagInCamera()}});
    options.recalibration.enabled = true;
    options.recalibration.max_drift_extrapolation_s = seconds;
    EXPECT_THROW(ServoLoop{options}, InputError) << seconds;
  }
}

}  // namespace
}  // namespace eyeloop::servo
