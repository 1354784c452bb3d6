// Which sender a node listens to on a channel that any process of the LCM group can publish on.
// The robot's command gate (sim/command_gate.h) holds the arm for one servo session; the servo
// listens to one robot session (servo/servo_node.h). Pure logic: no LCM I/O and no clock of its
// own (the caller passes its time, microseconds).
#pragma once

#include "messages/validated_decode.h"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>

namespace eyeloop::messages {

/// The outcome of SessionLock::Admit.
enum class SessionVerdict {
  kAccepted,        ///< from the holding session (or it took the lock), in order
  kForeignSession,  ///< another session holds the lock
  kReplayed,        ///< from the holding session, seq not greater than its last accepted one
};

/// "accepted", "foreign_session", "replayed".
const char* ToString(SessionVerdict verdict);

/// How a receiver counts a message the lock did not accept (kForeignSession or kReplayed, the
/// validated_decode.h kinds of the same names); none for kAccepted.
std::optional<RejectionKind> RefusalKind(SessionVerdict verdict);

/// The refusal of message `seq` of `session_id`, a `type` ("robot_state_t"), while `holder` held
/// the lock: its kind and a reason naming both sessions; none for kAccepted.
std::optional<Rejection> SessionRefusal(SessionVerdict verdict, const char* type,
                                        const std::string& session_id, std::int64_t seq,
                                        const std::string& holder);

/// "<prefix>-<pid>-<wall clock utime>": a session id that differs between two processes, between
/// two runs of one process and between two calls (the utime part increases strictly).
std::string NewSessionId(const std::string& prefix);

/// One session at a time. A session takes a free lock with its `takeover_run`-th message in a row
/// numbered one by one (seq each time one more than its last), as a robot numbers its states and
/// a camera its images; a sender whose messages are not consecutive (another process's, or bytes
/// flipped) never does. The lock is free at first, and again after `release_us` (the caller's
/// time) without an accepted message from the holder. Within the holding session,
/// seq must increase. A session that takes the lock again after its release keeps its seq
/// history (its old messages stay replays); a new session starts a new one. TakeOver() hands the
/// lock to a session at once, for a message the caller has its own reason to trust.
class SessionLock {
 public:
  /// release_us > 0 (the caller checks its option); takeover_run >= 1 (1: the first message of
  /// any session takes a free lock).
  explicit SessionLock(std::int64_t release_us, int takeover_run = 1)
      : release_us_(release_us), takeover_run_(takeover_run) {}

  /// Judges a message of `session_id` numbered `seq`, received at `now_us`; when accepted,
  /// records it (the holder, its seq, the time). session_id must not be empty.
  SessionVerdict Admit(const std::string& session_id, std::int64_t seq, std::int64_t now_us);

  /// Gives the lock to `session_id` and accepts its message `seq` at `now_us`, whoever held it.
  void TakeOver(const std::string& session_id, std::int64_t seq, std::int64_t now_us);

  /// The holding session at `now_us`, or "" when none does (none yet, or released).
  std::string Holder(std::int64_t now_us) const;

  /// How many times the lock went to a session other than the one before (the first included).
  std::int64_t sessions_taken() const { return sessions_taken_; }

 private:
  bool IsHeld(std::int64_t now_us) const;
  void Record(const std::string& session_id, std::int64_t seq, std::int64_t now_us);

  // Whether `session_id`'s message `seq` completes its run of consecutive messages.
  bool CompletesRun(const std::string& session_id, std::int64_t seq);

  std::int64_t release_us_;
  int takeover_run_;
  // The sessions bidding for a released lock: the last seq and the length of the run of each.
  std::map<std::string, std::pair<std::int64_t, int>> bidders_;
  std::string session_id_;  // the last session that took the lock; "" before the first
  std::int64_t last_seq_ = 0;
  std::int64_t last_accepted_us_ = 0;
  std::int64_t sessions_taken_ = 0;
};

}  // namespace eyeloop::messages
