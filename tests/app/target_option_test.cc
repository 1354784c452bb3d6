#include "app/target_option.h"

#include "test_utilities/input_error.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace eyeloop::app {
namespace {

namespace fs = std::filesystem;
using test::ThrowsInputErrorMentioning;

class TargetOptionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() / ("eyeloop_target_option_" + std::to_string(getpid()));
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = (directory_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  fs::path directory_;
};

TEST_F(TargetOptionTest, AFileGivesWhatTheOptionsWould) {
  const std::string path = Write("charuco.json", R"({"target": "charuco", "board": [7, 5],
      "square": 0.03, "marker": 0.022, "dictionary": "5X5_100", "legacy-layout": true,
      "min-corners": 8})");
  const TargetOptionText text = ReadTargetFile(path);
  EXPECT_EQ(text.target, "charuco");
  EXPECT_EQ(text.board, "7x5");
  EXPECT_EQ(text.square, "0.03");
  EXPECT_EQ(text.dictionary, "5X5_100");
  EXPECT_EQ(text.min_corners, "8");
  EXPECT_TRUE(text.legacy_layout);
  TargetOptionText options;
  options.target_file = path;
  EXPECT_NO_THROW(TargetEstimator{options});
  const std::string tag = Write("tag.json", R"({"target": "apriltag", "tag-size": "0.05"})");
  options.target_file = tag;
  const TargetEstimator estimator(options);
  EXPECT_FALSE(estimator.FrameWarning().has_value());
}

TEST_F(TargetOptionTest, ABadFileIsRefusedNamingItAndTheKey) {
  const auto refused = [&](const std::string& json, const std::string& expected) {
    TargetOptionText options;
    options.target_file = Write("bad.json", json);
    return ThrowsInputErrorMentioning([&] { TargetEstimator{options}; }, expected);
  };
  EXPECT_TRUE(refused("[1, 2]", "bad.json: a target file holds one JSON object"));
  EXPECT_TRUE(refused(R"({"target": "apriltag", "tagsize": 0.05})",
                      "bad.json: \"tagsize\": unknown key (the keys are"));
  EXPECT_TRUE(refused(R"({"board": "7x5"})", "bad.json: no \"target\""));
  EXPECT_TRUE(refused(R"({"target": "charuco", "board": {"x": 7}})",
                      "bad.json: \"board\": expected a string or a number (or [COLS, ROWS])"));
  EXPECT_TRUE(refused(R"({"target": "charuco", "legacy-layout": 1})",
                      "bad.json: \"legacy-layout\": expected true or false"));
  // The values are checked as the options are, the file named.
  EXPECT_TRUE(refused(R"({"target": "chessboard", "board": "9x6", "square": 25})",
                      "bad.json: --square: 25 metres is more than 1"));
  EXPECT_TRUE(refused(R"({"target": "charuco", "board": [7, 5], "square": 0.03,
      "marker": 0.02, "dictionary": "9X9"})",
                      "bad.json: unknown ArUco dictionary '9X9'"));
  EXPECT_TRUE(refused("{\"target\": ", "bad.json: not valid JSON"));
  TargetOptionText missing;
  missing.target_file = (directory_ / "absent.json").string();
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { TargetEstimator{missing}; }, "absent.json"));
}

TEST_F(TargetOptionTest, AnAprilTagBundleIsItsTagsInTheFile) {
  const std::string path = Write("bundle.json", R"({"target": "apriltag-bundle",
      "tags": [{"id": 3, "size": 0.05, "centre": [0, 0]},
               {"id": 7, "size": 0.03, "centre": [0.08, 0.02], "angle": 30}],
      "min-markers": 2})");
  const TargetOptionText text = ReadTargetFile(path);
  ASSERT_EQ(text.bundle_tags.size(), 2u);
  EXPECT_EQ(text.bundle_tags[1].id, 7);
  EXPECT_DOUBLE_EQ(text.bundle_tags[1].size_m, 0.03);
  EXPECT_DOUBLE_EQ(text.bundle_tags[1].centre_m.x(), 0.08);
  EXPECT_NEAR(text.bundle_tags[1].angle_rad, 30.0 * M_PI / 180.0, 1e-15);
  TargetOptionText options;
  options.target_file = path;
  EXPECT_NO_THROW(TargetEstimator{options});

  const auto refused = [&](const std::string& json, const std::string& expected) {
    TargetOptionText bad;
    bad.target_file = Write("bad_bundle.json", json);
    return ThrowsInputErrorMentioning([&] { TargetEstimator{bad}; }, expected);
  };
  EXPECT_TRUE(refused(R"({"target": "apriltag-bundle"})", "its tags in \"tags\""));
  EXPECT_TRUE(refused(R"({"target": "apriltag-bundle", "tags": [{"id": 3, "size": 0.05}]})",
                      "\"tags\"[0]: \"centre\" must be [X, Y] in metres"));
  EXPECT_TRUE(refused(R"({"target": "apriltag-bundle", "tags": [{"id": 2.5, "size": 0.05,
      "centre": [0, 0]}]})",
                      "\"id\" must be a 36h11 id"));
  EXPECT_TRUE(refused(R"({"target": "apriltag-bundle", "tags": [{"id": 1, "size": 0.05,
      "centre": [0, 0], "turn": 3}]})",
                      "unknown key \"turn\""));
  EXPECT_TRUE(refused(R"({"target": "apriltag-bundle", "tags": [{"id": 1, "size": 0.05,
      "centre": [0, 0]}, {"id": 2, "size": 0.05, "centre": [0.01, 0]}]})",
                      "tag 1 and tag 2 overlap"));
  EXPECT_TRUE(refused(R"({"target": "apriltag-bundle", "tag-size": 0.05, "tags": [{"id": 1,
      "size": 0.05, "centre": [0, 0]}, {"id": 2, "size": 0.05, "centre": [0.1, 0]}]})",
                      "--tag-size is not for an apriltag-bundle"));
  EXPECT_TRUE(refused(R"({"target": "apriltag", "tag-size": 0.05, "tags": [{"id": 1,
      "size": 0.05, "centre": [0, 0]}]})",
                      "\"tags\" are for an apriltag-bundle, not for --target apriltag"));
}

TEST_F(TargetOptionTest, AFileAndOptionsTogetherAreRefused) {
  TargetOptionText options;
  options.target_file = Write("tag.json", R"({"target": "apriltag", "tag-size": 0.05})");
  options.tag_id = "3";
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { TargetEstimator{options}; },
                                         "--target-file describes the whole target"));
}

TEST_F(TargetOptionTest, EveryTargetChecksItsOptions) {
  TargetOptionText text;
  text.target = "apriltag-grid";
  text.board = "3x2";
  text.tag_size = "0.03";
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { TargetEstimator{text}; },
                                         "needs --board COLSxROWS, --tag-size M and --spacing M"));
  text.spacing = "0.02";  // smaller than a tag
  EXPECT_TRUE(
      ThrowsInputErrorMentioning([&] { TargetEstimator{text}; }, "a spacing larger than it"));
  text.spacing = "0.045";
  EXPECT_NO_THROW(TargetEstimator{text});
  text.separation = "0.01";
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { TargetEstimator{text}; },
                                         "--separation is only for --target aruco-grid"));

  TargetOptionText grid;
  grid.target = "circle-grid";
  grid.board = "6x6";
  grid.square = "0.034";
  const TargetEstimator circles(grid);
  ASSERT_TRUE(circles.FrameWarning().has_value());
  EXPECT_NE(circles.FrameWarning()->find("within 45 degrees"), std::string::npos);
}

}  // namespace
}  // namespace eyeloop::app
