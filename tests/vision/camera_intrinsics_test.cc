#include "vision/camera_intrinsics.h"

#include "core/input_error.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>

#include <unistd.h>

namespace eyeloop::vision {
namespace {

namespace fs = std::filesystem;
using test::MatricesNear;

constexpr char kCameraXml[] = R"(<?xml version="1.0"?>
<root>
  <camera>
    <name>Camera</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>600.5</px>
      <py>601.5</py>
      <u0>320.25</u0>
      <v0>240.75</v0>
    </model>
    <model>
      <type>perspectiveProjWithDistortion</type>
      <px>610</px>
      <py>611</py>
      <u0>321</u0>
      <v0>241</v0>
      <kud>-0.1</kud>
      <kdu>0.105</kdu>
    </model>
  </camera>
  <camera>
    <name>Camera</name>
    <image_width>1280</image_width>
    <image_height>960</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>1200</px>
      <py>1201</py>
      <u0>640</u0>
      <v0>480</v0>
    </model>
  </camera>
  <camera>
    <name>Wrist</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>-5</px>
      <py>500</py>
      <u0>320</u0>
      <v0>240</v0>
    </model>
  </camera>
</root>
)";

class CameraXmlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() /
                 ("eyeloop_camera_intrinsics_test_" + std::to_string(::getpid()));
    fs::create_directories(directory_);
    path_ = (directory_ / "camera.xml").string();
    std::ofstream(path_) << kCameraXml;
  }
  void TearDown() override { fs::remove_all(directory_); }
  fs::path directory_;
  std::string path_;
};

TEST_F(CameraXmlTest, PrefersTheModelWithDistortion) {
  const CameraIntrinsics intrinsics = LoadCameraIntrinsicsXml(path_, "Camera");
  EXPECT_EQ(intrinsics.distortion.model, DistortionModel::kVisp);
  EXPECT_EQ(intrinsics.px, 610.0);
  EXPECT_EQ(intrinsics.py, 611.0);
  EXPECT_EQ(intrinsics.u0, 321.0);
  EXPECT_EQ(intrinsics.v0, 241.0);
  EXPECT_EQ(intrinsics.distortion.coefficients[0], -0.1);
  EXPECT_EQ(intrinsics.distortion.kdu, 0.105);
  EXPECT_EQ(intrinsics.image_width, 640u);
  EXPECT_EQ(intrinsics.image_height, 480u);
}

TEST_F(CameraXmlTest, LoadsTheModelWithoutDistortionWhenAsked) {
  const CameraIntrinsics intrinsics =
      LoadCameraIntrinsicsXml(path_, "Camera", 640, 480, ProjectionModel::kWithoutDistortion);
  EXPECT_EQ(intrinsics.distortion.model, DistortionModel::kNone);
  EXPECT_EQ(intrinsics.px, 600.5);
  EXPECT_EQ(intrinsics.py, 601.5);
  EXPECT_EQ(intrinsics.u0, 320.25);
  EXPECT_EQ(intrinsics.v0, 240.75);
  EXPECT_EQ(intrinsics.distortion.coefficients[0], 0.0);
}

TEST_F(CameraXmlTest, SelectsByImageSizeAndFallsBackToTheModelWithoutDistortion) {
  const CameraIntrinsics intrinsics = LoadCameraIntrinsicsXml(path_, "Camera", 1280, 960);
  EXPECT_EQ(intrinsics.distortion.model,
            DistortionModel::kNone);  // that calibration has no distortion model
  EXPECT_EQ(intrinsics.px, 1200.0);
  EXPECT_EQ(intrinsics.image_width, 1280u);
  EXPECT_EQ(intrinsics.image_height, 960u);
  EXPECT_THROW(
      LoadCameraIntrinsicsXml(path_, "Camera", 1280, 960, ProjectionModel::kWithDistortion),
      InputError);
}

TEST_F(CameraXmlTest, AnUnknownCameraIsAnErrorListingTheCamerasInTheFile) {
  try {
    LoadCameraIntrinsicsXml(path_, "Shoulder");
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(path_ + ": no camera named 'Shoulder'", 0), 0u) << message;
    EXPECT_NE(message.find("'Camera'"), std::string::npos) << message;
    EXPECT_NE(message.find("'Wrist'"), std::string::npos) << message;
  }
  EXPECT_THROW(LoadCameraIntrinsicsXml(path_, "Camera", 800, 600), InputError);
}

