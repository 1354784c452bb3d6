// The exports of a hand-eye result (io/handeye_export.h), each read back as its own tool reads
// it: static_transform_publisher's arguments, a URDF origin's xyz and rpy, easy_handeye's YAML
// (io/easy_handeye_yaml.h), the 4x4 matrix, and OpenCV's FileStorage for opencv-yaml; each
// gives back the transform, on random poses and on the awkward ones (a half turn, URDF's gimbal
// lock).
#include "io/handeye_export.h"

#include "core/input_error.h"
#include "io/easy_handeye_yaml.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"
#include "test_utilities/random_poses.h"
#include "test_utilities/test_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace eyeloop::io {
namespace {

using ::testing::HasSubstr;

Eigen::Isometry3d FromTranslationXyzw(const std::vector<double>& v) {
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.translation() << v[0], v[1], v[2];
  M.linear() = Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized().toRotationMatrix();
  return M;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  }
  return lines;
}

std::vector<double> Numbers(const std::string& text) {
  std::istringstream in(text);
  std::vector<double> numbers;
  for (double x; in >> x;) numbers.push_back(x);
  return numbers;
}

// static_transform_publisher's positional form: x y z qx qy qz qw parent child.
Eigen::Isometry3d ReadRosStaticTf(const std::string& text, std::string* parent,
                                  std::string* child) {
  const std::vector<std::string> lines = Lines(text);
  EXPECT_EQ(lines.size(), 1u);
  std::istringstream in(lines.at(0));
  std::vector<double> v(7);
  for (double& x : v) in >> x;
  in >> *parent >> *child;
  return FromTranslationXyzw(v);
}

Eigen::Isometry3d ReadUrdf(const std::string& text) {
  std::smatch match;
  EXPECT_TRUE(
      std::regex_search(text, match, std::regex("<origin xyz=\"([^\"]*)\" rpy=\"([^\"]*)\"/>")));
  const std::vector<double> xyz = Numbers(match[1]), rpy = Numbers(match[2]);
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.translation() << xyz[0], xyz[1], xyz[2];
  M.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return M;
}

Eigen::Isometry3d ReadMatrix(const std::string& text) {
  const std::vector<std::string> lines = Lines(text);
  EXPECT_EQ(lines.size(), 4u);
  Eigen::Matrix4d m;
  for (int i = 0; i < 4; ++i) {
    const std::vector<double> row = Numbers(lines.at(static_cast<size_t>(i)));
    for (int j = 0; j < 4; ++j) m(i, j) = row.at(static_cast<size_t>(j));
  }
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  Eigen::Isometry3d M;
  M.matrix() = m;
  return M;
}

Eigen::Isometry3d ReadOpenCvYaml(const std::string& text) {
  cv::FileStorage storage(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  EXPECT_TRUE(storage.isOpened());
  cv::Mat R, t;
  storage["R"] >> R;
  storage["t"] >> t;
  EXPECT_EQ(R.rows, 3);
  EXPECT_EQ(t.rows, 3);
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) M.linear()(i, j) = R.at<double>(i, j);
    M.translation()(i) = t.at<double>(i);
  }
  return M;
}

ExportFrames EyeInHandFrames() {
  ExportFrames frames;
  frames.parent = "tool0";
  frames.child = "camera_optical_frame";
  frames.target = "board";
  frames.what = "eMc";
  return frames;
}

class HandEyeExportTest : public ::testing::Test {
 protected:
  // Every format, read back, gives `M` (12 significant digits written).
  void ExpectEveryFormatGivesBack(const Eigen::Isometry3d& M) {
    const ExportFrames frames = EyeInHandFrames();
    std::string parent, child;
    EXPECT_TRUE(test::PosesNear(
        ReadRosStaticTf(ExportText(ExportFormat::kRosStaticTf, M, frames), &parent, &child), M,
        1e-10, 1e-10));
    EXPECT_EQ(parent, "tool0");
    EXPECT_EQ(child, "camera_optical_frame");
    EXPECT_TRUE(
        test::PosesNear(ReadUrdf(ExportText(ExportFormat::kUrdf, M, frames)), M, 1e-10, 1e-10));
    EXPECT_TRUE(
        test::PosesNear(ReadMatrix(ExportText(ExportFormat::kMatrix, M, frames)), M, 1e-10, 1e-10));
    EXPECT_TRUE(test::PosesNear(ReadOpenCvYaml(ExportText(ExportFormat::kOpenCvYaml, M, frames)), M,
                                1e-10, 1e-10));
    const std::string yaml = (folder_ / "calibration.yaml").string();
    std::ofstream(yaml) << ExportText(ExportFormat::kEasyHandeye, M, frames);
    const EasyHandeyeCalibration read = ReadEasyHandeyeYaml(yaml);
    EXPECT_TRUE(test::PosesNear(read.transform, M, 1e-10, 1e-10));
    EXPECT_EQ(read.eye_on_hand, true);
  }
  std::filesystem::path folder_ = test::FreshTestFolder("eyeloop_handeye_export");
};

