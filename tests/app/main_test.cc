// app/main.cc: build/bin/eyeloop runs `--help` and `calibrate` on station files without loading
// ViSP's vision stack or OpenCV's codecs, and hands every other run to the full executable
// with the same arguments and exit code.
#include "test_utilities/cli_fixture.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace eyeloop {
namespace {

// The shared objects the dynamic loader would load for `executable` (ld.so's trace mode, which
// loads nothing and runs nothing).
std::string LoadedObjects(const std::string& executable) {
  const std::string command = "LD_TRACE_LOADED_OBJECTS=1 " + test::ShellQuote(executable);
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  size_t read = 0;
  while ((read = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, read);
  pclose(pipe);
  return out;
}

const std::string kLight = std::string(EYELOOP_BINARY_DIR) + "/bin/eyeloop";
const std::string kFull = std::string(EYELOOP_BINARY_DIR) + "/libexec/eyeloop/eyeloop-full";

TEST(MainTest, TheLightExecutableLoadsNeitherViSPsVisionStackNorOpenCVsCodecs) {
  const std::string light = LoadedObjects(kLight);
  EXPECT_NE(light.find("libvisp_core"), std::string::npos) << light;
  for (const char* heavy : {"libvisp_vision", "libvisp_detection", "libvisp_io",
                            "libopencv_imgcodecs", "libgdal", "liblcm"}) {
    EXPECT_EQ(light.find(heavy), std::string::npos) << heavy << " in\n" << light;
  }
  // Control: the full executable loads them.
  const std::string full = LoadedObjects(kFull);
  EXPECT_NE(full.find("libvisp_vision"), std::string::npos) << full;
  EXPECT_NE(full.find("libopencv_imgcodecs"), std::string::npos) << full;
}

class MainCommandTest : public test::CliFixture {};

TEST_F(MainCommandTest, OtherCommandsRunInTheFullExecutableWithTheirExitCodes) {
  const test::CommandResult servo = Run("servo", {"--help"});
  EXPECT_EQ(servo.exit_code, 0) << servo.err;
  EXPECT_NE(servo.out.find("usage: eyeloop servo"), std::string::npos) << servo.out;
  const test::CommandResult bad = Run("poses", {"--no-such-option"});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  // calibrate's own usage errors come from whichever executable parses them, the same way.
  const test::CommandResult peer = Run("calibrate", {Path("missing.csv"), "--method", "visp"});
  EXPECT_EQ(peer.exit_code, 2);
  EXPECT_NE(peer.err.find("missing.csv"), std::string::npos) << peer.err;
  const test::CommandResult own = Run("calibrate", {Path("missing.csv")});
  EXPECT_EQ(own.exit_code, 2);
  EXPECT_EQ(own.err, peer.err);
}

}  // namespace
}  // namespace eyeloop
