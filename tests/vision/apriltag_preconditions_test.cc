// The inputs on which the AprilTag 3.1 bundled in ViSP 3.5 segfaults or aborts, refused before it
// is called (vision/apriltag_estimator.h, vision/camera_intrinsics.h). Each refused case below
// crashes this test binary when its guard is taken out; each has a control at the edge of the
// accepted range that runs AprilTag and must not crash.
#include "vision/apriltag_estimator.h"

#include "test_utilities/input_error.h"
#include "vision/synthetic_camera.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <utility>

namespace eyeloop::vision {
namespace {

using test::ThrowsInputErrorMentioning;

constexpr int kWidth = 640;
constexpr int kHeight = 480;

CameraIntrinsics TestIntrinsics() {
  return MakeIntrinsicsWithoutDistortion(600.0, 600.0, 320.0, 240.0);
}

// Intrinsics centred on an image of that size (the principal point bound is relative to it).
CameraIntrinsics CentredIntrinsics(int width, int height) {
  return MakeIntrinsicsWithoutDistortion(600.0, 600.0, width / 2.0, height / 2.0);
}

GrayImage Noise(int width, int height) {
  GrayImage image;
  image.width = width;
  image.height = height;
  image.name = "noise.png";
  std::mt19937 rng(5);
  image.pixels.resize(static_cast<size_t>(width) * static_cast<size_t>(height));
  for (std::uint8_t& pixel : image.pixels) pixel = static_cast<std::uint8_t>(rng() & 255u);
  return image;
}

// A frontal tag 10 cm wide at 0.5 m, about 120 px across.
const GrayImage& TagImage() {
  static const GrayImage image = [] {
    std::mt19937 rng(11);
    Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
    cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    cMo.translation() = Eigen::Vector3d(0.01, -0.02, 0.5);
    return test::RenderPlane(TestIntrinsics(), kWidth, kHeight, cMo, test::AprilTagTexture(3, 0.1),
                             &rng, 2.0, 0.0, 1);
  }();
  return image;
}

AprilTagOptions Options(double tag_size_m = 0.1) {
  AprilTagOptions options;
  options.tag_size_m = tag_size_m;
  return options;
}

CameraIntrinsics WithPrincipalPoint(double u0, double v0) {
  CameraIntrinsics intrinsics = TestIntrinsics();
  intrinsics.u0 = u0;
  intrinsics.v0 = v0;
  return intrinsics;
}

TEST(AprilTagPreconditionsTest, TheControlImageShowsTheTag) {
  EXPECT_TRUE(EstimateAprilTagPose(TagImage(), TestIntrinsics(), Options()).detected);
}

// Segfaulted in `eyeloop poses`, `calibrate --lcm-log` and a running `servo`.
TEST(AprilTagPreconditionsTest, ImagesOfFourRowsOrLessAreRefused) {
  AprilTagEstimator estimator(Options());
  for (const std::pair<int, int>& size : {std::pair{1, 1}, std::pair{640, 2}, std::pair{12, 4}}) {
    const int width = size.first, height = size.second;
    const GrayImage image = Noise(width, height);
    EXPECT_TRUE(ThrowsInputErrorMentioning(
        [&] { estimator.Estimate(image, CentredIntrinsics(width, height)); },
        "noise.png: a " + std::to_string(width) + "x" + std::to_string(height) +
            " image is too small for AprilTag"));
  }
  EXPECT_FALSE(estimator.Estimate(Noise(8, 8), CentredIntrinsics(8, 8)).detected);
}

// `servo --quad-decimate 240` on 640x480 images segfaulted.
TEST(AprilTagPreconditionsTest, ADecimationThatLeavesTooFewPixelsIsRefused) {
  AprilTagOptions options = Options();
  options.quad_decimate = 240.0f;
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] { EstimateAprilTagPose(TagImage(), TestIntrinsics(), options); },
      "it is 2x2 after quad_decimate 240"));
  options.quad_decimate = 60.0f;  // 10x8: runs, finds nothing
  EXPECT_FALSE(EstimateAprilTagPose(TagImage(), TestIntrinsics(), options).detected);
  EXPECT_EQ(DecimatedImageSize(640, 480, 1.5f), std::make_pair(426, 320));
  EXPECT_EQ(DecimatedImageSize(640, 480, 2.9f), std::make_pair(320, 240));
  EXPECT_EQ(DecimatedImageSize(640, 480, 3e38f), std::make_pair(0, 0));
  options.quad_decimate = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { AprilTagEstimator estimator(options); },
                                         "quad_decimate must be finite"));
}

