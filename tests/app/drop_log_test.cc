// The executables' lines of dropped messages: the first at once, then at most one a second.
#include "app/drop_log.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

namespace eyeloop::app {
namespace {

int Lines(const std::string& text) {
  int lines = 0;
  for (const char c : text) lines += c == '\n';
  return lines;
}

TEST(DropLogTest, TheFirstDropIsWrittenAtOnceAndTheRestAtMostOnceASecond) {
  std::ostringstream out;
  DropLog log("servo", out);
  const messages::Rejection rejection{messages::RejectionKind::kTooLarge,
                                      "robot_state_t: num_joints 2147483647 is above the limit 16"};
  const DropLog::Clock::time_point start{};
  log.Add("EYELOOP_ROBOT_STATE", rejection, start);
  EXPECT_EQ(out.str(),
            "eyeloop servo: dropped a message on EYELOOP_ROBOT_STATE (too_large): robot_state_t: "
            "num_joints 2147483647 is above the limit 16\n");
  // 1000 drops within the next second: no line (the control: a line for each would be 1000).
  for (int k = 1; k <= 1000; ++k) {
    log.Add("EYELOOP_ROBOT_STATE", rejection, start + std::chrono::microseconds(999 * k));
  }
  EXPECT_EQ(Lines(out.str()), 1);
  log.Add("EYELOOP_CAMERA_IMAGE", rejection, start + std::chrono::milliseconds(1200));
  EXPECT_EQ(Lines(out.str()), 2);
  EXPECT_NE(out.str().find("dropped 1001 more messages in 1.2 s, the last on EYELOOP_CAMERA_IMAGE"),
            std::string::npos)
      << out.str();
  log.Flush();
  EXPECT_EQ(Lines(out.str()), 2) << "nothing pending";
  log.Add("EYELOOP_CAMERA_IMAGE", rejection, start + std::chrono::milliseconds(1300));
  log.Flush();
  EXPECT_EQ(Lines(out.str()), 3);
}

TEST(DropLogTest, DropCountsToJsonHasTheKindsWithACount) {
  messages::DropCounts drops;
  drops.Add("A", messages::RejectionKind::kNotFinite);
  const nlohmann::ordered_json json = DropCountsToJson(drops);
  EXPECT_EQ(json["total"], 1);
  EXPECT_EQ(json["by_channel"]["A"].size(), 1u);
  EXPECT_EQ(json["by_channel"]["A"]["not_finite"], 1);
}

}  // namespace
}  // namespace eyeloop::app
