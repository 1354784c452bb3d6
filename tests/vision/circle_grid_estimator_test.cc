#include "vision/circle_grid_estimator.h"

#include "core/input_error.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"
#include "vision/synthetic_camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>

namespace eyeloop::vision {
namespace {

using test::kHeight;
using test::kWidth;
using test::PosesNear;
using test::TestIntrinsics;

CircleGridOptions Grid(int cols, int rows, double spacing) {
  CircleGridOptions options;
  options.cols = cols;
  options.rows = rows;
  options.spacing_m = spacing;
  return options;
}

// Dark discs of radius 0.3 spacing centred at (i, j) * spacing on a light board with a margin of
// one spacing (sim::PrintedCircleGrid).
test::PlaneTexture CircleGridTexture(const CircleGridOptions& grid) {
  return test::TextureOf(sim::PrintedCircleGrid(grid));
}

std::vector<Eigen::Vector3d> GridOutline(const CircleGridOptions& grid) {
  const double s = grid.spacing_m;
  return {{-s, -s, 0},
          {grid.cols * s, -s, 0},
          {grid.cols * s, grid.rows * s, 0},
          {-s, grid.rows * s, 0}};
}

// cMo with the grid centre near the optical axis at 0.45..0.55 m, its rows within `max_roll` of
// the image rows, tilted up to `max_tilt`; the board inside the image.
Eigen::Isometry3d RandomGridPose(std::mt19937& rng, const CameraIntrinsics& intrinsics,
                                 const CircleGridOptions& grid, double max_roll, double max_tilt) {
  std::uniform_real_distribution<double> depth(0.45, 0.55);
  std::uniform_real_distribution<double> offset(-0.02, 0.02);
  std::uniform_real_distribution<double> roll(-max_roll, max_roll);
  std::uniform_real_distribution<double> tilt(0.0, max_tilt);
  const Eigen::Vector3d o_centre((grid.cols - 1) * grid.spacing_m / 2.0,
                                 (grid.rows - 1) * grid.spacing_m / 2.0, 0.0);
  for (;;) {
    Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
    // Drawn one by one: the order of an expression's operands is unspecified.
    const double turn = roll(rng);
    const Eigen::Matrix3d lean = test::TiltAboutRandomInPlaneAxis(rng, tilt(rng));
    cMo.linear() = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * lean;
    cMo.translation() =
        Eigen::Vector3d{offset(rng), offset(rng), depth(rng)} - cMo.linear() * o_centre;
    if (test::AllInImage(intrinsics, kWidth, kHeight, cMo, GridOutline(grid), 3.0)) return cMo;
  }
}

// Square grids: the frame follows the grid while the roll stays within 45 degrees; rectangular
// ones within 90 degrees.
TEST(CircleGridEstimatorTest, RecoversSyntheticPosesWithinTheDocumentedRoll) {
  std::mt19937 rng(2024);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  struct Case {
    CircleGridOptions grid;
    double max_roll;
  };
  for (const Case& c :
       {Case{Grid(6, 6, 0.034), 40.0 * kDegree}, Case{Grid(7, 5, 0.03), 85.0 * kDegree}}) {
    for (int trial = 0; trial < 6; ++trial) {
      const Eigen::Isometry3d cMo =
          RandomGridPose(rng, intrinsics, c.grid, c.max_roll, 35.0 * kDegree);
      const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                                CircleGridTexture(c.grid), &rng, 2.0, 0.7, 2);
      const TargetObservation observation = EstimateCircleGridPose(image, intrinsics, c.grid);
      ASSERT_TRUE(observation.detected)
          << c.grid.cols << " trial " << trial << ": " << observation.reason;
      // The centroid's perspective bias is part of this: a millimetre and half a degree.
      EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.5 * kDegree, 1e-3))
          << c.grid.cols << "x" << c.grid.rows << " trial " << trial;
      EXPECT_LT(observation.reprojection_rms_px, 0.3) << c.grid.cols << " trial " << trial;
    }
  }
}

TEST(CircleGridEstimatorTest, NumbersTheGridFromItsTopLeftWhateverTheDetectorsOrder) {
  const CircleGridOptions grid = Grid(3, 3, 0.01);
  std::vector<Eigen::Vector2d> upright;  // row by row from the top left, rows along +u
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) upright.emplace_back(100.0 + 10 * i, 50.0 + 10 * j);
  }
  std::vector<Eigen::Vector2d> reversed(upright.rbegin(), upright.rend());
  std::vector<Eigen::Vector2d> mirrored;  // rows bottom to top: left-handed
  for (int j = 2; j >= 0; --j) {
    for (int i = 0; i < 3; ++i) mirrored.push_back(upright[static_cast<size_t>(j * 3 + i)]);
  }
  std::vector<Eigen::Vector2d> columns;  // column by column: a quarter turn
  for (int i = 0; i < 3; ++i) {
    for (int j = 2; j >= 0; --j) columns.push_back(upright[static_cast<size_t>(j * 3 + i)]);
  }
  for (const auto& order : {upright, reversed, mirrored, columns}) {
    EXPECT_EQ(CanonicalCircleGridOrder(grid, order), upright);
  }
  EXPECT_THROW(CanonicalCircleGridOrder(grid, std::vector<Eigen::Vector2d>(8)), InputError);
}

