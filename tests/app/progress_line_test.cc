// The progress line (app/progress_line.h): nothing when disabled, one line rewritten in place
// when enabled, at most ten times a second within a stage, cleared at the end.
#include "app/progress_line.h"

#include <gtest/gtest.h>

#include <sstream>

namespace eyeloop::app {
namespace {

TEST(ProgressLineTest, DisabledItGivesNoCallbackAndPrintsNothing) {
  std::ostringstream out;
  ProgressLine line(out, "eyeloop calibrate", false);
  EXPECT_FALSE(line.Callback());
  line.Done();
  EXPECT_EQ(out.str(), "");
}

TEST(ProgressLineTest, EnabledItRewritesOneLineAndClearsItAtTheEnd) {
  std::ostringstream out;
  {
    ProgressLine line(out, "eyeloop autocalibrate", true);
    const ProgressCallback progress = line.Callback();
    ASSERT_TRUE(progress);
    progress("features", 0, 40);
    progress("features", 1, 40);  // within 0.1 s of the last: not shown
    progress("matching", 0, 39);  // a new stage: shown
    progress("time offset", 7, 0);
  }
  EXPECT_EQ(out.str(),
            "\r\033[Keyeloop autocalibrate: features 0/40\r\033[Keyeloop autocalibrate: matching "
            "0/39\r\033[Keyeloop autocalibrate: time offset 7\r\033[K");
}

}  // namespace
}  // namespace eyeloop::app