TEST_F(CameraXmlTest, AnAmbiguousCameraNeedsTheImageSize) {
  // Two calibrations of "Camera" have a model without distortion.
  try {
    LoadCameraIntrinsicsXml(path_, "Camera", 0, 0, ProjectionModel::kWithoutDistortion);
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(
        std::string(error.what()).find("2 cameras named 'Camera': choose one by its image size"),
        std::string::npos)
        << error.what();
  }
}

TEST_F(CameraXmlTest, InvalidValuesAreAnError) {
  try {
    LoadCameraIntrinsicsXml(path_, "Wrist");
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("px > 0"), std::string::npos) << error.what();
  }
}

TEST_F(CameraXmlTest, MissingOrMalformedFilesAreAnErrorNamingTheFile) {
  const std::string missing = (directory_ / "missing.xml").string();
  try {
    LoadCameraIntrinsicsXml(missing, "Camera");
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), missing + ": cannot open the camera XML file");
  }
  const std::string garbage = (directory_ / "garbage.xml").string();
  std::ofstream(garbage) << "this is not XML <<<";
  try {
    LoadCameraIntrinsicsXml(garbage, "Camera");
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()).rfind(garbage + ": ", 0), 0u) << error.what();
  }
  EXPECT_THROW(LoadCameraIntrinsicsXml(path_, ""), InputError);
}

TEST_F(CameraXmlTest, LoadingPrintsNothing) {
  std::ostringstream out;
  std::streambuf* previous = std::cout.rdbuf(out.rdbuf());
  LoadCameraIntrinsicsXml(path_, "Camera");
  EXPECT_THROW(LoadCameraIntrinsicsXml(path_, "Nobody"), InputError);
  std::cout.rdbuf(previous);
  EXPECT_EQ(out.str(), "");
}

TEST(CameraIntrinsicsTest, MakeWithoutDistortionValidates) {
  const CameraIntrinsics intrinsics = MakeIntrinsicsWithoutDistortion(600, 601, 320, 240);
  EXPECT_EQ(intrinsics.distortion.model, DistortionModel::kNone);
  EXPECT_EQ(intrinsics.image_width, 0u);
  EXPECT_THROW(MakeIntrinsicsWithoutDistortion(0, 601, 320, 240), InputError);
  EXPECT_THROW(MakeIntrinsicsWithoutDistortion(600, -1, 320, 240), InputError);
  EXPECT_THROW(MakeIntrinsicsWithoutDistortion(600, 601, std::nan(""), 240), InputError);
  EXPECT_THROW(MakeIntrinsicsWithoutDistortion(600, 601, 320, INFINITY), InputError);
}

CameraIntrinsics DistortedIntrinsics() {
  CameraIntrinsics intrinsics = MakeIntrinsicsWithoutDistortion(610, 611, 321, 241);
  intrinsics.distortion = VispDistortion(-0.18, 0.19);
  return intrinsics;
}

// Points in front of the camera whose images fall in a 640 x 480 image.
std::vector<Eigen::Vector3d> RandomPointsInView(int count) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> lateral(-0.45, 0.45), depth(0.3, 2.0);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < count; ++k) {
    const double z = depth(rng);
    points.push_back({lateral(rng) * z, 0.75 * lateral(rng) * z, z});
  }
  return points;
}

TEST(CameraIntrinsicsTest, ProjectionMatchesViSPsKudModel) {
  const CameraIntrinsics intrinsics = DistortedIntrinsics();
  vpCameraParameters camera;
  camera.initPersProjWithDistortion(intrinsics.px, intrinsics.py, intrinsics.u0, intrinsics.v0,
                                    intrinsics.distortion.coefficients[0],
                                    intrinsics.distortion.kdu);
  for (const Eigen::Vector3d& c_p : RandomPointsInView(50)) {
    double u = 0.0, v = 0.0;
    vpMeterPixelConversion::convertPoint(camera, c_p.x() / c_p.z(), c_p.y() / c_p.z(), u, v);
    EXPECT_TRUE(MatricesNear(ProjectToPixel(intrinsics, c_p), Eigen::Vector2d(u, v), 1e-9));
  }
}

TEST(CameraIntrinsicsTest, ProjectionMatchesOpenCVWithK1EqualToKud) {
  const CameraIntrinsics intrinsics = DistortedIntrinsics();
  const cv::Matx33d camera_matrix(intrinsics.px, 0, intrinsics.u0, 0, intrinsics.py, intrinsics.v0,
                                  0, 0, 1);
  const std::vector<double> distortion = {intrinsics.distortion.coefficients[0], 0, 0, 0, 0};
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector3d& c_p : RandomPointsInView(50))
    object.emplace_back(c_p.x(), c_p.y(), c_p.z());
  std::vector<cv::Point2d> projected;
  cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix, distortion,
                    projected);
  for (size_t k = 0; k < object.size(); ++k) {
    const Eigen::Vector3d c_p(object[k].x, object[k].y, object[k].z);
    EXPECT_TRUE(MatricesNear(ProjectToPixel(intrinsics, c_p),
                             Eigen::Vector2d(projected[k].x, projected[k].y), 1e-9));
  }
}

