#include "vision/lens_distortion.h"

#include "core/input_error.h"
#include "core/random_draws.h"
#include "vision/camera_intrinsics.h"

#include <gtest/gtest.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace eyeloop::vision {
namespace {

LensDistortion RadialTangential(std::vector<double> coefficients) {
  LensDistortion lens;
  lens.model = DistortionModel::kRadialTangential;
  for (size_t k = 0; k < coefficients.size(); ++k) lens.coefficients[k] = coefficients[k];
  return lens;
}

LensDistortion Equidistant(double k1, double k2, double k3, double k4) {
  LensDistortion lens;
  lens.model = DistortionModel::kEquidistant;
  lens.coefficients = {k1, k2, k3, k4};
  return lens;
}

// A wide-angle lens with every term of OpenCV's model (a rational fit, tangential and
// thin-prism terms), and a strong barrel lens of the kind the issue names (k1 = -0.3).
LensDistortion FullOpenCvLens() {
  return RadialTangential(
      {-0.28, 0.09, 0.0012, -0.0008, -0.012, 0.05, 0.01, 0.002, 0.001, -0.0005, 0.0007, 0.0002});
}

// A fisheye lens as cv::fisheye::calibrate returns them.
LensDistortion FisheyeLens() { return Equidistant(-0.013, 0.021, -0.017, 0.004); }

CameraIntrinsics Camera(const LensDistortion& lens) {
  CameraIntrinsics camera;
  camera.px = 600.0;  // the image corners 0.67 from the axis: inside the k1 = -0.3 fold (0.70)
  camera.py = 601.0;
  camera.u0 = 322.0;
  camera.v0 = 238.0;
  camera.distortion = lens;
  camera.image_width = 640;
  camera.image_height = 480;
  return camera;
}

std::vector<cv::Point3d> RandomPoints(int count, double half_width, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> spread(-half_width, half_width);
  std::uniform_real_distribution<double> depth(0.5, 2.0);
  std::vector<cv::Point3d> points;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d xy = DrawVector2(spread, rng);
    const double z = depth(rng);
    points.emplace_back(xy.x() * z, xy.y() * z, z);
  }
  return points;
}

TEST(LensDistortionTest, ProjectionMatchesOpenCvRadialTangentialModel) {
  const CameraIntrinsics camera = Camera(FullOpenCvLens());
  const std::vector<cv::Point3d> points = RandomPoints(200, 0.8, 1);
  const cv::Matx33d k(camera.px, 0, camera.u0, 0, camera.py, camera.v0, 0, 0, 1);
  const std::vector<double> coefficients(camera.distortion.coefficients.begin(),
                                         camera.distortion.coefficients.end());
  std::vector<cv::Point2d> opencv;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, coefficients, opencv);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d uv = ProjectToPixel(camera, {points[i].x, points[i].y, points[i].z});
    EXPECT_NEAR(uv.x(), opencv[i].x, 1e-9);
    EXPECT_NEAR(uv.y(), opencv[i].y, 1e-9);
  }
}

TEST(LensDistortionTest, ProjectionMatchesOpenCvFisheyeModel) {
  const CameraIntrinsics camera = Camera(FisheyeLens());
  // Rays out to 70 degrees off the optical axis.
  const std::vector<cv::Point3d> points = RandomPoints(200, 2.0, 2);
  const cv::Matx33d k(camera.px, 0, camera.u0, 0, camera.py, camera.v0, 0, 0, 1);
  const cv::Vec4d coefficients(camera.distortion.coefficients[0], camera.distortion.coefficients[1],
                               camera.distortion.coefficients[2],
                               camera.distortion.coefficients[3]);
  std::vector<cv::Point2d> opencv;
  cv::fisheye::projectPoints(points, opencv, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k,
                             coefficients);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d uv = ProjectToPixel(camera, {points[i].x, points[i].y, points[i].z});
    EXPECT_NEAR(uv.x(), opencv[i].x, 1e-9);
    EXPECT_NEAR(uv.y(), opencv[i].y, 1e-9);
  }
}

TEST(LensDistortionTest, VispModelMatchesVispsProjection) {
  const CameraIntrinsics camera = Camera(VispDistortion(-0.21, 0.23));
  const vpCameraParameters visp(camera.px, camera.py, camera.u0, camera.v0, -0.21, 0.23);
  for (const double x : {-0.6, -0.1, 0.0, 0.35, 0.7}) {
    for (const double y : {-0.5, 0.0, 0.2, 0.45}) {
      double u = 0.0, v = 0.0;
      vpMeterPixelConversion::convertPoint(visp, x, y, u, v);
      const Eigen::Vector2d uv = ProjectToPixel(camera, {x, y, 1.0});
      EXPECT_NEAR(uv.x(), u, 1e-9);
      EXPECT_NEAR(uv.y(), v, 1e-9);
    }
  }
}

