// eyeloop demo, servo and simrobot run as a user would.
#include "test_utilities/cli_fixture.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace eyeloop {
namespace {

class DemoCommandTest : public test::CliFixture {
 protected:
  nlohmann::json ReadJson(const std::string& name) const {
    std::ifstream file(Path(name));
    return nlohmann::json::parse(file);
  }
};

TEST_F(DemoCommandTest, CalibratesThenServosThroughTheMissionWithinTheTarget) {
  const test::CommandResult result =
      Run("demo", {"--seed", "4", "--output", Path("out"), "--json", Path("demo.json")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_NE(result.out.find("[1/2]"), std::string::npos);
  EXPECT_NE(result.out.find("[2/2]"), std::string::npos);
  const nlohmann::json json = ReadJson("demo.json");
  EXPECT_EQ(json["calibration"]["estimate"]["observability"], "full");
  EXPECT_EQ(json["calibration"]["estimate"]["outliers"], json["calibration"]["true_outliers"]);
  EXPECT_LT(json["calibration"]["comparison"][0]["rotation_error_deg"].get<double>(), 0.2);
  EXPECT_TRUE(json["servo"]["mission_complete"].get<bool>());
  EXPECT_TRUE(json["all_goals_within_target"].get<bool>());
  EXPECT_EQ(json["servo"]["commands_refused"].get<int>(), 0);
  for (const nlohmann::json& goal : json["servo"]["goals"]) {
    EXPECT_LE(goal["true_translation_error_m"].get<double>(), 0.5e-3) << goal["name"];
    EXPECT_LE(goal["true_rotation_error_deg"].get<double>(), 0.1) << goal["name"];
    EXPECT_LT(goal["decay_rate_relative_error"].get<double>(), 0.05) << goal["name"];
  }
  EXPECT_TRUE(std::filesystem::exists(Path("out/result.json")));
  EXPECT_GT(std::filesystem::file_size(Path("out/servo_log.csv")), 1000u);
  EXPECT_GT(std::filesystem::file_size(Path("out/servo_plot.png")), 1000u);
}

// The issue's case: knocked at 6 s, before the updater's window has settled; the updater used
// to miss it and call an estimate mixing both mounts usable. The JSON reports the knock, its
// detection and the final eMc against the current mount.
TEST_F(DemoCommandTest, AKnockBeforeTheEstimateSettledIsFoundAndFollowed) {
  const test::CommandResult result =
      Run("demo", {"--seed", "1", "--initial-eMc-error", "10,50", "--bump-camera", "6,4,10",
                   "--output", Path("out"), "--json", Path("demo.json")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const nlohmann::json servo = ReadJson("demo.json")["servo"];
  ASSERT_EQ(servo["knocks"].size(), 1u);
  EXPECT_DOUBLE_EQ(servo["knocks"][0]["time_s"].get<double>(), 6.0);
  ASSERT_EQ(servo["changes"].size(), 1u) << servo["changes"].dump();
  EXPECT_FALSE(servo["changes"][0]["false_alarm"].get<bool>());
  EXPECT_LE(servo["changes"][0]["latency_s"].get<double>(), 1.0);
  EXPECT_EQ(servo["changes"][0]["by"], "change detector");
  EXPECT_TRUE(servo["handeye_within_0.1_deg_1_mm"].get<bool>());
  EXPECT_LT(servo["final_handeye_error_deg"].get<double>(), 0.1);
  EXPECT_LT(servo["final_handeye_error_m"].get<double>(), 1e-3);
  EXPECT_TRUE(servo["online_estimate"]["usable"].get<bool>());
  EXPECT_EQ(servo["online_estimate"]["window_stations"],
            servo["online_estimate"]["window_stations_of_the_current_mount"]);
  // The batch comparison is on every image since the knock, not on the updater's keyframes.
  const nlohmann::json batch = servo["batch_maximum_likelihood_on_the_current_mount"];
  EXPECT_TRUE(batch["converged"].get<bool>());
  EXPECT_GT(batch["stations"].get<int>(), 300);
  EXPECT_LT(batch["rotation_error_deg"].get<double>(), 0.05);
}

TEST_F(DemoCommandTest, BadOptionsExit2NamingTheOption) {
  const test::CommandResult demo = Run("demo", {"--features", "corners"});
  EXPECT_EQ(demo.exit_code, 2);
  EXPECT_NE(demo.err.find("--features"), std::string::npos) << demo.err;
  const test::CommandResult servo = Run("servo", {"--goal", "0,0,0.5,0,1,0,0"});
  EXPECT_EQ(servo.exit_code, 2);
  EXPECT_NE(servo.err.find("--eMc"), std::string::npos) << servo.err;
  {
    std::ofstream(Path("undetermined.json"))
        << R"({"eMc": {"translation": null, "quaternion_wxyz": [1, 0, 0, 0]},
               "observability": "rotation_only"})";
  }
  const test::CommandResult undetermined = Run("servo", {"--eMc", Path("undetermined.json")});
  EXPECT_EQ(undetermined.exit_code, 2);
  EXPECT_NE(undetermined.err.find("rotation_only"), std::string::npos) << undetermined.err;
  const test::CommandResult simrobot = Run("simrobot", {"--mode", "fast"});
  EXPECT_EQ(simrobot.exit_code, 2);
  EXPECT_NE(simrobot.err.find("--mode"), std::string::npos) << simrobot.err;
}

// Issue 13: values that used to wrap around, reach a library as an "internal error" or swallow
// the next option are usage errors (exit 2) naming the option, before any work is done.
TEST_F(DemoCommandTest, OutOfRangeValuesAndFoldersAreUsageErrors) {
  std::filesystem::create_directories(Path("folder.json"));
  std::ofstream(Path("eMc.json"))
      << R"({"eMc": {"translation": [0, 0, 0.1], "quaternion_wxyz": [1, 0, 0, 0]}})";
  std::ofstream(Path("board.json")) << R"({"target": "chessboard", "board": [9, 6]})";
  std::ofstream(Path("tag.json")) << R"({"target": "apriltag", "tag-size": 0.05})";
  const struct {
    std::string command;
    std::vector<std::string> arguments;
    std::string message;
  } cases[] = {
      {"demo", {"--stations", "99999999999"}, "--stations: '99999999999' is outside 3..10000"},
      {"demo", {"--autocalibrate", "--stations", "101"}, "--stations: '101' is outside 3..100"},
      {"demo", {"--noise", "-1,1"}, "--noise: both sigmas in [0, 1000]"},
      {"demo", {"--latency", "1e300"}, "--latency: '1e300' is outside [0, 1] s"},
      {"servo", {"--eMc", Path("folder.json")}, "folder.json: cannot open file: it is a folder"},
      {"servo",
       {"--eMc", Path("eMc.json"), "--mission", Path("folder.json")},
       "folder.json: cannot open file: it is a folder"},
      {"servo", {"--eMc", Path("eMc.json"), "--timeout", "1e300"}, "--timeout: '1e300' is outside"},
      {"servo",
       {"--eMc", Path("eMc.json"), "--tag-id", "4294967296"},
       "--tag-id: '4294967296' is outside 0..586"},
      {"servo", {"--eMc", Path("eMc.json"), "--goal", "0,0,0.5,0,1,0,0,"}, "--goal"},
      {"simrobot", {"--samples", "4294967297"}, "--samples: '4294967297' is outside 1..256"},
      {"simrobot", {"--seed", "-1"}, "--seed: '-1' is outside 0..4294967295"},
      {"simrobot", {"--report", "--duration"}, "--report needs a value FILE.json"},
      {"simrobot",
       {"--target-file", Path("board.json")},
       "board.json: --target chessboard needs --board COLSxROWS and --square M"},
      {"simrobot",
       {"--target-file", Path("tag.json"), "--tag-size", "0.05"},
       "--target-file describes the whole target: give it without --tag-size and --tag-id"},
      {"simrobot", {"--target-file", Path("missing.json")}, "missing.json"},
      {"robot", {}, "--driver NAME is required"},
      {"robot",
       {"--driver", "viper"},
       "--driver: unknown driver 'viper'; this build has visp-viper850-sim, visp-afma6-sim"},
      {"robot",
       {"--driver", "franka"},
       "--driver franka: a Franka arm (vpRobotFranka): not in this ViSP build; this build has "
       "visp-viper850-sim, visp-afma6-sim"},
      {"robot", {"--driver", "visp-afma6-sim", "--mode", "lockstep"}, "--mode"},
      {"poses",
       {"--target", "chessboard", "--board", "100000x100000", "--square", "0.02", "--intrinsics",
        "600,600,320,240", "--csv", Path("p.csv"), Path("i.png")},
       "--board: '100000x100000': each at most 1000"},
      {"poses",
       {"--target", "apriltag", "--tag-size", "0.08", "--intrinsics", "1e-10,1,1,1", "--csv",
        Path("p.csv"), Path("i.png")},
       "camera intrinsic px = 1e-10 px is outside 1..100000 px"},
  };
  for (const auto& [command, arguments, message] : cases) {
    const test::CommandResult result = Run(command, arguments);
    EXPECT_EQ(result.exit_code, 2) << command << " " << message << ": " << result.err;
    EXPECT_NE(result.err.find(message), std::string::npos) << result.err;
  }
}

}  // namespace
}  // namespace eyeloop
