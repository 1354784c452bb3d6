#include "servo/interaction_matrix.h"

#include "core/input_error.h"
#include "core/rotation.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/visual_features/vpFeatureBuilder.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/visual_features/vpFeatureThetaU.h>
#include <visp3/visual_features/vpFeatureTranslation.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace eyeloop::servo {
namespace {

using test::kEpsilon;
using test::MatricesNear;

Eigen::MatrixXd FromVisp(const vpMatrix& m) {
  Eigen::MatrixXd out(m.getRows(), m.getCols());
  for (unsigned i = 0; i < m.getRows(); ++i) {
    for (unsigned j = 0; j < m.getCols(); ++j) out(i, j) = m[i][j];
  }
  return out;
}

Eigen::VectorXd FromVisp(const vpColVector& v) {
  Eigen::VectorXd out(v.getRows());
  for (unsigned i = 0; i < v.getRows(); ++i) out(i) = v[i];
  return out;
}

vpHomogeneousMatrix ToVisp(const Eigen::Isometry3d& aMb) {
  vpHomogeneousMatrix out;
  for (unsigned i = 0; i < 4; ++i) {
    for (unsigned j = 0; j < 4; ++j) out[i][j] = aMb.matrix()(i, j);
  }
  return out;
}

PixelIntrinsics Intrinsics(double alpha_u, double alpha_v, double theta) {
  PixelIntrinsics intrinsics;
  intrinsics.alpha_u = alpha_u;
  intrinsics.alpha_v = alpha_v;
  intrinsics.u0 = 318.5;
  intrinsics.v0 = 241.25;
  intrinsics.theta = theta;
  return intrinsics;
}

// A rectangular camera and a strongly skewed one (theta = 70 degrees).
std::vector<PixelIntrinsics> TestCameras() {
  return {Intrinsics(812.0, 798.0, M_PI / 2), Intrinsics(640.0, 720.0, 70.0 * M_PI / 180.0)};
}

// Points in front of the camera, spread over the image, at several depths.
std::vector<Eigen::Vector3d> TestPoints() {
  return {{0.0, 0.0, 0.5},  {0.12, -0.08, 0.6}, {-0.2, 0.15, 1.1},
          {0.3, 0.25, 0.9}, {-0.05, -0.3, 1.4}, {0.01, 0.02, 0.25}};
}

// The pose of the camera after moving for time h with the twist (v, w) expressed in frame c, to
// first order in h (enough for central differences): cMc' = (exp([w h]x), v h).
Eigen::Isometry3d CameraDisplacement(const Vector6d& c_twist, double h) {
  return test::Pose(eyeloop::RotationExp(h * c_twist.tail<3>()), h * c_twist.head<3>());
}

TEST(InteractionMatrixTest, UnskewedProjectionIsTheCameraIntrinsicsProjection) {
  const vision::CameraIntrinsics camera =
      vision::MakeIntrinsicsWithoutDistortion(812.0, 798.0, 318.5, 241.25);
  const PixelIntrinsics intrinsics = FromCameraIntrinsics(camera);
  EXPECT_EQ(intrinsics.alpha_u, 812.0);
  EXPECT_EQ(intrinsics.alpha_v, 798.0);
  EXPECT_EQ(intrinsics.u0, 318.5);
  EXPECT_EQ(intrinsics.v0, 241.25);
  EXPECT_EQ(intrinsics.theta, M_PI / 2);
  for (const Eigen::Vector3d& c_p : TestPoints()) {
    EXPECT_TRUE(
        MatricesNear(ProjectPoint(intrinsics, c_p), vision::ProjectToPixel(camera, c_p), 1e-12));
  }
}

// theta is the angle between the pixel axes: the ray of pixel (u, v) is (u - u0) / alpha_u steps
// along the u axis (1, 0) plus (v - v0) / alpha_v steps along the v axis (cos theta, sin theta).
TEST(InteractionMatrixTest, SkewedProjectionHasPixelAxesAtAngleTheta) {
  const PixelIntrinsics intrinsics = TestCameras()[1];
  const Eigen::Vector2d u_axis(1.0, 0.0);
  const Eigen::Vector2d v_axis(std::cos(intrinsics.theta), std::sin(intrinsics.theta));
  for (const Eigen::Vector3d& c_p : TestPoints()) {
    const Eigen::Vector2d uv = ProjectPoint(intrinsics, c_p);
    const Eigen::Vector2d xy = ((uv.x() - intrinsics.u0) / intrinsics.alpha_u) * u_axis +
                               ((uv.y() - intrinsics.v0) / intrinsics.alpha_v) * v_axis;
    EXPECT_TRUE(MatricesNear(xy, c_p.head<2>() / c_p.z(), 1e-14));
  }
}

TEST(InteractionMatrixTest, PixelFromNormalizedJacobianMatchesFiniteDifferences) {
  for (const PixelIntrinsics& intrinsics : TestCameras()) {
    const Eigen::Matrix2d analytic = PixelFromNormalizedJacobian(intrinsics);
    Eigen::Matrix2d numeric;
    constexpr double h = 1e-4;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector3d plus(0.1, -0.2, 1.0), minus(0.1, -0.2, 1.0);
      plus(j) += h;
      minus(j) -= h;
      numeric.col(j) =
          (ProjectPoint(intrinsics, plus) - ProjectPoint(intrinsics, minus)) / (2.0 * h);
    }
    EXPECT_TRUE(MatricesNear(analytic, numeric, 1e-7)) << "theta " << intrinsics.theta;
  }
}

