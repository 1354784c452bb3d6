// What the executables say of the messages their nodes dropped (messages/validated_decode.h):
// a line on standard error at most once per second, and the counts in the --report JSON.
#pragma once

#include "messages/validated_decode.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <ostream>
#include <string>

namespace eyeloop::app {

/// {"total": N, "by_channel": {"<channel>": {"<kind>": n, ...}, ...}}: the kinds with a count.
nlohmann::ordered_json DropCountsToJson(const messages::DropCounts& drops);

/// Rate-limited lines of dropped messages, for a node's drop callback. The first drop is written
/// at once with its reason; the drops of the next second are written together, one line, when the
/// next drop comes a second or more after the last line (or at Flush):
///   "eyeloop servo: dropped a message on EYELOOP_ROBOT_STATE (too_large): robot_state_t: ..."
///   "eyeloop servo: dropped 41 more messages in 1.0 s, the last on ... (...): ..."
class DropLog {
 public:
  using Clock = std::chrono::steady_clock;

  /// Lines start with "eyeloop <command>: "; `out` must outlive the log.
  DropLog(std::string command, std::ostream& out) : command_(std::move(command)), out_(out) {}

  /// One dropped message, at `now`.
  void Add(const std::string& channel, const messages::Rejection& rejection,
           Clock::time_point now = Clock::now());
  /// Writes the drops not written yet, if any.
  void Flush();

 private:
  std::string command_;
  std::ostream& out_;
  bool any_line_ = false;
  Clock::time_point last_line_;
  long pending_ = 0;  // drops since the last line
  std::string last_channel_;
  messages::Rejection last_rejection_;
};

}  // namespace eyeloop::app
