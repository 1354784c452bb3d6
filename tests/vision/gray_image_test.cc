#include "vision/gray_image.h"

#include "core/input_error.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace eyeloop::vision {
namespace {

namespace fs = std::filesystem;

class GrayImageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ =
        fs::temp_directory_path() / ("eyeloop_gray_image_test_" + std::to_string(::getpid()));
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  std::string Path(const std::string& name) const { return (directory_ / name).string(); }
  fs::path directory_;
};

TEST_F(GrayImageTest, ReadsAGreyPngPixelForPixel) {
  cv::Mat mat(3, 4, CV_8UC1);
  for (int v = 0; v < 3; ++v) {
    for (int u = 0; u < 4; ++u) mat.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(10 * v + u);
  }
  ASSERT_TRUE(cv::imwrite(Path("grey.png"), mat));
  const GrayImage image = ReadGrayImage(Path("grey.png"));
  EXPECT_EQ(image.width, 4);
  EXPECT_EQ(image.height, 3);
  EXPECT_EQ(image.name, Path("grey.png"));
  ASSERT_EQ(image.pixels.size(), 12u);
  for (int v = 0; v < 3; ++v) {
    for (int u = 0; u < 4; ++u) EXPECT_EQ(image.pixels[static_cast<size_t>(v * 4 + u)], 10 * v + u);
  }
  EXPECT_NO_THROW(ValidateGrayImage(image));
}

TEST_F(GrayImageTest, WritesWhatReadGivesBackAndNamesAnUnwritablePath) {
  GrayImage image{5, 2, {0, 1, 2, 3, 4, 250, 251, 252, 253, 254}, "written"};
  WriteGrayImage(Path("written.png"), image);
  const GrayImage read = ReadGrayImage(Path("written.png"));
  EXPECT_EQ(read.width, 5);
  EXPECT_EQ(read.height, 2);
  EXPECT_EQ(read.pixels, image.pixels);
  try {
    WriteGrayImage(Path("no-such-folder/written.png"), image);
    FAIL() << "wrote into a missing folder";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("no-such-folder/written.png: cannot write"),
              std::string::npos)
        << error.what();
  }
}

TEST_F(GrayImageTest, ConvertsColourToGrey) {
  const cv::Mat colour(2, 2, CV_8UC3, cv::Scalar(200, 200, 200));
  ASSERT_TRUE(cv::imwrite(Path("colour.png"), colour));
  const GrayImage image = ReadGrayImage(Path("colour.png"));
  ASSERT_EQ(image.pixels.size(), 4u);
  EXPECT_EQ(image.pixels[0], 200);
}

TEST_F(GrayImageTest, MissingAndUnreadableFilesAreAnErrorNamingTheFile) {
  try {
    ReadGrayImage(Path("missing.png"));
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), Path("missing.png") + ": cannot open the image file");
  }
  std::ofstream(Path("text.png")) << "not an image";
  try {
    ReadGrayImage(Path("text.png"));
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), Path("text.png") + ": not a readable image");
  }
}

TEST(GrayImageValidationTest, SizeAndPixelCountMustAgree) {
  GrayImage image;
  image.name = "bad";
  EXPECT_THROW(ValidateGrayImage(image), InputError);
  image.width = 2;
  image.height = 2;
  image.pixels.resize(3);
  EXPECT_THROW(ValidateGrayImage(image), InputError);
  image.pixels.resize(4);
  EXPECT_NO_THROW(ValidateGrayImage(image));
}

}  // namespace
}  // namespace eyeloop::vision