TEST(InteractionMatrixTest, NormalizedPointInteractionMatchesVispFeaturePoint) {
  for (const Eigen::Vector3d& c_p : TestPoints()) {
    const double x = c_p.x() / c_p.z(), y = c_p.y() / c_p.z();
    vpFeaturePoint point;
    point.set_xyZ(x, y, c_p.z());
    EXPECT_TRUE(MatricesNear(NormalizedPointInteraction(x, y, c_p.z()),
                             FromVisp(point.interaction()), 4 * kEpsilon / c_p.z()));
  }
}

// ViSP's pixel feature is built by vpFeatureBuilder from a pixel and the camera; its interaction
// matrix is for normalized coordinates, so the pixel one is diag(px, py) times it.
TEST(InteractionMatrixTest, PointsInteractionMatchesVispFeatureBuilderForEachFocalLength) {
  for (const auto& [px, py] : {std::pair{800.0, 800.0}, std::pair{812.0, 798.0}}) {
    const PixelIntrinsics intrinsics = Intrinsics(px, py, M_PI / 2);
    const vpCameraParameters camera(px, py, intrinsics.u0, intrinsics.v0);
    const std::vector<Eigen::Vector3d> points = TestPoints();
    const Eigen::MatrixXd L = PointsInteraction(intrinsics, points);
    ASSERT_EQ(L.rows(), 2 * static_cast<Eigen::Index>(points.size()));
    ASSERT_EQ(L.cols(), 6);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d uv = ProjectPoint(intrinsics, points[i]);
      vpFeaturePoint point;
      vpFeatureBuilder::create(point, camera, vpImagePoint(uv.y(), uv.x()));  // (row, column)
      point.set_Z(points[i].z());
      const Eigen::MatrixXd expected =
          Eigen::Vector2d(px, py).asDiagonal() * FromVisp(point.interaction());
      EXPECT_TRUE(MatricesNear(L.middleRows(2 * i, 2), expected, 1e-9)) << "point " << i;
    }
  }
}

// Column j of L is d(u, v)/dt under the camera twist e_j (frame c), the target being fixed:
// c'_p = inv(cMc') * c_p. Skewed cameras have no ViSP counterpart; this check covers them.
TEST(InteractionMatrixTest, PointsInteractionMatchesFiniteDifferencesOfTheProjection) {
  for (const PixelIntrinsics& intrinsics : TestCameras()) {
    const std::vector<Eigen::Vector3d> points = TestPoints();
    const Eigen::MatrixXd L = PointsInteraction(intrinsics, points);
    constexpr double h = 1e-5;
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Matrix<double, 2, 6> numeric;
      for (int j = 0; j < 6; ++j) {
        const Vector6d twist = Vector6d::Unit(j);
        const Eigen::Vector3d plus = CameraDisplacement(twist, h).inverse() * points[i];
        const Eigen::Vector3d minus = CameraDisplacement(twist, -h).inverse() * points[i];
        numeric.col(j) =
            (ProjectPoint(intrinsics, plus) - ProjectPoint(intrinsics, minus)) / (2.0 * h);
      }
      EXPECT_TRUE(MatricesNear(L.middleRows(2 * i, 2), numeric, 1e-4))
          << "point " << i << ", theta " << intrinsics.theta;
    }
  }
}