// A blur kernel wider than the (decimated) image: AprilTag's convolve writes outside the image.
TEST(AprilTagPreconditionsTest, ABlurWiderThanTheImageIsRefused) {
  AprilTagOptions options = Options();
  options.quad_sigma = 1000.0f;
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { AprilTagEstimator estimator(options); },
                                         "quad_sigma must be in 0..10 px, got 1000"));
  options.quad_sigma = 10.0f;  // a kernel of 41 px
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] { EstimateAprilTagPose(Noise(40, 40), CentredIntrinsics(40, 40), options); },
      "needs at least 41 px on each side (the blur kernel of quad_sigma)"));
  EXPECT_FALSE(EstimateAprilTagPose(Noise(41, 41), CentredIntrinsics(41, 41), options).detected);
  EXPECT_EQ(BlurKernelSizePx(0.8f), 3);
  EXPECT_EQ(BlurKernelSizePx(0.2f), 1);
  EXPECT_EQ(BlurKernelSizePx(0.0f), 1);
}

// Aborted on matd.cpp's assertions in AprilTag's pose estimate.
TEST(AprilTagPreconditionsTest, PrincipalPointsFarFromTheImageAreRefused) {
  AprilTagEstimator estimator(Options());
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] { estimator.Estimate(TagImage(), WithPrincipalPoint(1e6, 240.0)); },
      "camera intrinsic u0 = 1e+06 px is more than 10 image widths from the centre of a 640x480 "
      "image"));
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] { estimator.Estimate(TagImage(), WithPrincipalPoint(320.0, -1e6)); },
      "camera intrinsic v0 = -1e+06 px is more than 10 image heights"));
  // The bound itself: AprilTag runs.
  EXPECT_NO_THROW(estimator.Estimate(TagImage(), WithPrincipalPoint(320.0 + 6400.0, 240.0)));
  EXPECT_NO_THROW(estimator.Estimate(TagImage(), WithPrincipalPoint(320.0, 240.0 - 4800.0)));
}

TEST(AprilTagPreconditionsTest, ACameraXmlWithAFarPrincipalPointIsRefusedWhenLoaded) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("eyeloop_far_u0_" + std::to_string(getpid()) + ".xml"))
                               .string();
  std::ofstream(path) << R"(<?xml version="1.0"?>
<root><camera><name>Camera</name><image_width>640</image_width><image_height>480</image_height>
<model><type>perspectiveProjWithoutDistortion</type>
<px>600</px><py>600</py><u0>-1e6</u0><v0>240</v0></model></camera></root>
)";
  // Unguarded, the file loads and the estimate aborts.
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] {
        EstimateAprilTagPose(TagImage(), LoadCameraIntrinsicsXml(path, "Camera"), Options());
      },
                                         path + ": camera 'Camera': camera intrinsic u0 = "
                                                "-1e+06 px is more than 10 image widths"));
  std::filesystem::remove(path);
}

TEST(AprilTagPreconditionsTest, FocalLengthsOutsideTheRangeAreRefused) {
  // Unguarded, both estimates abort.
  AprilTagEstimator estimator(Options());
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] {
        estimator.Estimate(TagImage(), MakeIntrinsicsWithoutDistortion(1e6, 1e6, 320.0, 240.0));
      },
      "camera intrinsic px = 1e+06 px is outside 1..100000 px"));
  EXPECT_TRUE(ThrowsInputErrorMentioning(
      [&] {
        estimator.Estimate(TagImage(),
                           MakeIntrinsicsWithoutDistortion(1e5, 1.0, 320.0 + 6400.0, 240.0 + 4800.0));
      },
      "differ by more than a factor 10"));
  EXPECT_NO_THROW(estimator.Estimate(TagImage(), MakeIntrinsicsWithoutDistortion(1e5, 1e5, 320.0, 240.0)));
  EXPECT_NO_THROW(estimator.Estimate(TagImage(), MakeIntrinsicsWithoutDistortion(1.0, 1.0, 320.0, 240.0)));
}

// `--tag-size 1e300` and `--tag-size 1e-300` aborted.
TEST(AprilTagPreconditionsTest, TagSizesOutsideTheRangeAreRefused) {
  for (const double size : {1e300, 1e-300}) {
    EXPECT_TRUE(ThrowsInputErrorMentioning(
        [&] { EstimateAprilTagPose(TagImage(), TestIntrinsics(), Options(size)); },
        "AprilTag size must be a length of 0.0001..100 m"));
  }
  for (const double size : {1e-4, 100.0}) {
    EXPECT_NO_THROW(EstimateAprilTagPose(TagImage(), TestIntrinsics(), Options(size)));
  }
}

}  // namespace
}  // namespace eyeloop::vision
