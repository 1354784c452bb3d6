#include "messages/session_lock.h"

#include <gtest/gtest.h>

namespace eyeloop::messages {
namespace {

constexpr std::int64_t kRelease = 500'000;  // us

TEST(SessionLockTest, TheFirstSessionTakesTheLockAndOthersAreForeignWhileItIsAlive) {
  SessionLock lock(kRelease);
  EXPECT_EQ(lock.Holder(0), "");
  EXPECT_EQ(lock.Admit("a", 1, 0), SessionVerdict::kAccepted);
  EXPECT_EQ(lock.Holder(1), "a");
  EXPECT_EQ(lock.Admit("b", 1, 100'000), SessionVerdict::kForeignSession);
  EXPECT_EQ(lock.Admit("a", 2, 400'000), SessionVerdict::kAccepted);
  // Alive as long as its messages keep coming: b stays foreign after the first release time.
  EXPECT_EQ(lock.Admit("b", 2, 800'000), SessionVerdict::kForeignSession);
  EXPECT_EQ(lock.Holder(800'000), "a");
  EXPECT_EQ(lock.sessions_taken(), 1);
}

TEST(SessionLockTest, WithinTheSessionSeqMustIncrease) {
  SessionLock lock(kRelease);
  EXPECT_EQ(lock.Admit("a", 5, 0), SessionVerdict::kAccepted);
  EXPECT_EQ(lock.Admit("a", 5, 1), SessionVerdict::kReplayed);
  EXPECT_EQ(lock.Admit("a", 4, 2), SessionVerdict::kReplayed);
  EXPECT_EQ(lock.Admit("a", 7, 3), SessionVerdict::kAccepted);  // gaps are allowed
}

TEST(SessionLockTest, ASilentHolderIsReleasedAndTheNextSessionTakesTheLock) {
  SessionLock lock(kRelease);
  EXPECT_EQ(lock.Admit("a", 1, 0), SessionVerdict::kAccepted);
  EXPECT_EQ(lock.Holder(kRelease - 1), "a");
  EXPECT_EQ(lock.Holder(kRelease), "");
  EXPECT_EQ(lock.Admit("b", 1, kRelease), SessionVerdict::kAccepted);
  EXPECT_EQ(lock.Admit("a", 2, kRelease + 1), SessionVerdict::kForeignSession);
  EXPECT_EQ(lock.sessions_taken(), 2);
}

TEST(SessionLockTest, AfterAReleaseASessionTakesTheLockWithARunOfConsecutiveMessages) {
  SessionLock lock(kRelease, 3);
  EXPECT_EQ(lock.Admit("a", 1, 0), SessionVerdict::kForeignSession);  // a free lock too
  EXPECT_EQ(lock.Admit("a", 2, 0), SessionVerdict::kForeignSession);
  EXPECT_EQ(lock.Admit("a", 3, 0), SessionVerdict::kAccepted);
  const std::int64_t later = 2 * kRelease;
  // b numbers its messages one by one; c does not (another process's, at random seqs).
  EXPECT_EQ(lock.Admit("b", 10, later), SessionVerdict::kForeignSession);
  EXPECT_EQ(lock.Admit("c", 5, later), SessionVerdict::kForeignSession);
  EXPECT_EQ(lock.Admit("b", 11, later), SessionVerdict::kForeignSession);
  EXPECT_EQ(lock.Admit("c", 9, later), SessionVerdict::kForeignSession);
  EXPECT_EQ(lock.Admit("c", 20, later), SessionVerdict::kForeignSession);
  EXPECT_EQ(lock.Admit("b", 12, later), SessionVerdict::kAccepted);
  EXPECT_EQ(lock.Holder(later + 1), "b");
  EXPECT_EQ(lock.Admit("c", 21, later + 2), SessionVerdict::kForeignSession);
  // A gap restarts the run.
  SessionLock gap(kRelease, 2);
  gap.TakeOver("a", 1, 0);
  EXPECT_EQ(gap.Admit("b", 1, later), SessionVerdict::kForeignSession);
  EXPECT_EQ(gap.Admit("b", 3, later), SessionVerdict::kForeignSession);
  EXPECT_EQ(gap.Admit("b", 4, later), SessionVerdict::kAccepted);
  // The old holder coming back needs no run: its own seq history decides.
  SessionLock back(kRelease, 5);
  back.TakeOver("a", 1, 0);
  EXPECT_EQ(back.Admit("a", 2, later), SessionVerdict::kAccepted);
}

TEST(SessionLockTest, TheSameSessionKeepsItsSeqHistoryAcrossARelease) {
  SessionLock lock(kRelease);
  EXPECT_EQ(lock.Admit("a", 10, 0), SessionVerdict::kAccepted);
  EXPECT_EQ(lock.Admit("a", 3, 2 * kRelease), SessionVerdict::kReplayed);
  EXPECT_EQ(lock.Admit("a", 11, 2 * kRelease), SessionVerdict::kAccepted);
  EXPECT_EQ(lock.sessions_taken(), 1);
}

TEST(SessionLockTest, TakeOverHandsTheLockOverAtOnce) {
  SessionLock lock(kRelease);
  EXPECT_EQ(lock.Admit("a", 1, 0), SessionVerdict::kAccepted);
  lock.TakeOver("b", 1, 1000);
  EXPECT_EQ(lock.Holder(1001), "b");
  EXPECT_EQ(lock.Admit("a", 2, 2000), SessionVerdict::kForeignSession);
  EXPECT_EQ(lock.Admit("b", 2, 2000), SessionVerdict::kAccepted);
  EXPECT_EQ(lock.sessions_taken(), 2);
}

TEST(SessionLockTest, NewSessionIdsDifferAndCarryThePrefix) {
  const std::string first = NewSessionId("robot");
  EXPECT_EQ(first.rfind("robot-", 0), 0u);
  EXPECT_NE(first, NewSessionId("servo"));
}

}  // namespace
}  // namespace eyeloop::messages
