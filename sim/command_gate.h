// The robot's guard against bad velocity commands: which commands may move the arm, which
// session holds it, and how many commands were refused for each reason. Pure logic: no LCM I/O,
// no clock of its own (the caller passes the robot's time).
#pragma once

#include "messages/channels.h"
#include "messages/session_lock.h"

#include <eyeloop_msgs/velocity_command_t.hpp>

#include <array>
#include <cstdint>
#include <string>

namespace eyeloop::sim {

/// Why a command was refused. The order is the order of the checks (a command with several
/// faults is refused, and counted, for the first).
enum class RefusalReason {
  kMalformed,       ///< undecodable, wrong version, unknown frame or empty session_id
  kNonFinite,       ///< a velocity component is NaN or infinite
  kStale,           ///< utime older than stale_s against the robot's clock
  kFromTheFuture,   ///< utime more than future_s ahead of the robot's clock
  kForeignSession,  ///< another session holds the arm
  kReplayed,        ///< seq not greater than the last accepted one of the holding session
  /// The arm stopped on a fault (sim::Arm::fault): every command is refused for it, before the
  /// checks above (SimRobot::ReceiveCommand).
  kArmFault,
};
inline constexpr int kRefusalReasonCount = 7;

/// "malformed", "non_finite", "stale", "from_the_future", "foreign_session", "replayed",
/// "arm_fault": names for logs and JSON keys.
const char* ToString(RefusalReason reason);

/// The outcome of CommandGate::Check.
struct Verdict {
  bool accepted = false;
  /// Why the command was refused; meaningless when accepted.
  RefusalReason reason = RefusalReason::kMalformed;
};

/// Thresholds of CommandGate, seconds; all finite and > 0.
struct CommandGateOptions {
  /// A command with utime < now - stale_s is stale.
  double stale_s = messages::kCommandTimeoutS;
  /// A command with utime > now + future_s is refused: its clock is not the robot's.
  double future_s = 1.0;
  /// The holding session loses the arm when none of its commands has been accepted for this
  /// long; then the next valid command of any session takes it.
  double session_release_s = 1.0;
};

/// Decides, command by command, whether a velocity command may move the arm.
///
/// A command is accepted when it is well formed (version == CURRENT_VERSION, frame
/// FRAME_END_EFFECTOR or FRAME_CAMERA, non-empty session_id), its six velocities are finite,
/// its utime is within [now - stale_s, now + future_s] of the robot's clock `now_utime`, it comes
/// from the session that holds the arm, and its seq is greater than the last accepted seq of that
/// session. Session rule (messages::SessionLock): the first valid command's session_id takes the
/// arm; the session is released after session_release_s (robot time) without an accepted command
/// from it, so that a restarted servo (new session id) takes over after that long.
///
/// Every refusal is counted under its reason. Times are int64 microseconds (LCM utime).
class CommandGate {
 public:
  /// @throws InputError naming the option when a threshold is not finite or not > 0.
  explicit CommandGate(const CommandGateOptions& options = {});

  /// Checks `command` at the robot's time `now_utime` (us), counts the verdict, and, when the
  /// command is accepted, records its session and seq.
  Verdict Check(const eyeloop_msgs::velocity_command_t& command, int64_t now_utime);

  /// Counts a message that could not be decoded as a velocity command (kMalformed).
  Verdict RefuseUndecodable();
  /// Counts a command refused because the arm stopped on a fault (kArmFault).
  Verdict RefuseForArmFault();

  /// Commands accepted so far.
  int64_t accepted() const { return accepted_; }
  /// Commands refused so far for `reason`.
  int64_t refused(RefusalReason reason) const { return refused_[static_cast<int>(reason)]; }
  /// Commands refused so far, per reason, indexed by static_cast<int>(RefusalReason).
  const std::array<int64_t, kRefusalReasonCount>& refusal_counts() const { return refused_; }
  /// Commands refused so far, all reasons.
  int64_t refused_total() const;

  /// The session that holds the arm at `now_utime`, or "" when none does (none yet, or
  /// released).
  std::string HoldingSession(int64_t now_utime) const;

  const CommandGateOptions& options() const { return options_; }

 private:
  Verdict Refuse(RefusalReason reason);

  CommandGateOptions options_;
  int64_t stale_us_, future_us_;
  messages::SessionLock lock_;  // in robot time
  int64_t accepted_ = 0;
  std::array<int64_t, kRefusalReasonCount> refused_{};
};

}  // namespace eyeloop::sim
