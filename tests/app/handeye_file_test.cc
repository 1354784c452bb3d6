#include "app/handeye_file.h"

#include "app/estimate_json.h"
#include "calib/pipeline.h"
#include "io/handeye_export.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"
#include "test_utilities/random_poses.h"
#include "test_utilities/test_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace eyeloop::app {
namespace {

namespace fs = std::filesystem;
using test::Pose;
using test::Rot;
using test::InputErrorMessage;
using ::testing::HasSubstr;

class HandEyeFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() / ("eyeloop_handeye_file_" + std::to_string(getpid()));
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  std::string Path(const std::string& name) const { return (directory_ / name).string(); }

  // What `eyeloop calibrate --json` writes for these robot poses.
  std::string CalibrateJson(const std::vector<Eigen::Isometry3d>& fMe, const std::string& name) {
    const std::vector<calib::Station> stations = test::StationsFromRobotPoses(fMe, eMc_, fMo_);
    const calib::HandEyeEstimate estimate = calib::Calibrate(stations);
    EstimateJsonContext context;
    context.station_count = static_cast<int>(stations.size());
    std::ofstream(Path(name)) << EstimateToJson(estimate, context).dump(2) << "\n";
    return Path(name);
  }

  fs::path directory_;
  std::mt19937 rng_{1301};
  const Eigen::Isometry3d eMc_ = Pose(Rot(0.3, {1, 2, 3}), {0.05, -0.02, 0.1});
  const Eigen::Isometry3d fMo_ = Pose(Rot(2.0, {0, 0, 1}), {0.6, 0.1, -0.1});
};

// The control: stations that rotate about several axes give a file the servo takes.
TEST_F(HandEyeFileTest, AFullyDeterminedCalibrationLoads) {
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 6; ++i) fMe.push_back(test::RandomPose(rng_, 0.6, 0.3));
  const Eigen::Isometry3d loaded = LoadHandEye(CalibrateJson(fMe, "full.json"));
  EXPECT_TRUE(test::PosesNear(loaded, eMc_, 1e-8, 1e-8));
}

// Every motion about one axis determines the translation only up to a line: calibrate writes
// one point of it as "translation", and the servo must not start from that point.
TEST_F(HandEyeFileTest, ATranslationUpToALineIsRefused) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  const Eigen::Vector3d axis(0.2, 0.3, 1.0);
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 5; ++i) {
    fMe.push_back(start * Pose(Rot(0.3 * i, axis), {0.04 * i, -0.03 * i * i, 0.02 * i}));
  }
  const std::string path = CalibrateJson(fMe, "line.json");
  {
    std::ifstream file(path);
    const nlohmann::json json = nlohmann::json::parse(file);
    ASSERT_EQ(json["observability"], "translation_up_to_line");
    ASSERT_TRUE(json["eMc"]["translation"].is_array());  // a number, not a determined one
  }
  const std::string message = test::InputErrorMessage([&] { LoadHandEye(path); });
  EXPECT_NE(message.find(path + ": eMc is not fully determined (observability "
                                "translation_up_to_line)"),
            std::string::npos)
      << message;
}

TEST_F(HandEyeFileTest, EasyHandeyesCalibrationLoadsAndItsEyeOnBaseOneIsRefused) {
  io::ExportFrames frames;
  frames.parent = "tool0";
  frames.child = "camera_optical_frame";
  frames.what = "eMc";
  std::ofstream(Path("eih.yaml")) << io::ExportText(io::ExportFormat::kEasyHandeye, eMc_, frames);
  EXPECT_TRUE(test::PosesNear(LoadHandEye(Path("eih.yaml")), eMc_, 1e-10, 1e-10));
  frames.eye_in_hand = false;
  std::ofstream(Path("eob.yaml")) << io::ExportText(io::ExportFormat::kEasyHandeye, eMc_, frames);
  EXPECT_THAT(InputErrorMessage([&] { LoadHandEye(Path("eob.yaml")); }),
              HasSubstr("an eye-on-base calibration (eye_on_hand: false"));
}

TEST_F(HandEyeFileTest, ATranslationBeyondTenMetresIsRefused) {
  std::ofstream(Path("far.json"))
      << R"({"eMc": {"translation": [1e6, 0, 0], "quaternion_wxyz": [1, 0, 0, 0]},
             "observability": "full"})";
  EXPECT_TRUE(test::ThrowsInputErrorMentioning([&] { LoadHandEye(Path("far.json")); },
                                               "eMc translation is 1e+06 m long"));
  std::ofstream(Path("near.json"))
      << R"({"eMc": {"translation": [9.9, 0, 0], "quaternion_wxyz": [1, 0, 0, 0]},
             "observability": "full"})";
  EXPECT_NEAR(LoadHandEye(Path("near.json")).translation().x(), 9.9, 1e-15);
}

// Files that are not JSON or YAML of a pose, or hold implausible numbers.
class HandEyeFileInputTest : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = test::FreshTestFolder("eyeloop_handeye_file_test"); }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = (folder_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  std::filesystem::path folder_;
};

constexpr char kCalibrateJson[] =
    R"({"eMc": {"translation": [0.01, 0.02, 0.1], "quaternion_wxyz": [1, 0, 0, 0]}})";

TEST_F(HandEyeFileInputTest, JsonIsReadWholeOrRefusedWithThePosition) {
  EXPECT_EQ(LoadHandEye(Write("eMc.json", kCalibrateJson)).translation().z(), 0.1);  // control
  EXPECT_THAT(InputErrorMessage([&] {
                LoadHandEye(Write("eMc.json", std::string(kCalibrateJson) + "\n}garbage"));
              }),
              HasSubstr("eMc.json: not valid JSON at line 2, column 1"));
}

TEST_F(HandEyeFileInputTest, AFolderIsNamedNotAnInternalError) {
  const std::string folder = (folder_ / "eMc.json").string();
  std::filesystem::create_directories(folder);
  EXPECT_THAT(InputErrorMessage([&] { LoadHandEye(folder); }),
              HasSubstr(folder + ": cannot open file: it is a folder"));
  const std::string yaml_folder = (folder_ / "eMc.yaml").string();
  std::filesystem::create_directories(yaml_folder);
  EXPECT_THAT(InputErrorMessage([&] { LoadHandEye(yaml_folder); }),
              HasSubstr("it is a folder"));
}

TEST_F(HandEyeFileInputTest, HugeTranslationIsRefused) {
  EXPECT_THAT(InputErrorMessage([&] {
                LoadHandEye(Write("eMc.json", R"({"eMc": {"translation": [0, 1e155, 0.1],
                                                  "quaternion_wxyz": [1, 0, 0, 0]}})"));
              }),
              HasSubstr("eMc.json: eMc: translation y: 1e+155 m is beyond the bound"));
}

}  // namespace
}  // namespace eyeloop::app
