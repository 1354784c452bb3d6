#include "io/online_handeye_state.h"

#include <gtest/gtest.h>

#include <string>

namespace eyeloop::io {
namespace {

// The fuzzer's seeds (tests/fuzz/corpus/online_handeye_state_fuzzer) are states the loader
// takes: a seed it refuses would start every fuzz run at the first line of its checks.
std::string Seed(const std::string& name) {
  return std::string(EYELOOP_SOURCE_DIR) + "/tests/fuzz/corpus/online_handeye_state_fuzzer/" + name;
}

TEST(OnlineHandEyeStateSeedTest, TheFuzzSeedsLoad) {
  const calib::OnlineHandEye fixed = LoadOnlineHandEye(Seed("soak_state.json"));
  EXPECT_FALSE(fixed.window().drifting());
  EXPECT_TRUE(fixed.window().refinement().valid);
  const calib::OnlineHandEye drifting = LoadOnlineHandEye(Seed("drifting_state.json"));
  EXPECT_TRUE(drifting.window().drifting());
  EXPECT_TRUE(drifting.window().refinement().drifting);
  EXPECT_EQ(drifting.window().drifts(), 1);
}

}  // namespace
}  // namespace eyeloop::io