TEST(LensDistortionTest, JacobianMatchesFiniteDifferences) {
  for (const LensDistortion& lens :
       {FullOpenCvLens(), FisheyeLens(), VispDistortion(-0.3, 0.0), LensDistortion{}}) {
    for (const Eigen::Vector2d& xy :
         {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.31, -0.22), Eigen::Vector2d(-0.7, 0.5)}) {
      const Eigen::Matrix2d jacobian = DistortJacobian(lens, xy);
      constexpr double kStep = 1e-6;
      for (int column = 0; column < 2; ++column) {
        Eigen::Vector2d step = Eigen::Vector2d::Zero();
        step(column) = kStep;
        const Eigen::Vector2d numeric =
            (Distort(lens, xy + step) - Distort(lens, xy - step)) / (2.0 * kStep);
        EXPECT_NEAR(jacobian(0, column), numeric.x(), 1e-8) << DistortionModelName(lens.model);
        EXPECT_NEAR(jacobian(1, column), numeric.y(), 1e-8) << DistortionModelName(lens.model);
      }
    }
  }
}

// The inverse is exact over every pixel of the image: undistort then distort returns the
// pixel, and distort then undistort the ray, for strongly distorted lenses of each model.
TEST(LensDistortionTest, UndistortIsTheExactInverseOverTheImage) {
  for (const LensDistortion& lens :
       {FullOpenCvLens(), FisheyeLens(), VispDistortion(-0.3, 0.0), RadialTangential({-0.3}),
        RadialTangential({0.25, 0.1, 0.0, 0.0, 0.02})}) {
    const CameraIntrinsics camera = Camera(lens);
    double worst_pixel = 0.0, worst_ray = 0.0;
    for (int u = 0; u < 640; u += 8) {
      for (int v = 0; v < 480; v += 8) {
        const Eigen::Vector2d pixel(u, v);
        const Eigen::Vector2d xy = PixelToNormalized(camera, pixel);
        ASSERT_TRUE(xy.allFinite()) << DistortionModelName(lens.model) << " at " << u << "," << v;
        const Eigen::Vector2d back = ProjectToPixel(camera, {xy.x(), xy.y(), 1.0});
        worst_pixel = std::max(worst_pixel, (back - pixel).norm());
        const Eigen::Vector2d distorted = Distort(lens, xy);
        worst_ray = std::max(worst_ray, (Undistort(lens, distorted) - xy).norm());
      }
    }
    EXPECT_LT(worst_pixel, 1e-9) << DistortionDescription(lens);
    EXPECT_LT(worst_ray, 1e-12) << DistortionDescription(lens);
  }
}

// k1 = -0.3 folds over at r = 1 / sqrt(0.9): no ray reaches a distorted radius beyond
// 0.7027, and a point past the fold has a nearer ray with the same image. Neither is answered.
TEST(LensDistortionTest, NoAnswerWhereTheModelFoldsOver) {
  const LensDistortion lens = RadialTangential({-0.3});
  const double fold = 1.0 / std::sqrt(0.9);
  const double largest = fold * (1.0 - 0.3 * fold * fold);
  EXPECT_TRUE(Undistort(lens, {0.99 * largest, 0.0}).allFinite());
  EXPECT_FALSE(Undistort(lens, {1.01 * largest, 0.0}).allFinite());
  EXPECT_FALSE(Undistort(lens, {0.0, -2.0}).allFinite());
  // Control: the answer on the inner branch is the ray inside the fold.
  const Eigen::Vector2d ray = Undistort(lens, {0.6, 0.0});
  EXPECT_LT(ray.norm(), fold);
  EXPECT_NEAR(Distort(lens, ray).x(), 0.6, 1e-13);
  // A fisheye ray never reaches 90 degrees.
  EXPECT_FALSE(Undistort(Equidistant(0.001, 0.0, 0.0, 0.0), {1.6, 0.0}).allFinite());
  EXPECT_FALSE(Undistort(lens, {NAN, 0.0}).allFinite());
}

TEST(LensDistortionTest, ValidationRefusesALensThatFoldsInsideTheImage) {
  CameraIntrinsics camera = Camera(RadialTangential({-0.3}));
  camera.px = camera.py = 200.0;  // the image corners lie past the fold
  EXPECT_THROW(ValidateIntrinsics(camera, "lens"), InputError);
  camera.px = camera.py = 600.0;  // control
  EXPECT_NO_THROW(ValidateIntrinsics(camera, "lens"));
}

TEST(LensDistortionTest, DescriptionNamesTheTermsThatAreNotZero) {
  EXPECT_EQ(DistortionDescription(LensDistortion{}), "no distortion");
  EXPECT_EQ(DistortionDescription(RadialTangential({0.0})), "no distortion");
  EXPECT_EQ(DistortionDescription(RadialTangential({-0.3, 0.0, 0.001})),
            "radial-tangential distortion k1 -0.3, p1 0.001");
  EXPECT_EQ(DistortionDescription(VispDistortion(-0.1, 0.1)), "visp-kud distortion kud -0.1");
  EXPECT_EQ(DistortionDescription(Equidistant(0.0, 0.02, 0.0, 0.0)),
            "equidistant distortion k2 0.02");
}

}  // namespace
}  // namespace eyeloop::vision