TEST(InteractionMatrixTest, ProjectPointsStacksProjectPoint) {
  const PixelIntrinsics intrinsics = TestCameras()[1];
  const std::vector<Eigen::Vector3d> points = TestPoints();
  const std::vector<Eigen::Vector2d> pixels = ProjectPoints(intrinsics, points);
  ASSERT_EQ(pixels.size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_TRUE(MatricesNear(pixels[i], ProjectPoint(intrinsics, points[i]), 0.0));
  }
}

TEST(InteractionMatrixTest, PointsErrorStacksPixelDifferences) {
  const std::vector<Eigen::Vector2d> current = {{10.0, 20.0}, {30.5, 40.25}};
  const std::vector<Eigen::Vector2d> desired = {{11.0, 18.0}, {30.0, 41.0}};
  Eigen::VectorXd expected(4);
  expected << -1.0, 2.0, 0.5, -0.75;
  EXPECT_TRUE(MatricesNear(PointsError(current, desired), expected, 0.0));
  EXPECT_THROW(PointsError(current, {desired[0]}), InputError);
  EXPECT_THROW(PointsError({{std::nan(""), 0.0}}, {{0.0, 0.0}}), InputError);
}

TEST(InteractionMatrixTest, PointsBehindTheCameraAreRefused) {
  const PixelIntrinsics intrinsics = TestCameras()[0];
  EXPECT_THROW(PointsInteraction(intrinsics, {{0.0, 0.0, 1.0}, {0.1, 0.1, 0.0}}), InputError);
  EXPECT_THROW(PointsInteraction(intrinsics, {{0.0, 0.0, -1.0}}), InputError);
  EXPECT_THROW(PointsInteraction(intrinsics, {{std::nan(""), 0.0, 1.0}}), InputError);
  EXPECT_THROW(ProjectPoint(intrinsics, {0.1, 0.1, -0.5}), InputError);
  EXPECT_THROW(NormalizedPointInteraction(0.1, 0.1, 0.0), InputError);
  EXPECT_THROW(NormalizedPointInteraction(0.1, std::nan(""), 1.0), InputError);
  EXPECT_EQ(PointsInteraction(intrinsics, {}).rows(), 0);
}

TEST(InteractionMatrixTest, InvalidIntrinsicsAreRefused) {
  const Eigen::Vector3d c_p(0.1, 0.1, 1.0);
  PixelIntrinsics intrinsics = TestCameras()[0];
  EXPECT_NO_THROW(ProjectPoint(intrinsics, c_p));
  for (const double theta : {0.0, M_PI, -0.5, 4.0, std::nan("")}) {
    intrinsics.theta = theta;
    EXPECT_THROW(ProjectPoint(intrinsics, c_p), InputError) << "theta " << theta;
  }
  intrinsics = TestCameras()[0];
  intrinsics.alpha_u = 0.0;
  EXPECT_THROW(PixelFromNormalizedJacobian(intrinsics), InputError);
  intrinsics = TestCameras()[0];
  intrinsics.alpha_v = -800.0;
  EXPECT_THROW(PointsInteraction(intrinsics, {c_p}), InputError);
  intrinsics = TestCameras()[0];
  intrinsics.u0 = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ValidatePixelIntrinsics(intrinsics, "test"), InputError);
  vision::CameraIntrinsics camera;  // px = py = 0
  EXPECT_THROW(FromCameraIntrinsics(camera), InputError);
}

// Current and desired poses of the target in the camera, rotations up to 2.5 rad apart.
std::vector<std::pair<Eigen::Isometry3d, Eigen::Isometry3d>> TestPosePairs() {
  std::mt19937 rng(20240611);
  std::vector<std::pair<Eigen::Isometry3d, Eigen::Isometry3d>> pairs;
  const Eigen::Isometry3d ahead = test::Pose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 0.6});
  for (int i = 0; i < 8; ++i) {
    pairs.push_back(
        {test::RandomPose(rng, 2.5, 0.3) * ahead, test::RandomPose(rng, 0.2, 0.1) * ahead});
  }
  return pairs;
}

