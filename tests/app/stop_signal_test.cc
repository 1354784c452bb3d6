// SIGINT and SIGTERM are a normal stop for every long-running command (CONVENTIONS.md): `eyeloop
// servo` mid-mission commands zero velocity, writes its report with result "stopped" and exits
// 0; `eyeloop simrobot` writes its report and exits 0; `eyeloop demo` writes result.json with
// result "stopped" and exits 0. Each command gets both signals, in two scenes run in a private
// network namespace (tests/test_utilities/private_network.h). The servo's control: the same
// servo run to the end of its --timeout exits 1 with result "timed_out" (a stop is not a
// success by default).
#include "core/pose.h"
#include "sim/sim_robot.h"
#include "test_utilities/cli_fixture.h"
#include "test_utilities/private_network.h"
#include "test_utilities/servo_files.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

namespace eyeloop {
namespace {

class StopSignalTest : public test::CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    network_ = test::ProbePrivateNetwork();
    if (!network_.available()) GTEST_SKIP() << network_.unavailable_reason;
    test::WriteHandEye(Path("eMc.json"), sim::SimRobotOptions().eMc);
  }

  // Runs `body` in bash in the test's folder, in a private network namespace, with $EYELOOP,
  // $URL and the helpers wait_line FILE PATTERN and stop NAME SIGNAL (signals the background
  // job whose pid is in $NAME, waits for it and writes its exit code to NAME.rc).
  void RunScene(const std::string& body) {
    std::ofstream script(Path("scene.sh"));
    script << "set -u\n"
           << "cd " << test::ShellQuote(directory_.string()) << "\n"
           << "EYELOOP=" << test::ShellQuote(std::string(EYELOOP_BINARY_DIR) + "/bin/eyeloop")
           << "\n"
           << "URL=" << test::ShellQuote(test::kPrivateLcmUrl) << "\n"
           << "trap 'kill -KILL $(jobs -p) 2>/dev/null' EXIT\n"
           << "wait_line() {\n"
           << "  for i in $(seq 1200); do\n"
           << "    grep -qE \"$2\" \"$1\" 2>/dev/null && return 0\n"
           << "    sleep 0.05\n"
           << "  done\n"
           << "  echo \"no '$2' in $1\"; cat \"$1\"; return 1\n"
           << "}\n"
           << "stop() { kill -\"$2\" \"${!1}\"; wait \"${!1}\"; echo $? > \"$1.rc\"; }\n"
           << body << "\n";
    script.close();
    const int exit_code = test::RunInPrivateNetwork(network_, Path("scene.sh"), Path("scene.out"));
    ASSERT_EQ(exit_code, 0) << "scene.sh failed:\n" << test::ReadTextFile(Path("scene.out"));
  }

  int ExitCode(const std::string& name) const {
    std::ifstream file(Path(name + ".rc"));
    int code = -1;
    file >> code;
    return code;
  }

  nlohmann::json Json(const std::string& path) const {
    std::ifstream file(Path(path));
    if (!file) {
      ADD_FAILURE() << path << " not written";
      return nlohmann::json::object();
    }
    return nlohmann::json::parse(file);
  }

  // The simulator in real time and the servo to a goal 5 cm closer and off-centre, stopped
  // once the servo is servoing: the servo with `servo_signal`, then the simulator with
  // `robot_signal`; a demo, stopped with `demo_signal` once in its servo phase.
  void StopMidMission(const std::string& servo_signal, const std::string& robot_signal,
                      const std::string& demo_signal) {
    RunScene(
        "\"$EYELOOP\" simrobot --lcm-url \"$URL\" --mode real-time --report robot.json "
        ">robot.out 2>&1 & robot=$!\n"
        "stdbuf -oL \"$EYELOOP\" servo --eMc eMc.json --goal 0.02,-0.01,0.45,0,1,0,0 "
        "--lcm-url \"$URL\" --report servo.json >servo.out 2>&1 & servo=$!\n"
        "wait_line servo.out ' mm, ' || exit 1\n"
        "stop servo " +
        servo_signal +
        "\n"
        "stop robot " +
        robot_signal +
        "\n"
        "stdbuf -oL \"$EYELOOP\" demo --output demo >demo.out 2>&1 & demo=$!\n"
        "wait_line demo.out '^\\[2/2\\]' || exit 1\n"
        "sleep 0.5\n"
        "stop demo " +
        demo_signal + "\n");
    EXPECT_EQ(ExitCode("servo"), 0) << test::ReadTextFile(Path("servo.out"));
    const nlohmann::json servo = Json("servo.json");
    EXPECT_EQ(servo.value("result", ""), "stopped");
    EXPECT_EQ(servo.value("mission_complete", true), false);
    EXPECT_GT(servo.value("commands", 0), 0);
    EXPECT_NE(test::ReadTextFile(Path("servo.out")).find("zero velocity commanded"),
              std::string::npos);
    EXPECT_EQ(ExitCode("robot"), 0) << test::ReadTextFile(Path("robot.out"));
    EXPECT_EQ(Json("robot.json").value("result", ""), "stopped");
    EXPECT_EQ(ExitCode("demo"), 0) << test::ReadTextFile(Path("demo.out"));
    const nlohmann::json demo = Json("demo/result.json");
    EXPECT_EQ(demo.value("result", ""), "stopped");
    EXPECT_TRUE(demo.contains("calibration"));
  }

  test::PrivateNetwork network_;
};

TEST_F(StopSignalTest, SigintToTheServoSigtermToTheRobotAndSigintToTheDemoAreCleanStops) {
  StopMidMission("INT", "TERM", "INT");
}

TEST_F(StopSignalTest, SigtermToTheServoSigintToTheRobotAndSigtermToTheDemoAreCleanStops) {
  StopMidMission("TERM", "INT", "TERM");
}

// The control: without a signal, a servo that does not finish its mission exits 1.
TEST_F(StopSignalTest, AServoThatTimesOutIsNotAStop) {
  RunScene(
      "\"$EYELOOP\" servo --eMc eMc.json --lcm-url \"$URL\" --timeout 1 --report servo.json "
      ">servo.out 2>&1; echo $? > servo.rc\n");
  EXPECT_EQ(ExitCode("servo"), 1) << test::ReadTextFile(Path("servo.out"));
  EXPECT_EQ(Json("servo.json").value("result", ""), "timed_out");
}

}  // namespace
}  // namespace eyeloop
