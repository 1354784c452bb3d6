// A robot bridge in about a hundred lines: the robot side of eyeloop's LCM protocol
// (docs/protocol.md) around a stub robot, for someone connecting another arm. Replace StubRobot
// with the robot's SDK; keep the rest. It uses eyeloop's validated decoding
// (messages/validated_decode.h) and command gate (sim/command_gate.h) rather than writing them
// again: staleness, sessions, replays, non-finite values and malformed bytes are refused there.
//
//   build/bin/example_stub_robot_bridge [LCM_URL] [SECONDS]
#include "messages/channels.h"
#include "messages/lcm_wait.h"
#include "messages/session_lock.h"
#include "messages/validated_decode.h"
#include "sim/command_gate.h"

#include <eyeloop_msgs/robot_state_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <Eigen/Geometry>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

// The robot: its end-effector pose fMe, moved by a twist in its own frame e (v m/s, w rad/s).
// A real driver would send the twist and read its joints and fMe back.
struct StubRobot {
  Eigen::Isometry3d fMe = Eigen::Isometry3d(Eigen::Translation3d(0.4, 0.0, 0.5));
  Eigen::Matrix<double, 6, 1> twist = Eigen::Matrix<double, 6, 1>::Zero();
  void Move(double dt) {
    const Eigen::Vector3d w = twist.tail<3>();
    Eigen::Isometry3d step(Eigen::Translation3d(dt * twist.head<3>()));
    if (w.norm() > 0.0) step.rotate(Eigen::AngleAxisd(dt * w.norm(), w.normalized()));
    fMe = fMe * step;  // e moves in its own frame
  }
};

std::int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int main(int argc, char** argv) {
  lcm::LCM lcm(argc > 1 ? argv[1] : "");
  if (!lcm.good()) return 1;
  char* end = nullptr;
  const double seconds = argc > 2 ? std::strtod(argv[2], &end) : 10.0;
  if (argc > 2 && (end == argv[2] || *end != '\0' || !(seconds > 0.0 && seconds <= 86400.0))) {
    std::fprintf(stderr, "SECONDS: a duration in (0, 86400], got '%s'\n", argv[2]);
    return 2;
  }
  StubRobot robot;
  eyeloop::sim::CommandGate gate;  // 100 ms staleness, one servo session at a time
  std::int64_t last_accepted_utime = 0, seq = 0;
  const std::string session = eyeloop::messages::NewSessionId("stub-robot");

  // Commands: structure checked before decoding, contents judged by the gate at the robot's
  // time; only an accepted one reaches the robot.
  struct Handler {
    StubRobot* robot;
    eyeloop::sim::CommandGate* gate;
    std::int64_t* last_accepted_utime;
    void Command(const lcm::ReceiveBuffer* buffer, const std::string&) {
      const auto decoded = eyeloop::messages::DecodeWellFormed<eyeloop_msgs::velocity_command_t>(
          buffer->data, buffer->data_size);
      if (!decoded) {
        gate->RefuseUndecodable();
        return;
      }
      const eyeloop_msgs::velocity_command_t& command = *decoded.message;
      if (!gate->Check(command, NowUtime()).accepted) return;
      if (command.frame != eyeloop_msgs::velocity_command_t::FRAME_END_EFFECTOR) return;
      for (int i = 0; i < 3; ++i) {
        robot->twist(i) = command.linear_velocity[i];
        robot->twist(3 + i) = command.angular_velocity[i];
      }
      *last_accepted_utime = NowUtime();
    }
  } handler{&robot, &gate, &last_accepted_utime};
  lcm.subscribe(eyeloop::messages::kVelocityCommandChannel, &Handler::Command, &handler);

  const std::int64_t start = NowUtime(), period_us = 5000;  // 200 Hz
  for (std::int64_t next = start; NowUtime() - start < seconds * 1e6; next += period_us) {
    // Handle what arrived until the next state is due.
    while (NowUtime() < next) {
      eyeloop::messages::WaitAndHandle(lcm, std::chrono::microseconds(next - NowUtime()));
    }
    const std::int64_t now = NowUtime();
    // The watchdog: 100 ms without a valid command stops the arm.
    if (now - last_accepted_utime > eyeloop::messages::kCommandTimeoutS * 1e6)
      robot.twist.setZero();
    robot.Move(period_us * 1e-6);

    eyeloop_msgs::robot_state_t state{};
    state.version = eyeloop_msgs::robot_state_t::CURRENT_VERSION;
    state.utime = now;
    state.seq = ++seq;  // 1, 2, 3, ...
    state.session_id = session;
    state.commander_session_id = gate.HoldingSession(now);
    state.num_joints = 0;  // a stub has none; the servo reads fMe
    const Eigen::Quaterniond q(robot.fMe.linear());
    for (int i = 0; i < 3; ++i) state.fMe_translation[i] = robot.fMe.translation()(i);
    state.fMe_quaternion_wxyz[0] = q.w();
    state.fMe_quaternion_wxyz[1] = q.x();
    state.fMe_quaternion_wxyz[2] = q.y();
    state.fMe_quaternion_wxyz[3] = q.z();
    state.fault = "";  // a real arm: why it stopped on its own (a joint limit, an error), for good
    lcm.publish(eyeloop::messages::kRobotStateChannel, &state);
  }
  robot.twist.setZero();  // stop first, then leave
  std::printf("stub robot: %lld states, %lld commands accepted, %lld refused\n",
              static_cast<long long>(seq), static_cast<long long>(gate.accepted()),
              static_cast<long long>(gate.refused_total()));
  return 0;
}
