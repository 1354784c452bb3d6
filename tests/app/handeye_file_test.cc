// app/handeye_file.h: the servo's --eMc file, JSON or ViSP YAML, refused by name when it is a
// folder, has trailing garbage or holds an implausible translation.
#include "app/handeye_file.h"

#include "test_utilities/input_error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace eyeloop::app {
namespace {

using test::InputErrorMessage;
using ::testing::HasSubstr;

class HandEyeFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::path(::testing::TempDir()) / "eyeloop_handeye_file_test";
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
  }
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

TEST_F(HandEyeFileTest, JsonIsReadWholeOrRefusedWithThePosition) {
  EXPECT_EQ(LoadHandEye(Write("eMc.json", kCalibrateJson)).translation().z(), 0.1);  // control
  EXPECT_THAT(InputErrorMessage([&] {
                LoadHandEye(Write("eMc.json", std::string(kCalibrateJson) + "\n}garbage"));
              }),
              HasSubstr("eMc.json: not valid JSON at line 2, column 1"));
}

TEST_F(HandEyeFileTest, AFolderIsNamedNotAnInternalError) {
  const std::string folder = (folder_ / "eMc.json").string();
  std::filesystem::create_directories(folder);
  EXPECT_THAT(InputErrorMessage([&] { LoadHandEye(folder); }),
              HasSubstr(folder + ": cannot open file: it is a folder"));
  const std::string yaml_folder = (folder_ / "eMc.yaml").string();
  std::filesystem::create_directories(yaml_folder);
  EXPECT_THAT(InputErrorMessage([&] { LoadHandEye(yaml_folder); }),
              HasSubstr("it is a folder"));
}

TEST_F(HandEyeFileTest, HugeTranslationIsRefused) {
  EXPECT_THAT(InputErrorMessage([&] {
                LoadHandEye(Write("eMc.json", R"({"eMc": {"translation": [0, 1e155, 0.1],
                                                  "quaternion_wxyz": [1, 0, 0, 0]}})"));
              }),
              HasSubstr("eMc.json: eMc: translation y: 1e+155 m is beyond the bound"));
}

}  // namespace
}  // namespace eyeloop::app