TEST_F(HandEyeExportTest, EveryFormatGivesBackRandomTransforms) {
  std::mt19937 rng(1811);
  for (int k = 0; k < 50; ++k) {
    SCOPED_TRACE(k);
    ExpectEveryFormatGivesBack(test::RandomPose(rng, M_PI, 0.5));
  }
}

TEST_F(HandEyeExportTest, AHalfTurnAndURDFsGimbalLockGiveBackTheirTransforms) {
  const Eigen::Vector3d t(0.05, -0.02, 0.1);
  ExpectEveryFormatGivesBack(test::Pose(test::Rot(M_PI, {1, 1, 0}), t));
  ExpectEveryFormatGivesBack(test::Pose(test::Rot(M_PI / 2, {0, 1, 0}), t));  // pitch +90 deg
  ExpectEveryFormatGivesBack(test::Pose(test::Rot(-M_PI / 2, {0, 1, 0}) * test::Rot(0.7, {0, 0, 1}),
                                        t));  // pitch -90 deg and a yaw
}

TEST_F(HandEyeExportTest, EveryFileStatesItsQuaternionOrderAndUnits) {
  const Eigen::Isometry3d M = test::Pose(test::Rot(0.3, {1, 2, 3}), {0.05, -0.02, 0.1});
  for (ExportFormat format :
       {ExportFormat::kRosStaticTf, ExportFormat::kUrdf, ExportFormat::kEasyHandeye}) {
    const std::string text = ExportText(format, M, EyeInHandFrames());
    EXPECT_THAT(text, HasSubstr("x, y, z, w")) << ToString(format);
    EXPECT_THAT(text, HasSubstr(" m")) << ToString(format);
  }
  EXPECT_THAT(ExportText(ExportFormat::kUrdf, M, EyeInHandFrames()),
              HasSubstr("R = Rz(yaw) Ry(pitch) Rx(roll)"));
}

TEST(HandEyeExportSpecTest, FormatsAndFilesAreParsedAndUnknownOnesNamed) {
  EXPECT_EQ(ParseExportSpec("urdf").format, ExportFormat::kUrdf);
  EXPECT_EQ(ParseExportSpec("urdf").path, "");
  const ExportSpec spec = ParseExportSpec("easy-handeye=out/calib=1.yaml");
  EXPECT_EQ(spec.format, ExportFormat::kEasyHandeye);
  EXPECT_EQ(spec.path, "out/calib=1.yaml");
  EXPECT_THAT(test::InputErrorMessage([] { ParseExportSpec("tf"); }),
              HasSubstr("unknown format 'tf'; one of ros-static-tf, urdf, easy-handeye, matrix, "
                        "opencv-yaml"));
  EXPECT_THAT(test::InputErrorMessage([] { ParseExportSpec("matrix="); }),
              HasSubstr("needs a file name"));
}

TEST(HandEyeExportSpecTest, TheCameraMountTakesTheOpticalFrameToTheMount) {
  const Eigen::Isometry3d eMc = test::Pose(test::Rot(0.3, {1, 2, 3}), {0.05, -0.02, 0.1});
  const Eigen::Isometry3d mMc = test::Pose(test::Rot(1.2, {0, 1, 0}), {0.0, 0.015, 0.0});
  const Eigen::Isometry3d eMm = WithCameraMount(eMc, mMc);
  EXPECT_TRUE(test::PosesNear(eMm * mMc, eMc, 1e-12, 1e-12));
}

}  // namespace
}  // namespace eyeloop::io
