// `eyeloop simrobot` and `eyeloop servo` as separate processes over udpm://, in a private
// network namespace each test makes (no packet leaves the machine): real 640x480 images over
// LCM, the real-time simulator, the servo converging to the goal as the simulator's truth
// measures it; then the faults: the servo killed mid-motion, the robot restarted, 30 % of the
// frames dropped, 100 ms of command latency, the tag occluded for a second; and the online
// recalibration from a wrong eMc resumed from its state file by a servo killed and restarted.
//
// Each test writes a bash script that starts the processes and an observer, `lcm-logger` on the
// state, command and status channels (not the images), and runs it under `unshare -n`. The
// assertions read three independent sources: the simulator's --report (truth, its own clock),
// the servo's --report (what it saw), and the observer's log (what went over the wire).
//
// Times: the simulator's clock in real time is microseconds since the Unix epoch (the wall
// clock), as are the observer's receive timestamps, so both can be compared within the clock
// readings' jitter (about a millisecond).
#include "calib/online_handeye.h"
#include "core/pose.h"
#include "core/units.h"
#include "io/online_handeye_state.h"
#include "messages/channels.h"
#include "servo/servo_node.h"
#include "servo/visual_servo.h"
#include "sim/printed_target.h"
#include "sim/sim_robot.h"
#include "sim/sim_robot_node.h"
#include "test_utilities/cli_fixture.h"
#include "test_utilities/private_network.h"
#include "test_utilities/servo_files.h"
#include "vision/apriltag_estimator.h"
#include "vision/aruco_textures.h"
#include "vision/camera_intrinsics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <eyeloop_msgs/robot_state_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace eyeloop {
namespace {

using test::PoseText;
using test::WriteHandEye;

// The issue's convergence target, measured from the simulator's truth.
constexpr double kTargetTranslationM = 0.5e-3;
constexpr double kTargetRotationRad = 0.1 * kDegree;

// The goal: the tag 2 cm right, 1 cm up and 5 cm closer than the simulator's start view
// (sim::NominalTagInCamera, the tag centred 0.5 m ahead) and turned 10 degrees about its normal.
Eigen::Isometry3d Goal() {
  Eigen::Isometry3d cdMo = sim::NominalTagInCamera();
  cdMo.linear() = cdMo.linear() * Eigen::AngleAxisd(10.0 * kDegree, Eigen::Vector3d::UnitZ());
  cdMo.translation() = Eigen::Vector3d(0.02, -0.01, 0.45);
  return cdMo;
}

Eigen::Isometry3d PoseFromJson(const nlohmann::json& json) {
  const auto& t = json.at("translation");
  const auto& q = json.at("quaternion_wxyz");
  return eyeloop::PoseFromTranslationQuaternion(
      Eigen::Vector3d(t[0].get<double>(), t[1].get<double>(), t[2].get<double>()),
      Eigen::Vector4d(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                      q[3].get<double>()));
}

// How far the simulator's true target pose at the end of its run is from `goal`.
servo::TagPoseError TrueErrorAtEnd(const nlohmann::json& robot_report,
                                   const Eigen::Isometry3d& goal = Goal()) {
  return servo::MeasureTagPoseError(PoseFromJson(robot_report.at("true_cMo")), goal);
}

// How far a hand-eye transform is from another: rotation angle (rad), camera centres (m).
struct HandEyeDistance {
  double rotation_rad;
  double translation_m;
};
HandEyeDistance Distance(const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& truth) {
  return {Eigen::AngleAxisd(eMc.linear().transpose() * truth.linear()).angle(),
          (eMc.translation() - truth.translation()).norm()};
}

// The simulator's true eMc turned by `degrees` about a seeded axis and shifted by `millimetres`
// along a seeded direction, as eyeloop demo makes its wrong initial eMc (a camera knocked on its
// mount after the calibration).
Eigen::Isometry3d WrongHandEye(double degrees, double millimetres) {
  std::mt19937 rng(1);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d{normal(rng), normal(rng), normal(rng)}.normalized();
  const Eigen::Vector3d shift = Eigen::Vector3d{normal(rng), normal(rng), normal(rng)}.normalized();
  Eigen::Isometry3d eMc = sim::SimRobotOptions().eMc;
  eMc.linear() = eMc.linear() * Eigen::AngleAxisd(degrees * kDegree, axis).toRotationMatrix();
  eMc.translation() += 1e-3 * millimetres * shift;
  return eMc;
}

std::int64_t Utime(const nlohmann::json& report, const char* key) {
  return report.at(key).get<std::int64_t>();
}

// What went over the wire, as lcm-logger received it.
struct StateSample {
  std::int64_t received_utime;  // the observer's clock
  std::int64_t utime;           // the simulator's clock
  std::int64_t seq;
  bool moving;   // a true joint velocity is not zero
  bool faulted;  // the state carries a fault
};
struct CommandSample {
  std::int64_t received_utime;
  std::int64_t utime;
  double twist_norm;  // |(v, w)|, mixed m/s and rad/s: zero or not is what matters
};
struct WireLog {
  std::vector<StateSample> states;
  std::vector<CommandSample> commands;
  long statuses = 0;
};

WireLog ReadWireLog(const std::string& path) {
  WireLog log;
  lcm::LogFile file(path, "r");
  if (!file.good()) return log;
  while (const lcm::LogEvent* event = file.readNextEvent()) {
    if (event->channel == messages::kRobotStateChannel) {
      eyeloop_msgs::robot_state_t state;
      if (state.decode(event->data, 0, event->datalen) != event->datalen) continue;
      const bool moving = std::any_of(state.joint_velocity.begin(), state.joint_velocity.end(),
                                      [](double qdot) { return qdot != 0.0; });
      log.states.push_back(
          {event->timestamp, state.utime, state.seq, moving, !state.fault.empty()});
    } else if (event->channel == messages::kVelocityCommandChannel) {
      eyeloop_msgs::velocity_command_t command;
      if (command.decode(event->data, 0, event->datalen) != event->datalen) continue;
      double squares = 0.0;
      for (int i = 0; i < 3; ++i) {
        squares += command.linear_velocity[i] * command.linear_velocity[i] +
                   command.angular_velocity[i] * command.angular_velocity[i];
      }
      log.commands.push_back({event->timestamp, command.utime, std::sqrt(squares)});
    } else if (event->channel == messages::kServoStatusChannel) {
      ++log.statuses;
    }
  }
  return log;
}

class MultiProcessTest : public test::CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    network_ = test::ProbePrivateNetwork();
    if (!network_.available()) GTEST_SKIP() << network_.unavailable_reason;
    ASSERT_EQ(std::system("command -v lcm-logger >/dev/null 2>&1"), 0)
        << "lcm-logger (Debian package liblcm-bin, which also gives lcm-gen) is not on PATH";
    // The servo is given the true hand-eye transform: these tests are about the processes and
    // the link between them, not the calibration (but for the recalibration test's).
    WriteHandEye(Path("eMc.json"), sim::SimRobotOptions().eMc);
  }

  // `eyeloop simrobot` in real time (or `node`, e.g. "robot --driver NAME"), its report in
  // NAME.json, its output in NAME.out.
  static std::string Robot(const std::string& name, const std::string& options = "",
                           const std::string& node = "simrobot --mode real-time") {
    return "\"$EYELOOP\" " + node + " --lcm-url \"$URL\" --duration 60 --report " + name +
           ".json " + options + " >" + name + ".out 2>&1";
  }
  // `eyeloop servo` to Goal(), its report in NAME.json, its output in NAME.out: quiet, or
  // line-buffered progress lines (one per 0.5 s of images, "... mm, ... deg") that the scene's
  // wait_servoing reads. `options` replace the true eMc and Goal().
  static std::string Servo(bool progress = false, const std::string& name = "servo",
                           const std::string& options = "") {
    return std::string(progress ? "stdbuf -oL " : "") + "\"$EYELOOP\" servo " +
           (options.empty() ? "--eMc eMc.json --goal " + PoseText(Goal()) : options) +
           " --lcm-url \"$URL\" --timeout 40 --report " + name + ".json --log " + name + ".csv" +
           (progress ? "" : " --quiet") + " >" + name + ".out 2>&1";
  }

  // Runs `body` (bash, in the test's folder, with $EYELOOP and $URL set and the observer
  // logging to wire.lcm) in a private network namespace. Processes left running are killed.
  void RunScene(const std::string& body) {
    std::ofstream script(Path("scene.sh"));
    script << "set -u\n"
           << "cd " << test::ShellQuote(directory_.string()) << "\n"
           << "EYELOOP=" << test::ShellQuote(std::string(EYELOOP_BINARY_DIR) + "/bin/eyeloop")
           << "\n"
           << "URL=" << test::ShellQuote(test::kPrivateLcmUrl) << "\n"
           << "trap 'kill -KILL $(jobs -p) 2>/dev/null' EXIT\n"
           // Waits (at most 30 s) until the servo has servoed on N progress lines: N / 2 s.
           << "wait_servoing() {\n"
           << "  for i in $(seq 600); do\n"
           << "    [ \"$(grep -c ' mm, ' servo.out 2>/dev/null)\" -ge \"$1\" ] && return 0\n"
           << "    sleep 0.05\n"
           << "  done\n"
           << "  return 1\n"
           << "}\n"
           // Waits (at most 30 s) until the servo writing to FILE (default servo.out) has
           // subscribed and is waiting for the robot.
           << "wait_servo_ready() {\n"
           << "  for i in $(seq 600); do\n"
           << "    grep -q '^eyeloop servo: session' \"${1:-servo.out}\" 2>/dev/null && return 0\n"
           << "    sleep 0.05\n"
           << "  done\n"
           << "  return 1\n"
           << "}\n"
           // Waits (at most 60 s) until FILE has a line with PATTERN (grep -E).
           << "wait_line() {\n"
           << "  for i in $(seq 1200); do\n"
           << "    grep -qE \"$2\" \"$1\" 2>/dev/null && return 0\n"
           << "    sleep 0.05\n"
           << "  done\n"
           << "  return 1\n"
           << "}\n"
           << "lcm-logger -q -f --channel='EYELOOP_(ROBOT_STATE|VELOCITY_COMMAND|SERVO_STATUS)' "
              "--lcm-url=\"$URL\" wire.lcm & observer=$!\n"
           << "sleep 0.2\n"
           << body << "\n"
           << "sleep 0.2\n"
           << "kill -INT $observer; wait $observer\n";
    script.close();
    const int exit_code = test::RunInPrivateNetwork(network_, Path("scene.sh"), Path("scene.out"));
    ASSERT_EQ(exit_code, 0) << "scene.sh failed:\n" << test::ReadTextFile(Path("scene.out"));
  }

  // The exit code a scene wrote to NAME.rc.
  int ExitCode(const std::string& name) const {
    std::ifstream file(Path(name + ".rc"));
    int code = -1;
    file >> code;
    return code;
  }

  nlohmann::json Report(const std::string& name) const {
    std::ifstream file(Path(name + ".json"));
    if (!file) {
      ADD_FAILURE() << name << ".json not written; " << name << ".out:\n"
                    << test::ReadTextFile(Path(name + ".out"));
      return nlohmann::json::object();
    }
    return nlohmann::json::parse(file);
  }

  // The outputs of the processes, for failure messages.
  std::string Outputs(const std::vector<std::string>& names) const {
    std::string text;
    for (const std::string& name : names) {
      text += "--- " + name + ".out:\n" + test::ReadTextFile(Path(name + ".out"));
    }
    return text;
  }

  // The servo run to completion on one simulator with `robot_options`; checks the exits, the
  // convergence to `goal` from the simulator's truth, the images and the refusals. The servo
  // starts first and waits for the robot, so that the robot's clock (the faults' times) starts
  // with a servo ready, however long a loaded machine takes to start it. `servo_options`
  // replace the true eMc and Goal() (Servo).
  void ServoToCompletion(const std::string& robot_options, nlohmann::json* robot,
                         nlohmann::json* servo_report, const std::string& servo_options = "",
                         const Eigen::Isometry3d& goal = Goal(),
                         const std::string& robot_node = "simrobot --mode real-time") {
    RunScene(Servo(true, "servo", servo_options) +
             " & servo=$!\n"
             "wait_servo_ready\n" +
             Robot("robot", robot_options, robot_node) +
             " & robot=$!\n"
             "wait $servo; echo $? >servo.rc\n"
             "kill -TERM $robot; wait $robot; echo $? >robot.rc");
    ASSERT_EQ(ExitCode("servo"), 0) << Outputs({"servo", "robot"});
    ASSERT_EQ(ExitCode("robot"), 0) << Outputs({"servo", "robot"});
    *robot = Report("robot");
    *servo_report = Report("servo");
    EXPECT_EQ(servo_report->at("result"), "mission_complete");
    ExpectOnlyStaleRefusals(*robot);
    EXPECT_GT(robot->at("commands_accepted").get<int>(), 30);
    EXPECT_FALSE(robot->at("moving").get<bool>());
    // Every image decoded and every image the servo did not drop as late showed the tag,
    // unless the test hid it.
    EXPECT_EQ(servo_report->at("malformed").get<long>(), 0);
    if (robot->at("images_occluded").get<long>() == 0) {
      EXPECT_EQ(servo_report->at("not_detected").get<long>(), 0);
    }
    const servo::TagPoseError error = TrueErrorAtEnd(*robot, goal);
    std::printf("true error at the end: %.3f mm, %.4f deg\n", 1e3 * error.translation_m,
                error.rotation_rad / kDegree);
    EXPECT_LE(error.translation_m, kTargetTranslationM);
    EXPECT_LE(error.rotation_rad, kTargetRotationRad);
  }

  // The robot `node` and the servo, killed (SIGKILL) 2 s into servoing, while the arm moves
  // (the servo needs about 6 s for Goal(): gain 1 /s from 5.5 cm to 0.2 mm); the robot's report
  // 1.5 s later. Checks the exits, that the goal was not reached and that the watchdog stopped a
  // non-zero motion after the last command.
  void KillTheServoMidMotion(const std::string& node, nlohmann::json* robot) {
    RunScene(Robot("robot", "", node) + " & robot=$!\n" + Servo(true) +
             " & servo=$!\n"
             "wait_servoing 4\n"
             "kill -KILL $servo; wait $servo; echo $? >servo.rc\n"
             "sleep 1.5\n"
             "kill -TERM $robot; wait $robot; echo $? >robot.rc");
    ASSERT_EQ(ExitCode("servo"), 128 + SIGKILL) << "the servo ended before it was killed\n"
                                                << Outputs({"servo", "robot"});
    ASSERT_EQ(ExitCode("robot"), 0) << Outputs({"robot"});
    *robot = Report("robot");
    EXPECT_GT(TrueErrorAtEnd(*robot).translation_m, 1e-3) << "mid-motion";
    EXPECT_GE(robot->at("watchdog_stops").get<int>(), 1);
  }

  // The robot `node` (robot1) stopped 2 s into servoing, and a new one (robot2) started a second
  // later where the arm was (--resume robot1.json); checks that all three exited 0.
  void RestartTheRobotMidMission(const std::string& node) {
    RunScene(Robot("robot1", "", node) + " & robot1=$!\n" + Servo(true) +
             " & servo=$!\n"
             "wait_servoing 4\n"
             "kill -TERM $robot1; wait $robot1; echo $? >robot1.rc\n"
             "sleep 1\n" +
             Robot("robot2", "--resume robot1.json", node) +
             " & robot2=$!\n"
             "wait $servo; echo $? >servo.rc\n"
             "kill -TERM $robot2; wait $robot2; echo $? >robot2.rc");
    ASSERT_EQ(ExitCode("robot1"), 0) << Outputs({"robot1"});
    ASSERT_EQ(ExitCode("servo"), 0) << Outputs({"servo", "robot1", "robot2"});
    ASSERT_EQ(ExitCode("robot2"), 0) << Outputs({"robot2"});
  }

  // A loaded machine delays images (rendering, detection) and so the commands that answer
  // them; the robot's gate refuses those older than 100 ms as stale, as designed. No command
  // may be refused for any other reason (but `also_allowed`).
  static void ExpectOnlyStaleRefusals(const nlohmann::json& robot,
                                      const std::string& also_allowed = "") {
    long stale = 0;
    for (const auto& [reason, count] : robot.at("commands_refused").items()) {
      if (reason == "stale") {
        stale = count.get<long>();
      } else if (reason != also_allowed) {
        EXPECT_EQ(count.get<long>(), 0) << "commands refused as " << reason;
      }
    }
    if (stale > 0) {
      std::printf(
          "%ld of %ld commands refused as stale (more than 100 ms behind the robot's "
          "clock: a loaded machine)\n",
          stale, stale + robot.at("commands_accepted").get<long>());
    }
  }

  test::PrivateNetwork network_;
};

