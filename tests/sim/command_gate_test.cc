// CommandGate: each kind of bad command is refused and counted under its reason, a valid
// stream is accepted, one session holds the arm until it has been silent for
// session_release_s.
#include "sim/command_gate.h"

#include "core/input_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace eyeloop::sim {
namespace {

using Command = eyeloop_msgs::velocity_command_t;

constexpr int64_t kNow = 10'000'000;  // us

Command ValidCommand(int64_t seq, int64_t utime = kNow, const std::string& session = "servo-a") {
  Command command{};
  command.version = Command::CURRENT_VERSION;
  command.utime = utime;
  command.seq = seq;
  command.session_id = session;
  command.frame = Command::FRAME_END_EFFECTOR;
  command.linear_velocity[0] = 0.01;
  command.angular_velocity[2] = -0.02;
  return command;
}

// Refused for exactly `reason`, counted once under it and nowhere else.
::testing::AssertionResult RefusedFor(CommandGate& gate, const Command& command, int64_t now,
                                      RefusalReason reason) {
  const auto counts_before = gate.refusal_counts();
  const int64_t accepted_before = gate.accepted();
  const Verdict verdict = gate.Check(command, now);
  if (verdict.accepted) return ::testing::AssertionFailure() << "accepted";
  if (verdict.reason != reason) {
    return ::testing::AssertionFailure()
           << "refused as " << ToString(verdict.reason) << ", not " << ToString(reason);
  }
  for (int i = 0; i < kRefusalReasonCount; ++i) {
    const int64_t expected = counts_before[i] + (i == static_cast<int>(reason) ? 1 : 0);
    if (gate.refusal_counts()[i] != expected) {
      return ::testing::AssertionFailure() << ToString(static_cast<RefusalReason>(i)) << " count "
                                           << gate.refusal_counts()[i] << ", expected " << expected;
    }
  }
  if (gate.accepted() != accepted_before) {
    return ::testing::AssertionFailure() << "accepted count changed";
  }
  return ::testing::AssertionSuccess();
}

TEST(CommandGateTest, AcceptsAValidStream) {
  CommandGate gate;
  for (int64_t seq = 1; seq <= 30; ++seq) {
    const int64_t now = kNow + seq * 33'333;
    EXPECT_TRUE(gate.Check(ValidCommand(seq, now - 20'000), now).accepted) << "seq " << seq;
  }
  EXPECT_EQ(gate.accepted(), 30);
  EXPECT_EQ(gate.refused_total(), 0);
  EXPECT_EQ(gate.HoldingSession(kNow + 30 * 33'333), "servo-a");
}

TEST(CommandGateTest, RefusesMalformedCommands) {
  CommandGate gate;
  Command wrong_version = ValidCommand(1);
  wrong_version.version = Command::CURRENT_VERSION + 1;
  EXPECT_TRUE(RefusedFor(gate, wrong_version, kNow, RefusalReason::kMalformed));
  Command unknown_frame = ValidCommand(1);
  unknown_frame.frame = 2;
  EXPECT_TRUE(RefusedFor(gate, unknown_frame, kNow, RefusalReason::kMalformed));
  Command no_session = ValidCommand(1);
  no_session.session_id.clear();
  EXPECT_TRUE(RefusedFor(gate, no_session, kNow, RefusalReason::kMalformed));
  EXPECT_EQ(gate.RefuseUndecodable().reason, RefusalReason::kMalformed);
  EXPECT_EQ(gate.refused(RefusalReason::kMalformed), 4);
  // None of them took the arm.
  EXPECT_EQ(gate.HoldingSession(kNow), "");
}

TEST(CommandGateTest, RefusesNonFiniteVelocities) {
  CommandGate gate;
  for (int component = 0; component < 6; ++component) {
    for (const double bad :
         {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()}) {
      Command command = ValidCommand(1);
      (component < 3 ? command.linear_velocity : command.angular_velocity)[component % 3] = bad;
      EXPECT_TRUE(RefusedFor(gate, command, kNow, RefusalReason::kNonFinite))
          << "component " << component << " = " << bad;
    }
  }
  EXPECT_EQ(gate.refused(RefusalReason::kNonFinite), 18);
}

TEST(CommandGateTest, RefusesStaleAndFutureCommandsAtTheBoundaries) {
  CommandGate gate;
  // Exactly 100 ms old is still fresh; 1 us more is stale.
  EXPECT_TRUE(RefusedFor(gate, ValidCommand(1, kNow - 100'001), kNow, RefusalReason::kStale));
  EXPECT_TRUE(gate.Check(ValidCommand(2, kNow - 100'000), kNow).accepted);
  // Up to 1 s ahead is accepted (the servo adds its processing time); beyond is refused.
  EXPECT_TRUE(
      RefusedFor(gate, ValidCommand(3, kNow + 1'000'001), kNow, RefusalReason::kFromTheFuture));
  EXPECT_TRUE(gate.Check(ValidCommand(4, kNow + 1'000'000), kNow).accepted);
}

TEST(CommandGateTest, RefusesReplayedCommands) {
  CommandGate gate;
  ASSERT_TRUE(gate.Check(ValidCommand(5), kNow).accepted);
  EXPECT_TRUE(RefusedFor(gate, ValidCommand(5), kNow + 1000, RefusalReason::kReplayed));
  EXPECT_TRUE(RefusedFor(gate, ValidCommand(4), kNow + 2000, RefusalReason::kReplayed));
  EXPECT_TRUE(gate.Check(ValidCommand(6), kNow + 3000).accepted);
  // A refused command does not move the seq on: 7 after a replayed 6 is still accepted.
  EXPECT_TRUE(RefusedFor(gate, ValidCommand(6), kNow + 4000, RefusalReason::kReplayed));
  EXPECT_TRUE(gate.Check(ValidCommand(7), kNow + 5000).accepted);
}

TEST(CommandGateTest, ForeignSessionIsRefusedWhileHeldAndTakesOverAfterRelease) {
  CommandGate gate;  // session_release_s = 1
  ASSERT_TRUE(gate.Check(ValidCommand(1, kNow, "servo-a"), kNow).accepted);
  // 0.999999 s after the holder's last accepted command the arm is still held.
  const int64_t just_held = kNow + 999'999;
  EXPECT_TRUE(RefusedFor(gate, ValidCommand(100, just_held, "servo-b"), just_held,
                         RefusalReason::kForeignSession));
  EXPECT_EQ(gate.HoldingSession(just_held), "servo-a");
  // Refused commands from b do not keep the arm held for a, nor do they move a's release.
  const int64_t released = kNow + 1'000'000;
  EXPECT_EQ(gate.HoldingSession(released), "");
  // A restarted servo (new session, seq from 1) takes over.
  EXPECT_TRUE(gate.Check(ValidCommand(1, released, "servo-b"), released).accepted);
  EXPECT_EQ(gate.HoldingSession(released), "servo-b");
  EXPECT_TRUE(RefusedFor(gate, ValidCommand(2, released + 1000, "servo-a"), released + 1000,
                         RefusalReason::kForeignSession));
}

TEST(CommandGateTest, HolderKeepsItsSeqHistoryWhenItRetakesTheArm) {
  CommandGate gate;
  ASSERT_TRUE(gate.Check(ValidCommand(10), kNow).accepted);
  const int64_t later = kNow + 2'000'000;  // released
  EXPECT_TRUE(RefusedFor(gate, ValidCommand(9, later), later, RefusalReason::kReplayed));
  EXPECT_TRUE(gate.Check(ValidCommand(11, later), later).accepted);
}

TEST(CommandGateTest, ChecksInTheDocumentedOrder) {
  CommandGate gate;
  ASSERT_TRUE(gate.Check(ValidCommand(5), kNow).accepted);
  // Stale and replayed: stale first. Foreign and replayed seq: foreign.
  EXPECT_TRUE(RefusedFor(gate, ValidCommand(1, kNow - 200'000), kNow, RefusalReason::kStale));
  EXPECT_TRUE(
      RefusedFor(gate, ValidCommand(1, kNow, "other"), kNow, RefusalReason::kForeignSession));
  Command both = ValidCommand(6);
  both.version = 0;
  both.linear_velocity[1] = std::nan("");
  EXPECT_TRUE(RefusedFor(gate, both, kNow, RefusalReason::kMalformed));
}

TEST(CommandGateTest, ReasonNames) {
  EXPECT_STREQ(ToString(RefusalReason::kMalformed), "malformed");
  EXPECT_STREQ(ToString(RefusalReason::kNonFinite), "non_finite");
  EXPECT_STREQ(ToString(RefusalReason::kStale), "stale");
  EXPECT_STREQ(ToString(RefusalReason::kFromTheFuture), "from_the_future");
  EXPECT_STREQ(ToString(RefusalReason::kForeignSession), "foreign_session");
  EXPECT_STREQ(ToString(RefusalReason::kReplayed), "replayed");
}

TEST(CommandGateTest, InvalidOptionsAreRefusedByName) {
  CommandGateOptions options;
  options.session_release_s = 0.0;
  try {
    CommandGate gate(options);
    FAIL() << "no exception";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("session_release_s"), std::string::npos)
        << error.what();
  }
  options = {};
  options.stale_s = std::nan("");
  EXPECT_THROW(CommandGate{options}, InputError);
}

}  // namespace
}  // namespace eyeloop::sim
