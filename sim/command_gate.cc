#include "sim/command_gate.h"

#include "core/input_error.h"

#include <cmath>
#include <numeric>

namespace eyeloop::sim {
namespace {

using Command = eyeloop_msgs::velocity_command_t;

int64_t Microseconds(double seconds, const char* name) {
  if (!std::isfinite(seconds) || !(seconds > 0.0)) {
    throw InputError(std::string("CommandGateOptions: ") + name + " must be finite and > 0, got " +
                     std::to_string(seconds));
  }
  return std::llround(seconds * 1e6);
}

bool IsWellFormed(const Command& command) {
  return command.version == Command::CURRENT_VERSION &&
         (command.frame == Command::FRAME_END_EFFECTOR || command.frame == Command::FRAME_CAMERA) &&
         !command.session_id.empty();
}

bool IsFinite(const Command& command) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(command.linear_velocity[i]) || !std::isfinite(command.angular_velocity[i])) {
      return false;
    }
  }
  return true;
}

}  // namespace

const char* ToString(RefusalReason reason) {
  switch (reason) {
    case RefusalReason::kMalformed:
      return "malformed";
    case RefusalReason::kNonFinite:
      return "non_finite";
    case RefusalReason::kStale:
      return "stale";
    case RefusalReason::kFromTheFuture:
      return "from_the_future";
    case RefusalReason::kForeignSession:
      return "foreign_session";
    case RefusalReason::kReplayed:
      return "replayed";
    case RefusalReason::kArmFault:
      return "arm_fault";
  }
  return "unknown";
}

CommandGate::CommandGate(const CommandGateOptions& options)
    : options_(options),
      stale_us_(Microseconds(options.stale_s, "stale_s")),
      future_us_(Microseconds(options.future_s, "future_s")),
      lock_(Microseconds(options.session_release_s, "session_release_s")) {}

Verdict CommandGate::Check(const Command& command, int64_t now_utime) {
  if (!IsWellFormed(command)) return Refuse(RefusalReason::kMalformed);
  if (!IsFinite(command)) return Refuse(RefusalReason::kNonFinite);
  if (command.utime < now_utime - stale_us_) return Refuse(RefusalReason::kStale);
  if (command.utime > now_utime + future_us_) return Refuse(RefusalReason::kFromTheFuture);
  switch (lock_.Admit(command.session_id, command.seq, now_utime)) {
    case messages::SessionVerdict::kForeignSession:
      return Refuse(RefusalReason::kForeignSession);
    case messages::SessionVerdict::kReplayed:
      return Refuse(RefusalReason::kReplayed);
    case messages::SessionVerdict::kAccepted:
      break;
  }
  ++accepted_;
  return Verdict{true, RefusalReason::kMalformed};
}

Verdict CommandGate::RefuseUndecodable() { return Refuse(RefusalReason::kMalformed); }

Verdict CommandGate::RefuseForArmFault() { return Refuse(RefusalReason::kArmFault); }

int64_t CommandGate::refused_total() const {
  return std::accumulate(refused_.begin(), refused_.end(), int64_t{0});
}

std::string CommandGate::HoldingSession(int64_t now_utime) const { return lock_.Holder(now_utime); }

Verdict CommandGate::Refuse(RefusalReason reason) {
  ++refused_[static_cast<int>(reason)];
  return Verdict{false, reason};
}

}  // namespace eyeloop::sim