TEST_F(MultiProcessTest, ServoConvergesOnTheSimulatedRobotOverUdpm) {
  // The goal is far from the start view, so converging means moving.
  const servo::TagPoseError start = servo::MeasureTagPoseError(sim::NominalTagInCamera(), Goal());
  ASSERT_GT(start.translation_m, 0.05);
  ASSERT_GT(start.rotation_rad, 9.0 * kDegree);

  nlohmann::json robot, servo_report;
  ServoToCompletion("", &robot, &servo_report);
  if (HasFatalFailure()) return;
  // The images came over udpm://: the servo saw them all with the tag, and the commands it sent
  // are the ones the robot accepted and the observer saw.
  // are the ones the robot received and the observer saw (a datagram lost on the loopback is
  // possible, not likely).
  const long images = servo_report.at("images").get<long>();
  const long commands = servo_report.at("commands").get<long>();
  EXPECT_GT(images, 60);
  EXPECT_LE(images, robot.at("images_published").get<long>());
  // One command per image but the late ones (dropped) and those without a robot state.
  EXPECT_EQ(commands,
            images - servo_report.at("late").get<long>() - servo_report.at("waiting").get<long>());
  long received = robot.at("commands_accepted").get<long>();
  for (const auto& [reason, count] : robot.at("commands_refused").items()) {
    received += count.get<long>();
  }
  EXPECT_LE(received, commands);
  EXPECT_GE(received, commands - commands / 50);
  EXPECT_GT(servo_report.at("robot_states").get<long>(), 5 * images);
  const WireLog wire = ReadWireLog(Path("wire.lcm"));
  EXPECT_LE(static_cast<long>(wire.commands.size()), commands);
  EXPECT_GE(static_cast<long>(wire.commands.size()), commands - commands / 50);
  EXPECT_GT(wire.states.size(), 500u);
  // The servo, started first, waited: nothing commanded before the robot's first state.
  ASSERT_FALSE(wire.commands.empty());
  EXPECT_GT(wire.commands.front().received_utime, wire.states.front().received_utime);
  std::printf("%ld images (%ld late), %ld commands, %zu states on the wire, %.2f s of motion\n",
              images, servo_report.at("late").get<long>(), commands, wire.states.size(),
              1e-6 * static_cast<double>(Utime(robot, "last_motion_utime") -
                                         Utime(robot, "clock_start_utime")));
}

