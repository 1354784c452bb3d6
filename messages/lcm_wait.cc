#include "messages/lcm_wait.h"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <ctime>

namespace eyeloop::messages {

LcmWait WaitAndHandle(lcm::LCM& lcm, std::chrono::microseconds timeout) {
  if (!lcm.good()) return LcmWait::kFailed;
  const int fd = lcm.getFileno();
  if (fd < 0) return LcmWait::kFailed;
  pollfd descriptor{fd, POLLIN, 0};
  const std::int64_t timeout_us = std::max<std::int64_t>(0, timeout.count());
  const timespec wait{static_cast<time_t>(timeout_us / 1'000'000),
                      static_cast<long>(timeout_us % 1'000'000) * 1000};
  const int ready = ::ppoll(&descriptor, 1, &wait, nullptr);
  if (ready < 0) return errno == EINTR ? LcmWait::kInterrupted : LcmWait::kFailed;
  if (ready == 0) return LcmWait::kTimedOut;
  if ((descriptor.revents & POLLIN) == 0) return LcmWait::kFailed;  // POLLERR, POLLHUP, POLLNVAL
  errno = 0;
  if (lcm.handle() < 0) return errno == EINTR ? LcmWait::kInterrupted : LcmWait::kFailed;
  return LcmWait::kHandled;
}

long HandlePending(lcm::LCM& lcm, LcmWait* last) {
  long handled = 0;
  LcmWait wait;
  while ((wait = WaitAndHandle(lcm, std::chrono::microseconds(0))) == LcmWait::kHandled) {
    ++handled;
  }
  if (last != nullptr) *last = wait;
  return handled;
}

const char* ToString(LcmWait wait) {
  switch (wait) {
    case LcmWait::kHandled:
      return "handled";
    case LcmWait::kTimedOut:
      return "timed out";
    case LcmWait::kInterrupted:
      return "interrupted";
    case LcmWait::kFailed:
      return "failed";
  }
  return "unknown";
}

}  // namespace eyeloop::messages