TEST(InteractionMatrixTest, PoseErrorMatchesVispTranslationAndThetaUFeatures) {
  for (const auto& [cMo, cdMo] : TestPosePairs()) {
    vpFeatureTranslation translation(vpFeatureTranslation::cMo);
    vpFeatureTranslation desired_translation(vpFeatureTranslation::cMo);
    translation.buildFrom(ToVisp(cMo));
    desired_translation.buildFrom(ToVisp(cdMo));
    vpFeatureThetaU thetau(vpFeatureThetaU::cdRc);
    thetau.buildFrom(ToVisp(cdMo * cMo.inverse()));  // cdMc
    Vector6d expected;
    expected << FromVisp(translation.error(desired_translation)), FromVisp(thetau.get_s());
    EXPECT_TRUE(MatricesNear(PoseError(cMo, cdMo), expected, 1e-12));
  }
  const Eigen::Isometry3d cdMo = TestPosePairs()[0].second;
  EXPECT_TRUE(MatricesNear(PoseError(cdMo, cdMo), Vector6d::Zero(), 4 * kEpsilon));
}

TEST(InteractionMatrixTest, PoseInteractionMatchesVispTranslationAndThetaUFeatures) {
  for (const auto& [cMo, cdMo] : TestPosePairs()) {
    vpFeatureTranslation translation(vpFeatureTranslation::cMo);
    translation.buildFrom(ToVisp(cMo));
    vpFeatureThetaU thetau(vpFeatureThetaU::cdRc);
    thetau.buildFrom(ToVisp(cdMo * cMo.inverse()));
    Matrix6d expected;
    expected << FromVisp(translation.interaction()), FromVisp(thetau.interaction());
    EXPECT_TRUE(MatricesNear(PoseInteraction(cMo, cdMo), expected, 1e-12));
  }
}

// Column j of L is d e / dt under the camera twist e_j (frame c): c'Mo = inv(cMc') * cMo.
TEST(InteractionMatrixTest, PoseInteractionMatchesFiniteDifferencesOfPoseError) {
  for (const auto& [cMo, cdMo] : TestPosePairs()) {
    const PoseFeatures features = ComputePoseFeatures(cMo, cdMo);
    EXPECT_TRUE(MatricesNear(features.error, PoseError(cMo, cdMo), 0.0));
    EXPECT_TRUE(MatricesNear(features.interaction, PoseInteraction(cMo, cdMo), 0.0));
    constexpr double h = 1e-6;
    Matrix6d numeric;
    for (int j = 0; j < 6; ++j) {
      const Vector6d twist = Vector6d::Unit(j);
      numeric.col(j) = (PoseError(CameraDisplacement(twist, h).inverse() * cMo, cdMo) -
                        PoseError(CameraDisplacement(twist, -h).inverse() * cMo, cdMo)) /
                       (2.0 * h);
    }
    EXPECT_TRUE(MatricesNear(features.interaction, numeric, 1e-8));
  }
}

// The series used below 1e-3 rad and the closed form above it join without a step (across the
// join the matrix changes by its first-order term [delta]x / 2 only), and both agree with ViSP.
TEST(InteractionMatrixTest, ThetaUInteractionIsAccurateNearZeroRotation) {
  EXPECT_TRUE(
      MatricesNear(ThetaUInteraction(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity(), 0.0));
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const Eigen::Vector3d below = (1e-3 - 1e-12) * axis, above = (1e-3 + 1e-12) * axis;
  EXPECT_TRUE(MatricesNear(ThetaUInteraction(above) - ThetaUInteraction(below),
                           0.5 * eyeloop::Skew(above - below), 4 * kEpsilon));
  for (const double angle : {1e-8, 1e-5, 1e-3, 1e-2, 1.0, 3.0}) {
    const Eigen::Isometry3d cdMc = test::Pose(eyeloop::RotationExp(angle * axis), {0.0, 0.0, 0.0});
    vpFeatureThetaU thetau(vpFeatureThetaU::cdRc);
    thetau.buildFrom(ToVisp(cdMc));
    EXPECT_TRUE(MatricesNear(ThetaUInteraction(angle * axis),
                             FromVisp(thetau.interaction()).rightCols<3>(), 1e-12))
        << "angle " << angle;
  }
}

}  // namespace
}  // namespace eyeloop::servo