TEST(CircleGridEstimatorTest, RefusesBadOptionsAndReportsNoGrid) {
  const CameraIntrinsics intrinsics = TestIntrinsics();
  std::mt19937 rng(3);
  const GrayImage blank = test::RenderPlane(
      intrinsics, kWidth, kHeight, Eigen::Isometry3d::Identity(),
      [](double, double) { return test::kLight; }, &rng);
  EXPECT_THROW(EstimateCircleGridPose(blank, intrinsics, Grid(1, 6, 0.03)), InputError);
  EXPECT_THROW(EstimateCircleGridPose(blank, intrinsics, Grid(6, 6, 0.0)), InputError);
  EXPECT_THROW(EstimateCircleGridPose(blank, intrinsics, Grid(6, 6, std::nan(""))), InputError);
  const TargetObservation none = EstimateCircleGridPose(blank, intrinsics, Grid(6, 6, 0.03));
  EXPECT_FALSE(none.detected);
  EXPECT_NE(none.reason.find("6x6"), std::string::npos) << none.reason;
}

// ViSP's calibration grid (6 x 6 circles, 0.034 m apart) in four real photographs, from
// Debian's visp-images-data. They come without intrinsics: OpenCV's calibrateCamera on the
// centres found gives them (k1 only; 0.28 px RMS over the four images), and each pose must then
// fit its image as well, in the frame calibrateCamera's extrinsics use.
TEST(CircleGridEstimatorTest, FindsViSPsGridInItsFourPhotographs) {
  const std::string folder = std::string(EYELOOP_VISP_IMAGES_DIR) + "/calibration";
  if (!std::filesystem::exists(folder + "/grid36-01.pgm")) {
    GTEST_SKIP() << folder << "/grid36-01.pgm is absent (Debian's visp-images-data; "
                 << "scripts/install-packages installs it)";
  }
  const CircleGridOptions grid = Grid(6, 6, 0.034);
  const CameraIntrinsics any = MakeIntrinsicsWithoutDistortion(550, 550, 320, 240);
  std::vector<GrayImage> images;
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (int k = 1; k <= 4; ++k) {
    images.push_back(ReadGrayImage(folder + "/grid36-0" + std::to_string(k) + ".pgm"));
    const TargetObservation observation = EstimateCircleGridPose(images.back(), any, grid);
    ASSERT_TRUE(observation.detected) << k << ": " << observation.reason;
    object_points.emplace_back();
    image_points.emplace_back();
    for (size_t p = 0; p < observation.model_points_o.size(); ++p) {
      const Eigen::Vector3d& o_p = observation.model_points_o[p];
      object_points.back().emplace_back(float(o_p.x()), float(o_p.y()), 0.0f);
      image_points.back().emplace_back(float(observation.image_points_px[p].x()),
                                       float(observation.image_points_px[p].y()));
    }
  }
  cv::Mat camera_matrix;
  cv::Mat distortion;
  std::vector<cv::Mat> rvecs;
  std::vector<cv::Mat> tvecs;
  const double rms = cv::calibrateCamera(
      object_points, image_points, cv::Size(kWidth, kHeight), camera_matrix, distortion, rvecs,
      tvecs, cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3);
  EXPECT_LT(rms, 0.35);
  CameraIntrinsics calibrated = MakeIntrinsicsWithoutDistortion(
      camera_matrix.at<double>(0, 0), camera_matrix.at<double>(1, 1),
      camera_matrix.at<double>(0, 2), camera_matrix.at<double>(1, 2));
  calibrated.distortion = VispDistortion(distortion.at<double>(0), 0.0);
  for (size_t k = 0; k < images.size(); ++k) {
    const TargetObservation observation = EstimateCircleGridPose(images[k], calibrated, grid);
    ASSERT_TRUE(observation.detected) << k << ": " << observation.reason;
    EXPECT_LT(observation.reprojection_rms_px, 0.4) << k;
    cv::Matx33d cRo;
    cv::Rodrigues(rvecs[k], cRo);
    Eigen::Isometry3d opencv = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) opencv.matrix()(r, c) = cRo(r, c);
      opencv.matrix()(r, 3) = tvecs[k].at<double>(r);
    }
    EXPECT_TRUE(PosesNear(observation.cMo, opencv, 0.05 * kDegree, 2e-4)) << k;
    // The grid 0.2-0.35 m away, its printed face towards the camera.
    EXPECT_GT(observation.cMo.translation().z(), 0.2) << k;
    EXPECT_LT(observation.cMo.translation().z(), 0.35) << k;
    EXPECT_GT(observation.cMo.linear()(2, 2), 0.5) << k;  // z into the board, away from the camera
  }
}

}  // namespace
}  // namespace eyeloop::vision
