// EstimateAprilTagPose on images eyeloop's simulator did not make: Debian's visp-images-data
// (installed by scripts/install-packages). Skipped, saying why, when the package is absent.
//
// - AprilTag/benchmark: five 36h11 tags rendered at 640x480 (px = py = 700, principal point at
//   the image centre) and at 1920x1080 (px = py = 2100), with the corners (640x480) and each
//   tag's cMo. The rendered corners and poses disagree with each other by 0.7-1.0 px RMS at
//   640x480 (projecting the stated cMo does not land on the stated corners), so the corners are
//   the sharp reference and the poses a looser one.
// - AprilTag/AprilTag.pgm: a real photograph of twelve tags printed on one sheet, seen at a
//   grazing angle (the intrinsics and tag size of ViSP's own test). Its reference poses are
//   ViSP's output, not a truth; what is true is that the tags lie on one plane.
// Figures measured on these images: docs/benchmarks/real_images.md.
#include "vision/apriltag_estimator.h"

#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace eyeloop::vision {
namespace {

const std::string kImages = EYELOOP_VISP_IMAGES_DIR;
const std::string kBenchmark = kImages + "/AprilTag/benchmark";

double Degrees(double radians) { return radians * 180.0 / M_PI; }

double RotationAngle(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// The benchmark's tags 0-2 have a 0.25 m outline and tags 3-4 a 0.125 m one; a 36h11 tag's black
// border (eyeloop's and ViSP's tag size) is 8/10 of its outline.
double BenchmarkTagSize(int id) { return (id < 3 ? 0.25 : 0.125) * 8.0 / 10.0; }

Eigen::Isometry3d ReadBenchmarkPose(int id) {
  std::ifstream file(kBenchmark + "/640x480/cMo_" + std::to_string(id) + ".txt");
  Eigen::Matrix4d matrix;
  for (int i = 0; i < 16; ++i) file >> matrix(i / 4, i % 4);
  EXPECT_TRUE(file) << "cMo_" << id << ".txt";
  return Eigen::Isometry3d(matrix);
}

// corners_tag36_11.txt: per tag, its id and four corners (u v) in AprilTag's order (that of
// TargetObservation::image_points_px), with the centre of the top-left pixel at (0.5, 0.5):
// moved to eyeloop's convention, where it is at (0, 0).
std::map<int, std::vector<Eigen::Vector2d>> ReadBenchmarkCorners() {
  std::ifstream file(kBenchmark + "/640x480/corners_tag36_11.txt");
  std::map<int, std::vector<Eigen::Vector2d>> corners;
  int id = 0;
  while (file >> id) {
    std::vector<Eigen::Vector2d> points(4);
    for (Eigen::Vector2d& point : points) {
      file >> point.x() >> point.y();
      point -= Eigen::Vector2d(0.5, 0.5);
    }
    corners[id] = points;
  }
  return corners;
}

TargetObservation EstimateTag(const GrayImage& image, const CameraIntrinsics& intrinsics, int id,
                              double tag_size_m) {
  AprilTagOptions options;
  options.tag_size_m = tag_size_m;
  options.tag_id = id;
  return EstimateAprilTagPose(image, intrinsics, options);
}

double RmsDistance(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

class AprilTagBenchmarkTest : public testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::is_directory(kBenchmark)) {
      GTEST_SKIP() << kBenchmark << " is absent (Debian's visp-images-data; "
                   << "scripts/install-packages installs it)";
    }
  }
};

TEST_F(AprilTagBenchmarkTest, CornersAndPosesFitTheRenderedCorners) {
  const GrayImage image = ReadGrayImage(kBenchmark + "/640x480/tag36_11_640x480.png");
  const CameraIntrinsics intrinsics = MakeIntrinsicsWithoutDistortion(700, 700, 320, 240);
  const std::map<int, std::vector<Eigen::Vector2d>> truth = ReadBenchmarkCorners();
  ASSERT_EQ(truth.size(), 5u);
  for (const auto& [id, corners] : truth) {
    const TargetObservation observation = EstimateTag(image, intrinsics, id, BenchmarkTagSize(id));
    ASSERT_TRUE(observation.detected) << id << ": " << observation.reason;
    // Measured 0.045-0.081 px (ViSP's own corners: 0.046-0.116 px).
    EXPECT_LT(RmsDistance(observation.image_points_px, corners), 0.15) << id;
    // The pose projects the model onto the rendered corners: measured 0.045-0.087 px.
    std::vector<Eigen::Vector2d> projected;
    for (const Eigen::Vector3d& o_p : observation.model_points_o) {
      projected.push_back(ProjectToPixel(intrinsics, observation.cMo * o_p));
    }
    EXPECT_LT(RmsDistance(projected, corners), 0.15) << id;
  }
}

