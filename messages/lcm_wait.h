// Waiting for LCM messages in a node's loop, the same way in every loop (the servo node, the
// simulated robot node, the in-process demo loop, the recorder's callers).
//
// lcm::LCM::handleTimeout selects on LCM's file descriptor: a signal (the Ctrl-C or SIGTERM that
// asks the node to stop) makes it fail with EINTR, which is not a failure of LCM, and select
// aborts the process when the descriptor is beyond FD_SETSIZE or invalid. WaitAndHandle polls
// the descriptor instead and tells the three outcomes apart.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <chrono>

namespace eyeloop::messages {

enum class LcmWait {
  kHandled,      ///< one message was handled (its subscribers called)
  kTimedOut,     ///< no message within the timeout
  kInterrupted,  ///< a signal arrived: look at the stop flag and wait again
  kFailed,       ///< LCM cannot receive any more (no descriptor, a closed connection, ...)
};

/// Waits up to `timeout` (negative counts as 0, which only looks) for a message on `lcm` and
/// handles one. Never throws because of the transport; a subscriber's exception propagates.
LcmWait WaitAndHandle(lcm::LCM& lcm, std::chrono::microseconds timeout);

/// Handles every message already received, without waiting; the number handled. Stops at the
/// first outcome other than kHandled, stored in `last` when given.
long HandlePending(lcm::LCM& lcm, LcmWait* last = nullptr);

/// "handled", "timed out", "interrupted", "failed".
const char* ToString(LcmWait wait);

}  // namespace eyeloop::messages