TEST(CameraIntrinsicsTest, PixelToNormalizedInvertsTheProjection) {
  for (const CameraIntrinsics& intrinsics :
       {DistortedIntrinsics(), MakeIntrinsicsWithoutDistortion(600, 601, 320, 240)}) {
    for (const Eigen::Vector3d& c_p : RandomPointsInView(200)) {
      const Eigen::Vector2d xy = PixelToNormalized(intrinsics, ProjectToPixel(intrinsics, c_p));
      EXPECT_TRUE(MatricesNear(xy, Eigen::Vector2d(c_p.x() / c_p.z(), c_p.y() / c_p.z()), 1e-12));
    }
  }
}

TEST(CameraIntrinsicsTest, PointsBehindTheCameraProjectToNaN) {
  const CameraIntrinsics intrinsics = DistortedIntrinsics();
  EXPECT_TRUE(ProjectToPixel(intrinsics, Eigen::Vector3d(0.1, 0.1, -1.0)).array().isNaN().all());
  EXPECT_TRUE(ProjectToPixel(intrinsics, Eigen::Vector3d(0.1, 0.1, 0.0)).array().isNaN().all());
}

TEST(CameraIntrinsicsTest, CheckImageSizeNamesTheImage) {
  CameraIntrinsics intrinsics = MakeIntrinsicsWithoutDistortion(600, 601, 320, 240);
  EXPECT_NO_THROW(CheckImageSize(intrinsics, 1920, 1080, "any.png"));  // size unknown
  intrinsics.image_width = 640;
  intrinsics.image_height = 480;
  EXPECT_NO_THROW(CheckImageSize(intrinsics, 640, 480, "right.png"));
  try {
    CheckImageSize(intrinsics, 480, 640, "turned.png");
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(),
                 "turned.png: image is 480x640 but the camera intrinsics are for 640x480");
  }
}

TEST_F(CameraXmlTest, ANumberWithTrailingTextIsRefusedNamingTheLine) {
  std::string xml = kCameraXml;
  xml.replace(xml.find("<px>600.5</px>"), 14, "<px>5abc</px>");
  std::ofstream(path_) << xml;
  try {
    LoadCameraIntrinsicsXml(path_, "Camera");
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), path_ + ":9: <px>: '5abc' is not a number");
  }
  xml.replace(xml.find("<px>5abc</px>"), 13, "<px>\n  600.5 </px>");
  std::ofstream(path_) << xml;
  EXPECT_EQ(LoadCameraIntrinsicsXml(path_, "Camera", 640, 480, ProjectionModel::kWithoutDistortion)
                .px,
            600.5);  // control: white space around the number is fine
}

TEST_F(CameraXmlTest, AWrongModelTypeIsNamedWithTheOneExpected) {
  std::ofstream(path_) << R"(<?xml version="1.0"?>
<root>
  <camera>
    <name>Camera</name>
    <model>
      <type>perspectiveProjWithDistorsion</type>
      <px>600</px> <py>600</py> <u0>320</u0> <v0>240</v0> <kud>0</kud> <kdu>0</kdu>
    </model>
  </camera>
</root>
)";
  try {
    LoadCameraIntrinsicsXml(path_, "Camera");
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what())
                  .find("camera 'Camera' has a model of type 'perspectiveProjWithDistorsion', "
                        "expected 'perspectiveProjWithDistortion' or "
                        "'perspectiveProjWithoutDistortion'"),
              std::string::npos)
        << error.what();
  }
}

TEST_F(CameraXmlTest, AFolderAndImplausibleFocalLengthsAreNamed) {
  try {
    LoadCameraIntrinsicsXml(directory_.string(), "Camera");
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("it is a folder"), std::string::npos) << error.what();
  }
  std::string xml = kCameraXml;
  xml.replace(xml.find("<px>610</px>"), 12, "<px>1e-10</px>");
  std::ofstream(path_) << xml;
  try {
    LoadCameraIntrinsicsXml(path_, "Camera", 640, 480);
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(":16: <px>: 1e-10 pixels is outside [1, 100000]"),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace eyeloop::vision
