#include "io/target_detections.h"

#include "core/file_io.h"
#include "core/input_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

namespace eyeloop::io {
namespace {

class TargetDetectionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("target_detections_test_" + std::to_string(::getpid()) + ".csv"))
                .string();
  }
  void TearDown() override { std::filesystem::remove(path_); }

  std::string ErrorOf(const std::string& text) const {
    WriteFileAtomically(path_, text);
    try {
      ReadTargetDetections(path_);
    } catch (const InputError& error) {
      return error.what();
    }
    return "(no error)";
  }

  std::string path_;
};

TEST_F(TargetDetectionsTest, WhatIsWrittenReadsBackExactly) {
  const std::vector<TargetDetection> written = {
      {1, 54, 0, 0.051234567890123, "view-1.png"},
      {12, 24, 3, 1.0 / 3.0, "dir with, commas/b.png"},
  };
  WriteFileAtomically(path_, TargetDetectionsCsv(written));
  const std::vector<TargetDetection> read = ReadTargetDetections(path_);
  ASSERT_EQ(read.size(), 2u);
  for (size_t k = 0; k < read.size(); ++k) {
    EXPECT_EQ(read[k].index, written[k].index);
    EXPECT_EQ(read[k].points, written[k].points);
    EXPECT_EQ(read[k].rejected_points, written[k].rejected_points);
    EXPECT_EQ(read[k].reprojection_rms_px, written[k].reprojection_rms_px);
    EXPECT_EQ(read[k].image, written[k].image);
  }
}

TEST_F(TargetDetectionsTest, CommentsBlankLinesAByteOrderMarkAndCrlfAreAccepted) {
  WriteFileAtomically(path_,
                      "\xEF\xBB\xBF# from eyeloop poses\r\n"
                      "index,points,rejected_points,reprojection_rms_px,image\r\n\r\n"
                      "3,4,0,0.2,a.png\r\n");
  const std::vector<TargetDetection> read = ReadTargetDetections(path_);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].image, "a.png");
}

TEST_F(TargetDetectionsTest, BadLinesAreRefusedNamingTheLineAndTheColumn) {
  const std::string header = "index,points,rejected_points,reprojection_rms_px,image\n";
  const struct {
    std::string text;
    std::string message;
  } cases[] = {
      {"", ":1: no header line"},
      {"index,points,image\n", ":1: wrong header"},
      {header + "1,54,0,0.1\n", ":2: 4 columns, expected 5"},
      {header + "-1,54,0,0.1,a.png\n", ":2: column index: '-1' is not a whole number"},
      {header + "1,0,0,0.1,a.png\n", ":2: column points: '0' is not a whole number in 1.."},
      {header + "1,5.5,0,0.1,a.png\n", ":2: column points: '5.5'"},
      {header + "1,99999999999,0,0.1,a.png\n", ":2: column points: '99999999999'"},
      {header + "1,54,x,0.1,a.png\n", ":2: column rejected_points"},
      {header + "1,54,0,nan,a.png\n", ":2: column reprojection_rms_px"},
      {header + "1,54,0,-0.1,a.png\n", ":2: column reprojection_rms_px: '-0.1' is negative"},
      {header + "1,54,0,0.1, \n", ":2: column image is empty"},
      {header + "1,54,0,0.1,a.png\n1,54,0,0.1,b.png\n", ":3: index 1 is given twice"},
  };
  for (const auto& [text, message] : cases) {
    const std::string error = ErrorOf(text);
    EXPECT_NE(error.find(path_ + message), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace eyeloop::io
