#include "messages/session_lock.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>

namespace eyeloop::messages {

const char* ToString(SessionVerdict verdict) {
  switch (verdict) {
    case SessionVerdict::kAccepted:
      return "accepted";
    case SessionVerdict::kForeignSession:
      return "foreign_session";
    case SessionVerdict::kReplayed:
      return "replayed";
  }
  return "unknown";
}

std::optional<RejectionKind> RefusalKind(SessionVerdict verdict) {
  switch (verdict) {
    case SessionVerdict::kAccepted:
      return std::nullopt;
    case SessionVerdict::kForeignSession:
      return RejectionKind::kForeignSession;
    case SessionVerdict::kReplayed:
      return RejectionKind::kReplayed;
  }
  return std::nullopt;
}

std::optional<Rejection> SessionRefusal(SessionVerdict verdict, const char* type,
                                        const std::string& session_id, std::int64_t seq,
                                        const std::string& holder) {
  const std::optional<RejectionKind> kind = RefusalKind(verdict);
  if (!kind) return std::nullopt;
  const std::string prefix = std::string(type) + ": ";
  if (*kind == RejectionKind::kReplayed) {
    return Rejection{*kind, prefix + "seq " + std::to_string(seq) + " of session '" + session_id +
                                "' is not after its last accepted one"};
  }
  return Rejection{*kind, prefix + "from session '" + session_id + "' while '" + holder +
                              "' is followed (or a new session's run is not complete)"};
}

std::string NewSessionId(const std::string& prefix) {
  // Strictly increasing within the process: two ids made in one microsecond still differ.
  static std::atomic<std::int64_t> last_utime{0};
  const std::int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  std::int64_t previous = last_utime.load();
  std::int64_t utime = 0;
  do {
    utime = std::max(now, previous + 1);
  } while (!last_utime.compare_exchange_weak(previous, utime));
  return prefix + "-" + std::to_string(::getpid()) + "-" + std::to_string(utime);
}

SessionVerdict SessionLock::Admit(const std::string& session_id, std::int64_t seq,
                                  std::int64_t now_us) {
  const bool same_session = session_id == session_id_;
  if (!same_session && IsHeld(now_us)) return SessionVerdict::kForeignSession;
  if (same_session && seq <= last_seq_) return SessionVerdict::kReplayed;
  if (!same_session && !CompletesRun(session_id, seq)) {
    return SessionVerdict::kForeignSession;
  }
  Record(session_id, seq, now_us);
  return SessionVerdict::kAccepted;
}

bool SessionLock::CompletesRun(const std::string& session_id, std::int64_t seq) {
  if (takeover_run_ <= 1) return true;
  // Bounded: a flood of made-up sessions cannot grow it.
  constexpr std::size_t kMaxBidders = 16;
  auto bidder = bidders_.find(session_id);
  if (bidder == bidders_.end()) {
    if (bidders_.size() >= kMaxBidders) bidders_.clear();
    bidder = bidders_.emplace(session_id, std::make_pair(seq, 0)).first;
  } else if (seq != bidder->second.first + 1) {
    bidder->second.second = 0;
  }
  bidder->second.first = seq;
  return ++bidder->second.second >= takeover_run_;
}

void SessionLock::TakeOver(const std::string& session_id, std::int64_t seq, std::int64_t now_us) {
  Record(session_id, seq, now_us);
}

std::string SessionLock::Holder(std::int64_t now_us) const {
  return IsHeld(now_us) ? session_id_ : std::string();
}

bool SessionLock::IsHeld(std::int64_t now_us) const {
  return !session_id_.empty() && now_us - last_accepted_us_ < release_us_;
}

void SessionLock::Record(const std::string& session_id, std::int64_t seq, std::int64_t now_us) {
  if (session_id != session_id_) {
    ++sessions_taken_;
    bidders_.clear();
  }
  session_id_ = session_id;
  last_seq_ = seq;
  last_accepted_us_ = now_us;
}

}  // namespace eyeloop::messages