TEST_F(MultiProcessTest, ArmStopsWithinTheWatchdogTimeWhenTheServoIsKilled) {
  nlohmann::json robot;
  KillTheServoMidMotion("simrobot --mode real-time", &robot);
  if (HasFatalFailure()) return;
  // (Without latency the last command accepted is the last to take effect.)
  ASSERT_EQ(robot.at("command_latency_s").get<double>(), 0.0);
  const std::int64_t receipt = Utime(robot, "last_effected_command_receipt_utime");
  EXPECT_EQ(receipt, Utime(robot, "last_command_receipt_utime"));
  const std::int64_t stop = Utime(robot, "last_watchdog_stop_utime");
  const std::int64_t last_motion = Utime(robot, "last_motion_utime");
  ASSERT_GT(receipt, 0);
  EXPECT_GT(stop, receipt);
  EXPECT_FALSE(robot.at("moving").get<bool>());
  // The arm moved on for the watchdog time after the last command, and no longer.
  const std::int64_t watchdog_us = std::llround(1e6 * robot.at("watchdog_s").get<double>());
  const std::int64_t step_us = Utime(robot, "physics_step_us");
  std::printf("last command received at +%.3f s; arm still %.1f ms after it (watchdog %.0f ms)\n",
              1e-6 * static_cast<double>(receipt - Utime(robot, "clock_start_utime")),
              1e-3 * static_cast<double>(last_motion - receipt), 1e-3 * watchdog_us);
  EXPECT_GT(last_motion, receipt);
  EXPECT_LE(last_motion - receipt, watchdog_us + step_us);

  // The observer's view: the arm was moving when the last command arrived, the states say it
  // stopped within the watchdog time (+ a state period + clock jitter), then stayed still.
  const WireLog wire = ReadWireLog(Path("wire.lcm"));
  // The last command the robot accepted, by its stamp (later ones may have come stale).
  const std::int64_t last_stamp = Utime(robot, "last_command_utime");
  const auto last_accepted =
      std::find_if(wire.commands.begin(), wire.commands.end(),
                   [&](const CommandSample& command) { return command.utime == last_stamp; });
  ASSERT_NE(last_accepted, wire.commands.end());
  const std::int64_t last_command_seen = last_accepted->received_utime;
  // The robot reads its commands between physics steps, later than the observer when it is
  // descheduled; more than 50 ms apart, they would not be the same command.
  EXPECT_LT(std::abs(last_command_seen - receipt), 50'000)
      << "the observer and the robot disagree on when the last command arrived";
  std::int64_t last_moving_state = 0;
  long moving_after_command = 0, still_after = 0, moving_after_stop = 0;
  for (const StateSample& state : wire.states) {
    if (state.moving) last_moving_state = state.utime;
    if (state.utime > receipt && state.utime < last_motion && state.moving) ++moving_after_command;
    if (state.utime > last_motion) (state.moving ? moving_after_stop : still_after) += 1;
  }
  EXPECT_GT(moving_after_command, 0) << "the arm was not moving after the last command";
  EXPECT_EQ(moving_after_stop, 0);
  EXPECT_GT(still_after, 200) << "the robot ran 1.5 s at 200 states/s after the kill";
  std::printf(
      "observer: last moving state %.1f ms after the last command it saw (the robot "
      "received it %.1f ms after the observer)\n",
      1e-3 * static_cast<double>(last_moving_state - last_command_seen),
      1e-3 * static_cast<double>(receipt - last_command_seen));
  EXPECT_LE(last_moving_state - std::max(last_command_seen, receipt), watchdog_us + 5'000);
}

TEST_F(MultiProcessTest, ServoWaitsForARestartedRobotThenCompletesTheMission) {
  // The robot stops 1.5 s into servoing and a new one starts a second later where the arm was
  // (--resume: its joints and the tag's pose from the first one's report).
  RestartTheRobotMidMission("simrobot --mode real-time");
  if (HasFatalFailure()) return;
  const nlohmann::json robot1 = Report("robot1"), robot2 = Report("robot2"),
                       servo_report = Report("servo");
  // The first robot left mid-mission; the second one started where the arm was, with the tag
  // where it was.
  const servo::TagPoseError left_at = TrueErrorAtEnd(robot1);
  EXPECT_GT(left_at.translation_m, 1e-3);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(robot2.at("initial_joints")[i].get<double>(),
              robot1.at("true_joints")[i].get<double>())
        << "joint " << i;
  }
  EXPECT_TRUE(PoseFromJson(robot2.at("fMo")).isApprox(PoseFromJson(robot1.at("fMo")), 1e-12));
  EXPECT_GT(robot1.at("commands_accepted").get<int>(), 0);
  const servo::TagPoseError error = TrueErrorAtEnd(robot2);
  std::printf(
      "robot stopped %.2f mm from the goal; after the restart, true error %.3f mm, %.4f "
      "deg\n",
      1e3 * left_at.translation_m, 1e3 * error.translation_m, error.rotation_rad / kDegree);
  EXPECT_EQ(servo_report.at("result"), "mission_complete");
  EXPECT_LE(error.translation_m, kTargetTranslationM);
  EXPECT_LE(error.rotation_rad, kTargetRotationRad);
  EXPECT_GT(robot2.at("commands_accepted").get<int>(), 30);
  ExpectOnlyStaleRefusals(robot1);
  ExpectOnlyStaleRefusals(robot2);
  // The servo saw one gap of at least the second the robot was away (a loaded machine may add
  // shorter ones, over the 0.5 s robot timeout), and servoed after it.
  const std::int64_t robot2_start = Utime(robot2, "clock_start_utime");
  long long_gaps = 0;
  for (const nlohmann::json& gap : servo_report.at("image_gaps")) {
    if (gap.at("gap_s").get<double>() < 1.0) continue;
    ++long_gaps;
    EXPECT_LT(gap.at("after_image_utime").get<std::int64_t>(), robot2_start);
    EXPECT_GE(gap.at("before_image_utime").get<std::int64_t>(), robot2_start);
  }
  EXPECT_EQ(long_gaps, 1) << servo_report.at("image_gaps").dump();
  EXPECT_GT(servo_report.at("detected").get<long>(), 60);

  // On the wire: no command while there was no robot (from shortly after the first robot's
  // last state, allowing for the images in flight, to the second one's first state), and the
  // first command after it is the smooth start's zero, where the last before was not.
  const WireLog wire = ReadWireLog(Path("wire.lcm"));
  std::int64_t robot1_last_state = 0, robot2_first_state = 0;
  for (const StateSample& state : wire.states) {
    if (state.utime < robot2_start) robot1_last_state = state.received_utime;
    if (state.utime >= robot2_start && robot2_first_state == 0) {
      robot2_first_state = state.received_utime;
    }
  }
  ASSERT_GT(robot1_last_state, 0);
  ASSERT_GT(robot2_first_state, robot1_last_state + 1'000'000);
  long during_gap = 0;
  const CommandSample* last_before = nullptr;
  const CommandSample* first_after = nullptr;
  for (const CommandSample& command : wire.commands) {
    if (command.received_utime > robot1_last_state + 200'000 &&
        command.received_utime < robot2_first_state) {
      ++during_gap;
    }
    if (command.utime < robot2_start) last_before = &command;
    if (command.utime >= robot2_start && first_after == nullptr) first_after = &command;
  }
  EXPECT_EQ(during_gap, 0);
  ASSERT_NE(last_before, nullptr);
  ASSERT_NE(first_after, nullptr);
  std::printf(
      "commands: %.3g before the robot left, %.3g first after it came back (%.0f ms "
      "after its first state)\n",
      last_before->twist_norm, first_after->twist_norm,
      1e-3 * static_cast<double>(first_after->received_utime - robot2_first_state));
  EXPECT_GT(first_after->received_utime, robot2_first_state);
  EXPECT_GT(last_before->twist_norm, 1e-4);
  EXPECT_LT(first_after->twist_norm, 0.1 * last_before->twist_norm);
}

// A board of the camera issue, rendered by the simulator from the same target file the servo
// reads: the servo reaches Goal() for the board's page (the tag's goal, in the page frame),
// tilted by 15 degrees about the page's x axis, within the issue's 0.5 mm / 0.1 deg of the
// simulator's truth. (Seen frontally, a 7x5 ChArUco board's single-image rotation is worse: the
// servo stops 0.12 deg off, the estimate's own error there.)
struct BoardCase {
  const char* name;
  const char* file;  // the target file's JSON
  sim::PrintedTarget (*printed)();
};

class MultiProcessBoardTest : public MultiProcessTest,
                              public ::testing::WithParamInterface<BoardCase> {};

TEST_P(MultiProcessBoardTest, ServoConvergesOnTheBoardTheSimulatorRenders) {
  std::ofstream(Path("board.json")) << GetParam().file << "\n";
  const Eigen::Isometry3d goal = Goal() *
                                 Eigen::AngleAxisd(15.0 * kDegree, Eigen::Vector3d::UnitX()) *
                                 GetParam().printed().pMo;
  nlohmann::json robot, servo_report;
  // 4 rays per pixel: a board covers five times the tag's pixels, and at 16 rays takes 35-55 ms
  // to render here (the tag 12 ms), which a loaded machine would make late.
  ServoToCompletion("--target-file board.json --samples 16", &robot, &servo_report,
                    "--eMc eMc.json --target-file board.json --goal " + PoseText(goal), goal);
  if (HasFatalFailure()) return;
  EXPECT_GT(servo_report.at("detected").get<long>(), 30);
}

INSTANTIATE_TEST_SUITE_P(
    Boards, MultiProcessBoardTest,
    ::testing::Values(
        BoardCase{"charuco",
                  R"({"target": "charuco", "board": [7, 5], "square": 0.03, "marker": 0.022,)"
                  R"( "dictionary": "5X5_100"})",
                  [] { return sim::PrintedCharuco(test::SevenByFiveCharuco()); }},
        BoardCase{"apriltag_grid",
                  R"({"target": "apriltag-grid", "board": [3, 2], "tag-size": 0.04,)"
                  R"( "spacing": 0.06})",
                  [] {
                    vision::AprilTagGridOptions grid;
                    grid.cols = 3;
                    grid.rows = 2;
                    grid.tag_size_m = 0.04;
                    grid.spacing_m = 0.06;
                    return sim::PrintedAprilTagGrid(grid);
                  }}),
    [](const ::testing::TestParamInfo<BoardCase>& info) { return std::string(info.param.name); });

// Issue 17: `eyeloop robot` on ViSP's own simulated robots, their kinematics, joint limits and
// control threads independent of eyeloop's arm model: the servo reaches its goal within the
// issue's 0.5 mm / 0.1 deg of the driver's true pose.
class MultiProcessDriverTest : public MultiProcessTest,
                               public ::testing::WithParamInterface<const char*> {};

TEST_P(MultiProcessDriverTest, ServoConvergesOnViSPsSimulatedRobot) {
  nlohmann::json robot, servo_report;
  ServoToCompletion("", &robot, &servo_report, "", Goal(),
                    std::string("robot --driver ") + GetParam());
  if (HasFatalFailure()) return;
  EXPECT_EQ(robot.at("driver_saturated_twists").get<long>(), 0);
}

TEST_P(MultiProcessDriverTest, ConvergesWithThirtyPercentOfTheFramesDroppedAndALatency) {
  nlohmann::json robot, servo_report;
  ServoToCompletion("--drop-frames 0.3 --latency 0.1", &robot, &servo_report, "", Goal(),
                    std::string("robot --driver ") + GetParam());
  if (HasFatalFailure()) return;
  const double dropped = robot.at("images_dropped").get<double>();
  const double published = robot.at("images_published").get<double>();
  std::printf("%.0f images dropped, %.0f published (%.1f %%), 100 ms of command latency\n", dropped,
              published, 100.0 * dropped / (dropped + published));
  EXPECT_NEAR(dropped / (dropped + published), 0.3, 0.1);
}

TEST_P(MultiProcessDriverTest, TheArmStopsWhenTheServoIsKilled) {
  nlohmann::json robot;
  KillTheServoMidMotion(std::string("robot --driver ") + GetParam(), &robot);
  if (HasFatalFailure()) return;
  EXPECT_FALSE(robot.at("moving").get<bool>());
  const std::int64_t receipt = Utime(robot, "last_command_receipt_utime");
  const std::int64_t last_motion = Utime(robot, "last_motion_utime");
  const std::int64_t watchdog_us = std::llround(1e6 * robot.at("watchdog_s").get<double>());
  std::printf("%s: arm still %.1f ms after the last command (watchdog %.0f ms)\n", GetParam(),
              1e-3 * static_cast<double>(last_motion - receipt), 1e-3 * watchdog_us);
  // The watchdog commands the stop 100 ms after the last command; ViSP's simulators apply it at
  // their next 10 ms control step and report the joints at rest at the one after (102-112 ms
  // measured).
  EXPECT_GT(last_motion, receipt);
  EXPECT_LE(last_motion - receipt, watchdog_us + Utime(robot, "physics_step_us") + 20'000);
  long moving_after_stop = 0, still_after = 0;
  for (const StateSample& state : ReadWireLog(Path("wire.lcm")).states) {
    if (state.utime > last_motion) (state.moving ? moving_after_stop : still_after) += 1;
  }
  EXPECT_EQ(moving_after_stop, 0);
  EXPECT_GT(still_after, 200);
}

// The bridge stopped 2 s into servoing and restarted a second later where the arm was (--resume:
// a simulated driver moves to the first one's last joints, and renders the target where it
// was): the servo follows the new robot session and completes the mission.
TEST_P(MultiProcessDriverTest, TheServoResumesWhenTheBridgeIsRestarted) {
  RestartTheRobotMidMission(std::string("robot --driver ") + GetParam());
  if (HasFatalFailure()) return;
  const nlohmann::json robot1 = Report("robot1"), robot2 = Report("robot2"),
                       servo_report = Report("servo");
  const servo::TagPoseError left_at = TrueErrorAtEnd(robot1);
  EXPECT_GT(left_at.translation_m, 1e-3) << "the first bridge left mid-mission";
  EXPECT_TRUE(PoseFromJson(robot2.at("fMo")).isApprox(PoseFromJson(robot1.at("fMo")), 1e-12));
  EXPECT_NE(robot1.at("session_id"), robot2.at("session_id"));
  EXPECT_EQ(servo_report.at("result"), "mission_complete");
  EXPECT_EQ(servo_report.at("robot_sessions").get<long>(), 2);
  const servo::TagPoseError error = TrueErrorAtEnd(robot2);
  std::printf(
      "%s: bridge stopped %.2f mm from the goal; after its restart, true error %.3f mm, "
      "%.4f deg\n",
      GetParam(), 1e3 * left_at.translation_m, 1e3 * error.translation_m,
      error.rotation_rad / kDegree);
  EXPECT_LE(error.translation_m, kTargetTranslationM);
  EXPECT_LE(error.rotation_rad, kTargetRotationRad);
  EXPECT_GT(robot2.at("commands_accepted").get<int>(), 30);
  ExpectOnlyStaleRefusals(robot1);
  ExpectOnlyStaleRefusals(robot2);
}

// The arm stops on a fault mid-motion (--arm-fault, as an emergency stop): its states say so,
// the servo stops commanding, says why and exits 1, and the bridge exits 1 a second later.
TEST_P(MultiProcessDriverTest, AFaultOnTheStatesStopsTheServo) {
  RunScene(Servo(true) +
           " & servo=$!\n"
           "wait_servo_ready\n" +
           Robot("robot", "--arm-fault 3", std::string("robot --driver ") + GetParam()) +
           " & robot=$!\n"
           "wait $servo; echo $? >servo.rc\n"
           "wait $robot; echo $? >robot.rc");
  ASSERT_EQ(ExitCode("servo"), 1) << Outputs({"servo", "robot"});
  ASSERT_EQ(ExitCode("robot"), 1) << Outputs({"servo", "robot"});
  const nlohmann::json robot = Report("robot"), servo_report = Report("servo");
  EXPECT_EQ(robot.at("result"), "arm_fault");
  EXPECT_EQ(robot.at("fault"), "an emergency stop (the simulated fault at 3 s)");
  EXPECT_EQ(servo_report.at("result"), "robot_fault");
  EXPECT_THAT(servo_report.at("robot_fault").get<std::string>(),
              ::testing::EndsWith(": an emergency stop (the simulated fault at 3 s)"));
  EXPECT_THAT(test::ReadTextFile(Path("servo.out")),
              ::testing::HasSubstr("the robot stopped its arm on a fault"));
  EXPECT_GT(TrueErrorAtEnd(robot).translation_m, 1e-3) << "mid-motion";
  EXPECT_FALSE(robot.at("moving").get<bool>());
  const std::int64_t fault_utime = Utime(robot, "fault_utime");
  EXPECT_LE(Utime(robot, "last_motion_utime"),
            fault_utime + Utime(robot, "physics_step_us") + 20'000);
  ExpectOnlyStaleRefusals(robot, "arm_fault");
  // On the wire: every state from the fault on carries it, for about the second the bridge
  // lingers; the servo's last non-zero command went out before it heard of the fault.
  const WireLog wire = ReadWireLog(Path("wire.lcm"));
  std::int64_t first_fault_received = 0;
  long faulted = 0;
  for (const StateSample& state : wire.states) {
    // The state stamped at the fault's step may go out before the step takes it.
    if (state.utime != fault_utime) {
      EXPECT_EQ(state.faulted, state.utime > fault_utime) << "state " << state.seq;
    }
    if (state.faulted && first_fault_received == 0) first_fault_received = state.received_utime;
    faulted += state.faulted ? 1 : 0;
  }
  EXPECT_GT(faulted, 150) << "a second of states at 200 Hz";
  ASSERT_GT(first_fault_received, 0);
  std::int64_t last_moving_command = 0;
  for (const CommandSample& command : wire.commands) {
    if (command.twist_norm > 0.0) last_moving_command = command.received_utime;
  }
  std::printf("%s: last non-zero command %.1f ms after the first faulted state on the wire\n",
              GetParam(), 1e-3 * static_cast<double>(last_moving_command - first_fault_received));
  EXPECT_LE(last_moving_command, first_fault_received + 20'000);
}

INSTANTIATE_TEST_SUITE_P(Drivers, MultiProcessDriverTest,
                         ::testing::Values("visp-viper850-sim", "visp-afma6-sim",
                                           "visp-camera-sim"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST_F(MultiProcessTest, ConvergesWithThirtyPercentOfTheFramesDropped) {
  nlohmann::json robot, servo_report;
  ServoToCompletion("--drop-frames 0.3", &robot, &servo_report);
  if (HasFatalFailure()) return;
  const double dropped = robot.at("images_dropped").get<double>();
  const double published = robot.at("images_published").get<double>();
  std::printf("%.0f images dropped, %.0f published (%.1f %%); the servo got %ld\n", dropped,
              published, 100.0 * dropped / (dropped + published),
              servo_report.at("images").get<long>());
  // RR-3507's slots: 26 % of the first 600, 22-31 % of the first 100 to 600.
  EXPECT_NEAR(dropped / (dropped + published), 0.3, 0.1);
  EXPECT_LE(servo_report.at("images").get<double>(), published);
}

TEST_F(MultiProcessTest, ConvergesWithAHundredMillisecondsOfCommandLatency) {
  nlohmann::json robot, servo_report;
  ServoToCompletion("--latency 0.1", &robot, &servo_report);
  if (HasFatalFailure()) return;
  EXPECT_EQ(Utime(robot, "last_command_effect_utime") -
                Utime(robot, "last_effected_command_receipt_utime"),
            100'000);
  // On the wire: the arm does not move before 100 ms after the first non-zero command (later
  // when the first commands came stale).
  const WireLog wire = ReadWireLog(Path("wire.lcm"));
  const auto command = std::find_if(wire.commands.begin(), wire.commands.end(),
                                    [](const CommandSample& c) { return c.twist_norm > 0.0; });
  const auto state = std::find_if(wire.states.begin(), wire.states.end(),
                                  [](const StateSample& s) { return s.moving; });
  ASSERT_NE(command, wire.commands.end());
  ASSERT_NE(state, wire.states.end());
  std::printf("first motion %.1f ms after the first non-zero command\n",
              1e-3 * static_cast<double>(state->utime - command->received_utime));
  EXPECT_GE(state->utime - command->received_utime, 100'000 - 10'000);
}

TEST_F(MultiProcessTest, StopsWhileTheTagIsOccludedThenResumes) {
  // Occluded from 3 s to 4 s of the robot's clock, mid-mission (about 6 s, longer on a loaded
  // machine).
  nlohmann::json robot, servo_report;
  ServoToCompletion("--occlude 3,1", &robot, &servo_report);
  if (HasFatalFailure()) return;
  const long occluded = robot.at("images_occluded").get<long>();
  const long lost = servo_report.at("target_lost_images").get<long>();
  std::printf("%ld images occluded, %ld seen without the tag, %ld detections after\n", occluded,
              lost, servo_report.at("detected_after_last_target_lost").get<long>());
  const std::int64_t start = Utime(robot, "clock_start_utime") + 3'000'000;
  const std::int64_t end = start + 1'000'000;
  // The robot's images during the second (30 Hz, fewer when rendering falls behind), seen by
  // the servo without the tag (but for late frames) within the second, and the tag found again
  // after it.
  EXPECT_GE(occluded, 15);
  EXPECT_LE(occluded, 31);
  EXPECT_GE(lost, occluded / 2);
  EXPECT_LE(lost, occluded);
  EXPECT_GE(Utime(servo_report, "first_target_lost_image_utime"), start);
  EXPECT_LT(Utime(servo_report, "last_target_lost_image_utime"), end);
  EXPECT_GT(Utime(servo_report, "last_target_lost_image_utime") -
                Utime(servo_report, "first_target_lost_image_utime"),
            800'000);
  EXPECT_GT(servo_report.at("detected_after_last_target_lost").get<long>(), 30);

  // On the wire (robot clock): moving in the 2 s before the occlusion (on a loaded machine the
  // arm moves in fits, when the servo's images come late and its commands stale), still from
  // shortly after it began
  // (the last images with the tag still in flight, or the watchdog when the zero command came
  // stale) to its end, then moving again.
  const WireLog wire = ReadWireLog(Path("wire.lcm"));
  long moving_before = 0, still_during = 0, moving_during = 0, moving_after = 0;
  std::int64_t last_moving_in_occlusion = start;
  for (const StateSample& state : wire.states) {
    if (state.utime >= start - 2'000'000 && state.utime < start && state.moving) ++moving_before;
    if (state.utime >= start && state.utime < end && state.moving) {
      last_moving_in_occlusion = std::max(last_moving_in_occlusion, state.utime);
    }
    if (state.utime >= start + 300'000 && state.utime < end) {
      (state.moving ? moving_during : still_during) += 1;
    }
    if (state.utime >= end && state.moving) ++moving_after;
  }
  std::printf("the arm last moved %.0f ms into the occlusion (0: it was still when it began)\n",
              1e-3 * static_cast<double>(last_moving_in_occlusion - start));
  EXPECT_GT(moving_before, 0) << "the arm was not moving when the tag was occluded";
  EXPECT_EQ(moving_during, 0);
  EXPECT_GT(still_during, 120);
  EXPECT_GT(moving_after, 50);
  long nonzero_commands_during = 0;
  for (const CommandSample& command : wire.commands) {
    if (command.utime >= start + 300'000 && command.utime < end && command.twist_norm > 0.0) {
      ++nonzero_commands_during;
    }
  }
  EXPECT_EQ(nonzero_commands_during, 0);
}

// The recalibration test's mission: the camera turned about the tag's centre by 15 degrees
// about its x axis, then about its y axis (from the start view, sim::NominalTagInCamera), then
// Goal(). Rotations about two axes determine eMc; these directions keep the Viper's joints inside
// their limits from its home pose.
// `both_ways`: each turn, then its opposite (four turns), for more rotation to estimate from.
std::string RecalibrationMission(bool both_ways = false) {
  const auto turned = [](const Eigen::Vector3d& axis, double degrees) {
    // The camera c' turned by R about the tag's centre p: cMc' = (R, p - R p).
    const Eigen::Isometry3d cMo = sim::NominalTagInCamera();
    Eigen::Isometry3d cMc_turned = Eigen::Isometry3d::Identity();
    cMc_turned.linear() = Eigen::AngleAxisd(degrees * kDegree, axis).toRotationMatrix();
    cMc_turned.translation() = cMo.translation() - cMc_turned.linear() * cMo.translation();
    return cMc_turned.inverse() * cMo;
  };
  std::vector<std::pair<std::string, Eigen::Isometry3d>> mission = {
      {"turned about x", turned(Eigen::Vector3d::UnitX(), -15.0)},
      {"turned about y", turned(Eigen::Vector3d::UnitY(), 15.0)}};
  if (both_ways) {
    mission.push_back({"turned back about x", turned(Eigen::Vector3d::UnitX(), 15.0)});
    mission.push_back({"turned back about y", turned(Eigen::Vector3d::UnitY(), -15.0)});
  }
  mission.push_back({"goal", Goal()});
  nlohmann::json goals = nlohmann::json::array();
  for (const auto& [name, cdMo] : mission) {
    const Eigen::Vector4d q = eyeloop::QuaternionWxyz(cdMo.linear());
    goals.push_back({{"name", name},
                     {"cdMo",
                      {{"translation",
                        {cdMo.translation().x(), cdMo.translation().y(), cdMo.translation().z()}},
                       {"quaternion_wxyz", {q(0), q(1), q(2), q(3)}}}}});
  }
  return nlohmann::json({{"goals", goals}}).dump(2) + "\n";
}

// Issue 17: online recalibration from a 5 deg / 20 mm wrong eMc on ViSP's simulated Afma6
// gantry, through `eyeloop robot`, on a mission of four 15-degree turns, ends within
// 0.1 deg / 1 mm of the true eMc.
TEST_F(MultiProcessTest, RecalibrationOnViSPsSimulatedAfma6EndsNearTheTrueHandEye) {
  const Eigen::Isometry3d true_eMc = sim::SimRobotOptions().eMc;
  const Eigen::Isometry3d wrong_eMc = WrongHandEye(5.0, 20.0);
  WriteHandEye(Path("wrong_eMc.json"), wrong_eMc);
  std::ofstream(Path("mission.json")) << RecalibrationMission(true);
  RunScene(Servo(true, "servo",
                 "--eMc wrong_eMc.json --mission mission.json --gain 2 --recalibrate "
                 "--excitation 0") +
           " & servo=$!\n"
           "wait_servo_ready\n" +
           Robot("robot", "", "robot --driver visp-afma6-sim") +
           " & robot=$!\n"
           "wait $servo; echo $? >servo.rc\n"
           "kill -TERM $robot; wait $robot; echo $? >robot.rc");
  ASSERT_EQ(ExitCode("servo"), 0) << Outputs({"servo", "robot"});
  ASSERT_EQ(ExitCode("robot"), 0) << Outputs({"robot"});
  const nlohmann::json servo_report = Report("servo");
  EXPECT_EQ(servo_report.at("result"), "mission_complete");
  const HandEyeDistance end = Distance(PoseFromJson(servo_report.at("eMc")), true_eMc);
  const servo::TagPoseError error = TrueErrorAtEnd(Report("robot"));
  std::printf(
      "Afma6: eMc %.3f deg %.2f mm off the truth at the end (from 5 deg, 20 mm); "
      "true error at the end %.3f mm, %.4f deg\n",
      end.rotation_rad / kDegree, 1e3 * end.translation_m, 1e3 * error.translation_m,
      error.rotation_rad / kDegree);
  EXPECT_LT(end.rotation_rad, 0.1 * kDegree);
  EXPECT_LT(end.translation_m, 1e-3);
  EXPECT_LE(error.translation_m, kTargetTranslationM);
  EXPECT_LE(error.rotation_rad, kTargetRotationRad);
}

TEST_F(MultiProcessTest, RecalibrationResumesFromItsStateWhenTheServoIsRestarted) {
  // The servo starts 5 degrees and 20 mm off the true eMc and recalibrates online (default
  // thresholds and steps) on RecalibrationMission(), instead of the servo's own initial motions
  // (--excitation 0), with gain 2 /s to halve the time (real time). It is killed (SIGKILL: no
  // chance to save anything on the way out) after its first eMc update, restarted with the
  // same state file, and completes the mission.
  const Eigen::Isometry3d true_eMc = sim::SimRobotOptions().eMc;
  const Eigen::Isometry3d wrong_eMc = WrongHandEye(5.0, 20.0);
  WriteHandEye(Path("wrong_eMc.json"), wrong_eMc);
  std::ofstream(Path("mission.json")) << RecalibrationMission();
  const std::string options =
      "--eMc wrong_eMc.json --mission mission.json --gain 2 --recalibration-state state.json "
      "--excitation 0";
  RunScene(Servo(true, "servo1", options) +
           " & servo=$!\n"
           "wait_servo_ready servo1.out\n" +
           Robot("robot") +
           " & robot=$!\n"
           "wait_line servo1.out 'eMc update'\n"
           "kill -KILL $servo; wait $servo; echo $? >servo1.rc\n"
           "cp state.json state_at_kill.json\n" +
           Servo(true, "servo2", options) +
           " & servo=$!\n"
           "wait $servo; echo $? >servo2.rc\n"
           "kill -TERM $robot; wait $robot; echo $? >robot.rc");
  ASSERT_EQ(ExitCode("servo1"), 128 + SIGKILL) << "the servo ended before it was killed\n"
                                               << Outputs({"servo1", "robot"});
  ASSERT_EQ(ExitCode("servo2"), 0) << Outputs({"servo1", "servo2", "robot"});
  ASSERT_EQ(ExitCode("robot"), 0) << Outputs({"robot"});

  // What the first servo left: some motions, an estimate usable and better than where it
  // started.
  const calib::OnlineHandEye at_kill = io::LoadOnlineHandEye(Path("state_at_kill.json"));
  const calib::OnlineEstimate saved = at_kill.Solve();
  const long accepted_at_kill = static_cast<long>(at_kill.keyframes().counts().accepted);
  ASSERT_GT(accepted_at_kill, 0);
  ASSERT_TRUE(saved.usable()) << saved.estimate.message;

  // The restarted servo resumed from it: its first lines and its report say so, and it started
  // from the saved estimate, not from --eMc.
  const std::string resumed = "recalibration: resumed from state.json, " +
                              std::to_string(accepted_at_kill) + " motions accepted";
  const std::string servo2_out = test::ReadTextFile(Path("servo2.out"));
  const size_t resumed_at = servo2_out.find(resumed);
  EXPECT_NE(resumed_at, std::string::npos) << Outputs({"servo2"});
  EXPECT_LT(resumed_at, servo2_out.find("goal 1/")) << "not before servoing";
  EXPECT_NE(servo2_out.find("the servo starts from eMc"), std::string::npos);
  EXPECT_NE(servo2_out.find("(the state's estimate)"), std::string::npos) << servo2_out;
  const nlohmann::json servo2 = Report("servo2");
  const nlohmann::json& recalibration = servo2.at("recalibration");
  EXPECT_EQ(recalibration.at("motions_at_start").get<long>(), accepted_at_kill);
  EXPECT_GT(recalibration.at("motions_accepted").get<long>(), accepted_at_kill);
  const Eigen::Isometry3d restart_eMc = PoseFromJson(servo2.at("initial_eMc"));
  EXPECT_TRUE(restart_eMc.isApprox(saved.eMc(), 1e-12));
  const Eigen::Isometry3d final_eMc = PoseFromJson(servo2.at("eMc"));

  const HandEyeDistance wrong = Distance(wrong_eMc, true_eMc);
  const HandEyeDistance restart = Distance(restart_eMc, true_eMc);
  const HandEyeDistance end = Distance(final_eMc, true_eMc);
  std::printf(
      "eMc off the truth: %.2f deg %.1f mm at the start; the estimate at the kill (%ld "
      "motions) and at the restart %.2f deg %.1f mm; at the end (%ld motions, %ld updates) "
      "%.2f deg %.1f mm\n",
      wrong.rotation_rad / kDegree, 1e3 * wrong.translation_m, accepted_at_kill,
      restart.rotation_rad / kDegree, 1e3 * restart.translation_m,
      recalibration.at("motions_accepted").get<long>(),
      recalibration.at("handeye_updates").get<long>(), end.rotation_rad / kDegree,
      1e3 * end.translation_m);
  EXPECT_NEAR(wrong.rotation_rad, 5.0 * kDegree, 1e-9);
  EXPECT_NEAR(wrong.translation_m, 0.020, 1e-9);
  EXPECT_LT(restart.rotation_rad, 0.5 * wrong.rotation_rad);
  EXPECT_LT(restart.translation_m, 0.5 * wrong.translation_m);
  EXPECT_LT(end.rotation_rad, 0.5 * wrong.rotation_rad);
  EXPECT_LT(end.translation_m, 0.5 * wrong.translation_m);

  // The mission completed on the simulator's truth.
  const nlohmann::json robot = Report("robot");
  EXPECT_EQ(servo2.at("result"), "mission_complete");
  const servo::TagPoseError error = TrueErrorAtEnd(robot);
  std::printf("true error at the end: %.3f mm, %.4f deg\n", 1e3 * error.translation_m,
              error.rotation_rad / kDegree);
  EXPECT_LE(error.translation_m, kTargetTranslationM);
  EXPECT_LE(error.rotation_rad, kTargetRotationRad);
  // The robot refuses the restarted servo's commands until the killed one's session is
  // released (1 s without a command).
  ExpectOnlyStaleRefusals(robot, "foreign_session");
  EXPECT_FALSE(robot.at("moving").get<bool>());
}

// A state file the servo cannot continue from is refused before anything starts, with the
// file's name, what is wrong, and how to start afresh; the file is left as it was. (No network
// is needed: the servo checks the state before it opens LCM, and memq:// would be refused too,
// with another message.)
class RecalibrationStateTest : public test::CliFixture {};

TEST_F(RecalibrationStateTest, ServoRefusesAStateItCannotContinueFrom) {
  WriteHandEye(Path("eMc.json"), sim::SimRobotOptions().eMc);
  calib::OnlineOptions exponential;
  exponential.forgetting = calib::Forgetting::kExponential;
  io::SaveOnlineHandEye(Path("exponential.json"), calib::OnlineHandEye(exponential));
  std::ofstream(Path("truncated.json")) << io::OnlineHandEyeToJson(calib::OnlineHandEye().state()).substr(0, 200);
  struct Case {
    std::string file;
    std::string problem;  // in the message
  };
  for (const Case& c : {Case{"truncated.json", "JSON"}, Case{"eMc.json", "format"},
                        Case{"exponential.json", "forgetting"}}) {
    const std::string before = test::ReadTextFile(Path(c.file));
    const test::CommandResult result =
        Run("servo", {"--eMc", Path("eMc.json"), "--recalibration-state", Path(c.file), "--lcm-url",
                      "memq://", "--quiet"});
    EXPECT_EQ(result.exit_code, 2) << c.file << ": " << result.err;
    EXPECT_NE(result.err.find(Path(c.file)), std::string::npos) << result.err;
    EXPECT_NE(result.err.find(c.problem), std::string::npos) << result.err;
    EXPECT_NE(result.err.find("delete the file to start the recalibration afresh"),
              std::string::npos)
        << result.err;
    EXPECT_EQ(test::ReadTextFile(Path(c.file)), before) << c.file << " was changed";
  }
  // The step and the thresholds are refused without recalibration.
  const test::CommandResult result = Run(
      "servo", {"--eMc", Path("eMc.json"), "--max-handeye-step", "1,3", "--lcm-url", "memq://"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("--max-handeye-step: only with --recalibrate"), std::string::npos)
      << result.err;
}

// Both nodes open LCM through one helper (app/lcm_connection.h): a URL that cannot work is bad
// input (exit 2), one LCM cannot open (here udpm:// in a namespace without a multicast route:
// nothing can leave it) a failure (exit 1), each with a message that says which.
TEST_F(MultiProcessTest, NodesRefuseAnLcmUrlTheyCannotUseWithAClearMessage) {
  for (const std::string command : {"servo", "simrobot"}) {
    const std::vector<std::string> node = command == "servo"
                                              ? std::vector<std::string>{"--eMc", Path("eMc.json")}
                                              : std::vector<std::string>{"--duration", "0.1"};
    for (const auto& [url, message] :
         {std::pair<std::string, std::string>{"memq://",
                                              "memq:// delivers only within one process"},
          {"239.255.76.67:7667", "not an LCM URL"},
          {"udpn://239.255.76.67:7667", "LCM has no provider 'udpn'"}}) {
      std::vector<std::string> arguments = node;
      arguments.insert(arguments.end(), {"--lcm-url", url});
      const test::CommandResult result = Run(command, arguments);
      EXPECT_EQ(result.exit_code, 2) << command << " " << url << ": " << result.err;
      EXPECT_NE(result.err.find("eyeloop " + command + ": --lcm-url '" + url + "': " + message),
                std::string::npos)
          << result.err;
    }
    std::string line = network_.unshare + " " +
                       test::ShellQuote(std::string(EYELOOP_BINARY_DIR) + "/bin/eyeloop") + " " +
                       command;
    for (const std::string& argument : node) line += " " + test::ShellQuote(argument);
    line += " --lcm-url " + test::ShellQuote(test::kPrivateLcmUrl) + " >/dev/null 2>" +
            test::ShellQuote(Path("stderr.txt"));
    const int status = std::system(line.c_str());
    const std::string err = test::ReadTextFile(Path("stderr.txt"));
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << command << ": " << err;
    EXPECT_NE(err.find("eyeloop " + command + ": cannot open LCM '" + test::kPrivateLcmUrl +
                       "': LCM's reason is above"),
              std::string::npos)
        << err;
  }
}

// The simulator's faults in lockstep, in process: the dropped slots are stepped past, the
// occluded images show no tag.
TEST(SimRobotFaultOptionsTest, LockstepSkipsTheDroppedSlotsAndHidesTheOccludedTag) {
  sim::SimRobotOptions options;
  options.camera.samples_per_pixel = 1;
  options.image_drop_fraction = 0.3;
  options.occlusion_start_s = 0.5;
  options.occlusion_duration_s = 0.5;
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  struct Images {
    void On(const lcm::ReceiveBuffer*, const std::string&,
            const eyeloop_msgs::camera_image_t* image) {
      received.push_back(*image);
    }
    std::vector<eyeloop_msgs::camera_image_t> received;
  } images;
  lcm.subscribe(messages::kCameraImageChannel, &Images::On, &images);
  sim::SimRobotNode node(lcm, options);
  const std::int64_t start = node.robot().clock_start_utime();
  for (int k = 0; k < 40; ++k) {
    node.AdvanceToNextImage();
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  ASSERT_EQ(images.received.size(), 40u);
  // The images are those of the slots DropsImage keeps, in order, each at the first physics
  // step (1 ms) at or after its due time k / 30 s.
  std::vector<std::int64_t> kept;
  long dropped = 0;
  for (std::int64_t slot = 0; kept.size() < 40; ++slot) {
    if (sim::DropsImage(options, slot)) {
      ++dropped;
    } else {
      kept.push_back(start + static_cast<std::int64_t>(std::ceil(slot * 1e6 / 30.0 / 1e3)) * 1000);
    }
  }
  EXPECT_EQ(node.images_dropped(), dropped);
  EXPECT_GT(dropped, 5);
  const vision::CameraIntrinsics intrinsics = vision::MakeIntrinsicsWithoutDistortion(
      options.camera.px, options.camera.py, options.camera.u0, options.camera.v0);
  vision::AprilTagOptions tag = servo::ServoNodeOptions::DefaultTagOptions();
  tag.quad_decimate = 2.0f;  // as eyeloop servo detects
  vision::AprilTagEstimator estimator(tag);
  long occluded = 0;
  for (size_t k = 0; k < images.received.size(); ++k) {
    const eyeloop_msgs::camera_image_t& message = images.received[k];
    EXPECT_EQ(message.utime, kept[k]) << "image " << k;
    EXPECT_EQ(message.seq, static_cast<std::int64_t>(k) + 1);
    vision::GrayImage image;
    image.width = message.width;
    image.height = message.height;
    image.pixels = message.data;
    image.name = "image " + std::to_string(k);
    const bool hidden = message.utime - start >= 500'000 && message.utime - start < 1'000'000;
    occluded += hidden;
    EXPECT_EQ(estimator.Estimate(image, intrinsics).detected, !hidden) << image.name;
  }
  EXPECT_EQ(node.images_occluded(), occluded);
  EXPECT_GT(occluded, 5);
}

// The frame-drop fault the tests above use picks its slots reproducibly, at the fraction asked.
TEST(SimRobotFaultOptionsTest, DroppedImageSlotsAreSeededAtTheFraction) {
  sim::SimRobotOptions options;
  EXPECT_FALSE(sim::DropsImage(options, 0));
  options.image_drop_fraction = 0.3;
  long dropped = 0, same_again = 0, differs_with_seed = 0;
  sim::SimRobotOptions other_seed = options;
  other_seed.seed = 2;
  constexpr long kSlots = 20000;
  for (long slot = 0; slot < kSlots; ++slot) {
    const bool drops = sim::DropsImage(options, slot);
    dropped += drops;
    same_again += drops == sim::DropsImage(options, slot);
    differs_with_seed += drops != sim::DropsImage(other_seed, slot);
  }
  EXPECT_NEAR(static_cast<double>(dropped) / kSlots, 0.3, 0.015);  // 4.6 sigma
  EXPECT_EQ(same_again, kSlots);
  EXPECT_GT(differs_with_seed, kSlots / 4);
}

}  // namespace
}  // namespace eyeloop
