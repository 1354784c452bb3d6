// The nodes' LCM wait: a message is handled, nothing times out, and a signal is an
// interruption, not a failure (the servo used to stop with "LCM failed" on Ctrl-C).
#include "messages/lcm_wait.h"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

namespace eyeloop::messages {
namespace {

using std::chrono::milliseconds;

struct Counter {
  int received = 0;
  void Handle(const lcm::ReceiveBuffer*, const std::string&) { ++received; }
};

TEST(LcmWaitTest, HandlesAMessageAndTimesOutWithoutOne) {
  lcm::LCM lcm("memq://");
  Counter counter;
  lcm.subscribe("CHANNEL", &Counter::Handle, &counter);
  EXPECT_EQ(WaitAndHandle(lcm, milliseconds(10)), LcmWait::kTimedOut);
  const char data[4] = {1, 2, 3, 4};
  lcm.publish("CHANNEL", data, sizeof(data));
  EXPECT_EQ(WaitAndHandle(lcm, milliseconds(10)), LcmWait::kHandled);
  EXPECT_EQ(counter.received, 1);
  EXPECT_EQ(WaitAndHandle(lcm, milliseconds(0)), LcmWait::kTimedOut);
}

TEST(LcmWaitTest, HandlePendingHandlesEveryMessageAlreadyReceived) {
  lcm::LCM lcm("memq://");
  Counter counter;
  lcm.subscribe("CHANNEL", &Counter::Handle, &counter);
  const char data[1] = {0};
  for (int k = 0; k < 3; ++k) lcm.publish("CHANNEL", data, sizeof(data));
  LcmWait last = LcmWait::kHandled;
  EXPECT_EQ(HandlePending(lcm, &last), 3);
  EXPECT_EQ(counter.received, 3);
  EXPECT_EQ(last, LcmWait::kTimedOut);
}

// A signal during the wait (SIGUSR1 standing for the SIGINT that sets a node's stop flag) ends
// it as kInterrupted well before the timeout; the control, the same wait without the signal,
// times out.
TEST(LcmWaitTest, ASignalInterruptsTheWaitAndIsNoFailure) {
  struct sigaction handler {};
  handler.sa_handler = [](int) {};
  sigemptyset(&handler.sa_mask);
  handler.sa_flags = 0;
  struct sigaction previous {};
  ASSERT_EQ(sigaction(SIGUSR1, &handler, &previous), 0);
  lcm::LCM lcm("memq://");
  std::atomic<bool> waiting{false};
  LcmWait result = LcmWait::kHandled;
  const auto start = std::chrono::steady_clock::now();
  std::thread waiter([&] {
    waiting = true;
    result = WaitAndHandle(lcm, milliseconds(20'000));
  });
  while (!waiting) std::this_thread::sleep_for(milliseconds(1));
  std::this_thread::sleep_for(milliseconds(50));
  pthread_kill(waiter.native_handle(), SIGUSR1);
  waiter.join();
  sigaction(SIGUSR1, &previous, nullptr);
  EXPECT_EQ(result, LcmWait::kInterrupted);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  EXPECT_EQ(WaitAndHandle(lcm, milliseconds(20)), LcmWait::kTimedOut);
}

TEST(LcmWaitTest, AnLcmThatIsNotGoodFails) {
  lcm::LCM lcm("nosuchprovider://");
  EXPECT_EQ(WaitAndHandle(lcm, milliseconds(10)), LcmWait::kFailed);
}

}  // namespace
}  // namespace eyeloop::messages