TEST_F(AprilTagBenchmarkTest, PosesNearTheRenderedPosesAtBothResolutions) {
  struct Resolution {
    std::string image;
    CameraIntrinsics intrinsics;
    double max_translation_fraction;  // of the tag's distance
    double max_rotation_deg;
  };
  // Measured at 640x480: 0.12-0.89 % of the distance and 0.05-0.41 deg (ViSP's detector:
  // 0.07-0.65 %, 0.11-0.30 deg), within the renderer's own disagreement of corners and poses;
  // at 1920x1080: 0.08-0.22 % and 0.02-0.13 deg (ViSP: 0.01-0.23 %, 0.01-0.13 deg).
  const std::vector<Resolution> resolutions = {
      {"640x480/tag36_11_640x480.png", MakeIntrinsicsWithoutDistortion(700, 700, 320, 240), 0.012,
       0.6},
      {"1920x1080/tag36_11_1920x1080.png", MakeIntrinsicsWithoutDistortion(2100, 2100, 960, 540),
       0.004, 0.25},
  };
  for (const Resolution& resolution : resolutions) {
    const GrayImage image = ReadGrayImage(kBenchmark + "/" + resolution.image);
    for (int id = 0; id < 5; ++id) {
      const Eigen::Isometry3d truth = ReadBenchmarkPose(id);
      const TargetObservation observation =
          EstimateTag(image, resolution.intrinsics, id, BenchmarkTagSize(id));
      ASSERT_TRUE(observation.detected)
          << resolution.image << " " << id << ": " << observation.reason;
      const double distance = truth.translation().norm();
      EXPECT_LT((observation.cMo.translation() - truth.translation()).norm(),
                resolution.max_translation_fraction * distance)
          << resolution.image << " " << id;
      EXPECT_LT(Degrees(RotationAngle(observation.cMo, truth)), resolution.max_rotation_deg)
          << resolution.image << " " << id;
    }
  }
}

TEST(AprilTagPhotographTest, TwelveTagsOnOneSheetComeOutCoplanar) {
  const std::string folder = kImages + "/AprilTag";
  if (!std::filesystem::exists(folder + "/AprilTag.pgm")) {
    GTEST_SKIP() << folder << "/AprilTag.pgm is absent (Debian's visp-images-data; "
                 << "scripts/install-packages installs it)";
  }
  const GrayImage image = ReadGrayImage(folder + "/AprilTag.pgm");
  const CameraIntrinsics intrinsics =
      MakeIntrinsicsWithoutDistortion(615.1674805, 615.1675415, 312.1889954, 243.4373779);
  std::vector<Eigen::Isometry3d> poses;
  for (int id = 8; id <= 19; ++id) {
    const TargetObservation observation = EstimateTag(image, intrinsics, id, 0.053);
    ASSERT_TRUE(observation.detected) << id << ": " << observation.reason;
    poses.push_back(observation.cMo);
  }
  // Each tag's z axis is the sheet's normal: within a degree and a half of their mean (measured
  // at most 1.04 deg; ViSP's own poses 1.04 deg). A mirrored pose, the ambiguity of a planar
  // square at this grazing angle, would be tens of degrees off.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (const Eigen::Isometry3d& cMo : poses) normal += cMo.linear().col(2);
  normal.normalize();
  for (size_t i = 0; i < poses.size(); ++i) {
    const double cosine = std::min(1.0, poses[i].linear().col(2).dot(normal));
    EXPECT_LT(Degrees(std::acos(cosine)), 1.5) << "tag " << 8 + i;
  }
  // The tags' centres on one plane: within 3.5 mm of the plane fitted to them (measured at most
  // 2.3 mm, 1.3 mm RMS; ViSP's own poses 2.5 mm, 1.3 mm RMS), and that plane's normal within
  // 3 degrees of the tags' (measured 1.9 deg: the photograph's uncalibrated lens distortion).
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Isometry3d& cMo : poses) centroid += cMo.translation();
  centroid /= static_cast<double>(poses.size());
  Eigen::MatrixXd offsets(poses.size(), 3);
  for (size_t i = 0; i < poses.size(); ++i) {
    offsets.row(static_cast<Eigen::Index>(i)) = (poses[i].translation() - centroid).transpose();
  }
  const Eigen::Vector3d plane_normal =
      Eigen::JacobiSVD<Eigen::MatrixXd>(offsets, Eigen::ComputeThinV).matrixV().col(2);
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_LT(std::abs((poses[i].translation() - centroid).dot(plane_normal)), 0.0035)
        << "tag " << 8 + i;
  }
  EXPECT_LT(Degrees(std::acos(std::abs(plane_normal.dot(normal)))), 3.0);
}

}  // namespace
}  // namespace eyeloop::vision
