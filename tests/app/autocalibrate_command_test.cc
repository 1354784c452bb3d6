// eyeloop autocalibrate and eyeloop demo --autocalibrate, run as a user would: the demo makes
// images of an unknown scene and robot poses, the command calibrates from those files alone.
#include "test_utilities/cli_fixture.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace eyeloop {
namespace {

class AutocalibrateCommandTest : public test::CliFixture {
 protected:
  nlohmann::json ReadJson(const std::string& name) const {
    std::ifstream file(Path(name));
    return nlohmann::json::parse(file);
  }

  // The demo's files for `stations` stations, in out/autocalibration/.
  std::vector<std::string> Images(int stations) const {
    std::vector<std::string> images;
    for (int i = 0; i < stations; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "image-%03d.png", i);
      images.push_back(Path(std::string("out/autocalibration/") + name));
    }
    return images;
  }
  std::string Poses() const { return Path("out/autocalibration/robot_poses.csv"); }

  std::vector<std::string> Arguments(const std::vector<std::string>& images) const {
    std::vector<std::string> arguments = {"--intrinsics", "600,600,320,240", "--robot-poses",
                                          Poses()};
    arguments.insert(arguments.end(), images.begin(), images.end());
    return arguments;
  }
};

TEST_F(AutocalibrateCommandTest, DemoThenCommandOnItsFilesFindEmcAndLambda) {
  const test::CommandResult demo =
      Run("demo", {"--autocalibrate", "--stations", "8", "--output", Path("out")});
  ASSERT_EQ(demo.exit_code, 0) << demo.out << demo.err;
  EXPECT_NE(demo.out.find("against the simulator's truth"), std::string::npos) << demo.out;
  const nlohmann::json demo_json = ReadJson("out/autocalibration.json");
  EXPECT_EQ(demo_json["observability"], "full");
  const nlohmann::json& comparison = demo_json["truth"]["comparison"];
  EXPECT_LT(comparison["rotation_error_deg"].get<double>(), 0.5);
  EXPECT_LT(comparison["translation_error_mm"].get<double>(), 3.0);
  EXPECT_LT(std::abs(comparison["lambda_error"].get<double>()), 0.01);
  EXPECT_EQ(test::ReadTextFile(Path("out/scene.ply")).substr(0, 4), "ply\n");

  std::vector<std::string> arguments = Arguments(Images(8));
  arguments.insert(arguments.end(), {"--json", Path("a.json"), "--ply", Path("a.ply")});
  const test::CommandResult command = Run("autocalibrate", arguments);
  ASSERT_EQ(command.exit_code, 0) << command.out << command.err;
  EXPECT_NE(command.out.find("essential"), std::string::npos) << command.out;
  const nlohmann::json json = ReadJson("a.json");
  EXPECT_EQ(json["observability"], "full");
  EXPECT_EQ(json["autocalibration"]["scale_model"], "common");
  EXPECT_EQ(json["autocalibration"]["pairs"].size(), 7u);
  for (const nlohmann::json& pair : json["autocalibration"]["pairs"]) {
    EXPECT_EQ(pair["model"], "essential") << pair["reason"];
    EXPECT_TRUE(pair["chained"].get<bool>());
    EXPECT_FALSE(pair["reason"].get<std::string>().empty());
  }
  // The files hold exactly the demo's images and poses: the same answer.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(json["eMc"]["translation"][k].get<double>(),
                demo_json["eMc"]["translation"][k].get<double>(), 1e-9);
  }
  EXPECT_NEAR(json["scale"].get<double>(), demo_json["scale"].get<double>(), 1e-9);
  const std::string ply = test::ReadTextFile(Path("a.ply"));
  EXPECT_NE(ply.find("element vertex "), std::string::npos);
  EXPECT_NE(ply.find("unit: metres"), std::string::npos);

  // Bad input, each answered with exit code 2 and a message naming the problem.
  std::vector<std::string> images = Images(8);
  images.pop_back();
  test::CommandResult bad = Run("autocalibrate", Arguments(images));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("8 robot poses but 7 images"), std::string::npos) << bad.err;

  images = Images(8);
  { std::ofstream(Path("broken.png")) << "not an image"; }
  images[3] = Path("broken.png");
  bad = Run("autocalibrate", Arguments(images));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("broken.png: not a readable image"), std::string::npos) << bad.err;

  // A textureless image (a uniform grey PGM of the camera's size) cannot be placed.
  {
    std::ofstream flat(Path("flat.pgm"), std::ios::binary);
    flat << "P5\n640 480\n255\n" << std::string(640 * 480, static_cast<char>(128));
  }
  images = Images(8);
  images[5] = Path("flat.pgm");
  bad = Run("autocalibrate", Arguments(images));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("flat.pgm: 0 SIFT keypoints"), std::string::npos) << bad.err;

  bad = Run("autocalibrate", {"--robot-poses", Poses(), Images(8)[0]});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--intrinsics is required"), std::string::npos) << bad.err;
}

TEST_F(AutocalibrateCommandTest, PureRotationsSayTheScaleIsUnobservable) {
  const test::CommandResult demo = Run(
      "demo", {"--autocalibrate", "--pure-rotations", "--stations", "8", "--output", Path("out")});
  ASSERT_EQ(demo.exit_code, 0) << demo.out << demo.err;
  EXPECT_NE(demo.out.find("unobservable"), std::string::npos) << demo.out;
  const nlohmann::json json = ReadJson("out/autocalibration.json");
  EXPECT_FALSE(json["scale_observable"].get<bool>());
  EXPECT_TRUE(!json.contains("scale") || json["scale"].is_null()) << json.dump(2);
  EXPECT_TRUE(!json.contains("scales")) << json.dump(2);
  EXPECT_LT(json["truth"]["comparison"]["rotation_error_deg"].get<double>(), 0.5);
}

TEST_F(AutocalibrateCommandTest, PlanarSceneTakesTheHomographyPath) {
  const test::CommandResult demo = Run(
      "demo", {"--autocalibrate", "--planar-scene", "--stations", "8", "--output", Path("out")});
  ASSERT_EQ(demo.exit_code, 0) << demo.out << demo.err;
  const nlohmann::json json = ReadJson("out/autocalibration.json");
  for (const nlohmann::json& pair : json["autocalibration"]["pairs"]) {
    EXPECT_EQ(pair["model"], "homography-plane") << pair["reason"];
  }
  EXPECT_LT(json["truth"]["comparison"]["rotation_error_deg"].get<double>(), 0.5);
  EXPECT_LT(json["truth"]["comparison"]["translation_error_mm"].get<double>(), 3.0);
  EXPECT_LT(std::abs(json["truth"]["comparison"]["lambda_error"].get<double>()), 0.01);
}

}  // namespace
}  // namespace eyeloop
