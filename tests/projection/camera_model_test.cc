#include "projection/camera_model.h"

#include "projection/projection_test_scene.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace eyeloop::projection {
namespace {

using eyeloop::test::MatricesNear;
using test::SkewedIntrinsics;

constexpr ProjectionModel kModels[] = {
    ProjectionModel::kPerspective, ProjectionModel::kParaPerspective,
    ProjectionModel::kOrthoPerspective, ProjectionModel::kOrthographic};

// The image of a camera-frame point by the pinhole of eq. 1.
Eigen::Vector2d Perspective(const PinholeIntrinsics& k, const Eigen::Vector3d& c_point) {
  return (test::PinholeMatrix(k) * c_point).hnormalized();
}

Eigen::Vector2d ProjectInCameraFrame(ProjectionModel model, const PinholeIntrinsics& k,
                                     const Eigen::Vector3d& c_centroid,
                                     const Eigen::Vector3d& c_point) {
  return (CameraFrameProjectionMatrix(model, k, c_centroid) * c_point.homogeneous()).hnormalized();
}

TEST(CameraModelTest, ModalParametersAreLingrandsTable) {
  EXPECT_EQ(ModalParametersOf(ProjectionModel::kPerspective).lambda, 1);
  EXPECT_EQ(ModalParametersOf(ProjectionModel::kPerspective).mu, 1);
  EXPECT_EQ(ModalParametersOf(ProjectionModel::kParaPerspective).lambda, 1);
  EXPECT_EQ(ModalParametersOf(ProjectionModel::kParaPerspective).mu, 0);
  EXPECT_EQ(ModalParametersOf(ProjectionModel::kOrthographic).lambda, 0);
  EXPECT_EQ(ModalParametersOf(ProjectionModel::kOrthographic).mu, 0);
  for (ProjectionModel model : {ProjectionModel::kPerspective, ProjectionModel::kParaPerspective,
                                ProjectionModel::kOrthographic}) {
    EXPECT_EQ(ModelOfModalParameters(ModalParametersOf(model)), model);
  }
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [] { ModalParametersOf(ProjectionModel::kOrthoPerspective); }, "eq. 6"));
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [] {
        ModelOfModalParameters({0, 1});
      },
      "(lambda, mu) = (0, 1) is not in RR-3682's table"));
}

// RR-3682's second table (3.5), entry by entry, for alpha = (800, 780), gamma = 1.5,
// (u0, v0) = (320, 240) px and M0 = (0.4, -0.3, 4) m, computed by hand.
TEST(CameraModelTest, IntrinsicsAreLingrandsTable) {
  const Eigen::Vector3d c_centroid(0.4, -0.3, 4.0);
  const CombinedIntrinsics perspective =
      CombinedIntrinsicsOf(ProjectionModel::kPerspective, SkewedIntrinsics(), c_centroid);
  EXPECT_EQ(perspective.alpha_u, 800.0);
  EXPECT_EQ(perspective.alpha_v, 780.0);
  EXPECT_EQ(perspective.gamma, 1.5);
  EXPECT_EQ(perspective.beta_u, 0.0);
  EXPECT_EQ(perspective.beta_v, 0.0);
  EXPECT_EQ(perspective.u0, 320.0);
  EXPECT_EQ(perspective.v0, 240.0);

  const CombinedIntrinsics para =
      CombinedIntrinsicsOf(ProjectionModel::kParaPerspective, SkewedIntrinsics(), c_centroid);
  constexpr double kTolerance = 1e-12;
  EXPECT_NEAR(para.alpha_u, 200.0, kTolerance);
  EXPECT_NEAR(para.alpha_v, 195.0, kTolerance);
  EXPECT_NEAR(para.gamma, 0.375, kTolerance);
  // -(1 / Z0) (alpha_u X0 + gamma Y0) / Z0 = -(320 - 0.45) / 16; -alpha_v Y0 / Z0^2 = 234 / 16.
  EXPECT_NEAR(para.beta_u, -19.971875, kTolerance);
  EXPECT_NEAR(para.beta_v, 14.625, kTolerance);
  EXPECT_NEAR(para.u0, 320.0 + 79.8875, kTolerance);
  EXPECT_NEAR(para.v0, 240.0 - 58.5, kTolerance);

  const CombinedIntrinsics ortho =
      CombinedIntrinsicsOf(ProjectionModel::kOrthographic, SkewedIntrinsics(), c_centroid);
  EXPECT_NEAR(ortho.alpha_u, 200.0, kTolerance);
  EXPECT_NEAR(ortho.alpha_v, 195.0, kTolerance);
  EXPECT_NEAR(ortho.gamma, 0.375, kTolerance);
  EXPECT_EQ(ortho.beta_u, 0.0);
  EXPECT_EQ(ortho.beta_v, 0.0);
  EXPECT_EQ(ortho.u0, 320.0);
  EXPECT_EQ(ortho.v0, 240.0);
}

// Eq. 6 with the modal parameters of the table is eq. 1, eq. 4 and eq. 5.
TEST(CameraModelTest, CombinedMatrixIsEquations1_4_5) {
  const CombinedIntrinsics k{200.0, 195.0, 0.4, -20.0, 14.0, 400.0, 180.0};
  Matrix34d eq1;
  eq1 << 200.0, 0.4, 400.0, 0.0, 0.0, 195.0, 180.0, 0.0, 0.0, 0.0, 1.0, 0.0;
  Matrix34d eq4;
  eq4 << 200.0, 0.4, -20.0, 400.0, 0.0, 195.0, 14.0, 180.0, 0.0, 0.0, 0.0, 1.0;
  Matrix34d eq5;
  eq5 << 200.0, 0.4, 0.0, 400.0, 0.0, 195.0, 0.0, 180.0, 0.0, 0.0, 0.0, 1.0;
  // The perspective model has beta = 0 (table); eq. 6 then reads eq. 1.
  CombinedIntrinsics perspective = k;
  perspective.beta_u = perspective.beta_v = 0.0;
  EXPECT_TRUE(MatricesNear(CombinedProjectionMatrix({1, 1}, perspective), eq1, 0.0));
  EXPECT_TRUE(MatricesNear(CombinedProjectionMatrix({1, 0}, k), eq4, 0.0));
  EXPECT_TRUE(MatricesNear(CombinedProjectionMatrix({0, 0}, k), eq5, 0.0));
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] {
        CombinedProjectionMatrix({2, 0}, k);
      },
      "not in RR-3682's table"));
}

// Eq. 2 both ways. RR-3682 prints u0 = u0_para - beta_u Z0; its forward half gives +.
TEST(CameraModelTest, Equation2RoundTrips) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> lateral(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(1.0, 10.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d c_centroid{lateral(rng), lateral(rng), depth(rng)};
    const CombinedIntrinsics para = ParaPerspectiveFromPinhole(SkewedIntrinsics(), c_centroid);
    const PinholeAndCentroid back = PinholeFromParaPerspective(para, c_centroid.z());
    EXPECT_NEAR(back.intrinsics.alpha_u, 800.0, 1e-10);
    EXPECT_NEAR(back.intrinsics.alpha_v, 780.0, 1e-10);
    EXPECT_NEAR(back.intrinsics.gamma, 1.5, 1e-12);
    EXPECT_NEAR(back.intrinsics.u0, 320.0, 1e-10);
    EXPECT_NEAR(back.intrinsics.v0, 240.0, 1e-10);
    EXPECT_TRUE(MatricesNear(back.c_centroid, c_centroid, 1e-12));
    // The printed sign is off by 2 beta_u Z0 = -2 (alpha_u X0 + gamma Y0) / Z0.
    EXPECT_NEAR(para.u0 - para.beta_u * c_centroid.z() - 320.0,
                2.0 * (800.0 * c_centroid.x() + 1.5 * c_centroid.y()) / c_centroid.z(), 1e-9);
  }
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [] { PinholeFromParaPerspective(CombinedIntrinsics{}, 0.0); }, "Z0 must be > 0"));
}

// RR-3682 3.2.1: parallel projection along CM0 onto the plane Z = Z0, then perspective projection.
TEST(CameraModelTest, ParaPerspectiveIsTheGeometricConstruction) {
  std::mt19937 rng(5);
  const Eigen::Vector3d M0(0.4, -0.3, 4.0);
  for (const Eigen::Vector3d& M : test::RandomPoints(rng, M0, 1.0, 50)) {
    const double s = (M.z() - M0.z()) / M0.z();
    const Eigen::Vector3d Ma = M - s * M0;  // Ma on Z = Z0, Ma M parallel to C M0
    ASSERT_NEAR(Ma.z(), M0.z(), 1e-12);
    EXPECT_TRUE(MatricesNear(
        ProjectInCameraFrame(ProjectionModel::kParaPerspective, SkewedIntrinsics(), M0, M),
        Perspective(SkewedIntrinsics(), Ma), 1e-9));
  }
}

// RR-3682 3.3: orthogonal projection onto the plane through M0 normal to C M0, then perspective;
// and RR-3682's closed form of u, and of v once its missing term + Y0 Z0 Z is restored.
TEST(CameraModelTest, OrthoPerspectiveIsTheGeometricConstructionAndLingrandsFormula) {
  std::mt19937 rng(7);
  const PinholeIntrinsics k = SkewedIntrinsics();
  const double X0 = 0.4, Y0 = -0.3, Z0 = 4.0;
  const Eigen::Vector3d M0(X0, Y0, Z0);
  const double g2 = M0.squaredNorm();
  double largest_printed_v_error = 0.0;
  for (const Eigen::Vector3d& M : test::RandomPoints(rng, M0, 1.0, 50)) {
    const Eigen::Vector3d Ma = M - M0.dot(M - M0) / g2 * M0;
    ASSERT_NEAR(M0.dot(Ma - M0), 0.0, 1e-12);
    const Eigen::Vector2d projected =
        ProjectInCameraFrame(ProjectionModel::kOrthoPerspective, k, M0, M);
    EXPECT_TRUE(MatricesNear(projected, Perspective(k, Ma), 1e-9));

    const double X = M.x(), Y = M.y(), Z = M.z();
    const double denominator = X0 * Z0 * X + Y0 * Z0 * Y - (X0 * X0 + Y0 * Y0) * Z -
                               Z0 * (X0 * X0 + Y0 * Y0) - Z0 * Z0 * Z0;
    const double u = k.u0 + ((-k.alpha_u * (Y0 * Y0 + Z0 * Z0) + k.gamma * X0 * Y0) * X +
                             (k.alpha_u * X0 * Y0 - k.gamma * (X0 * X0 + Z0 * Z0)) * Y +
                             (k.alpha_u * X0 * Z0 + k.gamma * Y0 * Z0) * Z -
                             g2 * (k.alpha_u * X0 + k.gamma * Y0)) /
                                denominator;
    const double printed_v_numerator = X0 * Y0 * X - (X0 * X0 + Z0 * Z0) * Y - g2 * Y0;
    const double v = k.v0 + k.alpha_v * (printed_v_numerator + Y0 * Z0 * Z) / denominator;
    EXPECT_NEAR(projected.x(), u, 1e-9);
    EXPECT_NEAR(projected.y(), v, 1e-9);
    largest_printed_v_error =
        std::max(largest_printed_v_error,
                 std::abs(k.v0 + k.alpha_v * printed_v_numerator / denominator - projected.y()));
  }
  EXPECT_GT(largest_printed_v_error, 1.0);  // pixels: the printed v lacks the Z term
}

// RR-3682 3.4.1: the orthographic projection is the para-perspective one looking straight ahead.
TEST(CameraModelTest, OrthographicIsParaPerspectiveLookingStraightAhead) {
  const Eigen::Vector3d straight_ahead(0.0, 0.0, 3.0);
  EXPECT_TRUE(MatricesNear(CameraFrameProjectionMatrix(ProjectionModel::kOrthographic,
                                                       SkewedIntrinsics(), straight_ahead),
                           CameraFrameProjectionMatrix(ProjectionModel::kParaPerspective,
                                                       SkewedIntrinsics(), straight_ahead),
                           1e-12));
  // Off axis only Z0 matters to the orthographic model, not to the para-perspective one.
  const Eigen::Vector3d off_axis(0.5, 0.2, 3.0);
  EXPECT_TRUE(MatricesNear(
      CameraFrameProjectionMatrix(ProjectionModel::kOrthographic, SkewedIntrinsics(), off_axis),
      CameraFrameProjectionMatrix(ProjectionModel::kOrthographic, SkewedIntrinsics(),
                                  straight_ahead),
      0.0));
  EXPECT_FALSE(MatricesNear(
      CameraFrameProjectionMatrix(ProjectionModel::kParaPerspective, SkewedIntrinsics(), off_axis),
      CameraFrameProjectionMatrix(ProjectionModel::kOrthographic, SkewedIntrinsics(), off_axis),
      1.0));
}

// Seeds 3.2.2 and 3.4.2: para-perspective (and ortho-perspective) projection is the first-order
// expansion of the perspective one about M0, the orthographic one the zeroth order: halving the
// offset from M0 divides the error by 4, resp. 2. All agree with perspective at M0 itself.
TEST(CameraModelTest, ApproximationsHaveLingrandsOrders) {
  const PinholeIntrinsics k = SkewedIntrinsics();
  const Eigen::Vector3d M0(0.4, -0.3, 4.0);
  const Eigen::Vector3d direction = Eigen::Vector3d(0.3, 0.5, 0.8).normalized();
  for (ProjectionModel model : kModels) {
    SCOPED_TRACE(ModelName(model));
    EXPECT_TRUE(MatricesNear(ProjectInCameraFrame(model, k, M0, M0), Perspective(k, M0), 1e-9));
  }
  const auto error = [&](ProjectionModel model, double offset) {
    const Eigen::Vector3d M = M0 + offset * direction;
    return (ProjectInCameraFrame(model, k, M0, M) - Perspective(k, M)).norm();
  };
  for (ProjectionModel model :
       {ProjectionModel::kParaPerspective, ProjectionModel::kOrthoPerspective}) {
    SCOPED_TRACE(ModelName(model));
    EXPECT_NEAR(error(model, 0.02) / error(model, 0.01), 4.0, 0.05);
  }
  EXPECT_NEAR(
      error(ProjectionModel::kOrthographic, 0.02) / error(ProjectionModel::kOrthographic, 0.01),
      2.0, 0.05);
}

// The first-order claim directly: the para-perspective linear part is the Jacobian of the
// perspective projection at M0 (central differences, step 1e-5 m).
TEST(CameraModelTest, ParaPerspectiveIsThePerspectiveJacobianAtTheCentroid) {
  const PinholeIntrinsics k = SkewedIntrinsics();
  const Eigen::Vector3d M0(0.4, -0.3, 4.0);
  Eigen::Matrix<double, 2, 3> jacobian;
  constexpr double kStep = 1e-5;
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d step = kStep * Eigen::Vector3d::Unit(j);
    jacobian.col(j) = (Perspective(k, M0 + step) - Perspective(k, M0 - step)) / (2.0 * kStep);
  }
  const Matrix34d P = CameraFrameProjectionMatrix(ProjectionModel::kParaPerspective, k, M0);
  EXPECT_TRUE(MatricesNear(P.topLeftCorner<2, 3>(), jacobian, 1e-5));
}

TEST(CameraModelTest, CentreIsTheNullVectorOfTheProjectionMatrix) {
  std::mt19937 rng(11);
  for (ProjectionModel model : kModels) {
    SCOPED_TRACE(ModelName(model));
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Isometry3d cMw = test::Pose(test::Rotation(0.7, test::RandomDirection(rng)),
                                               Eigen::Vector3d(0.2, -0.4, 1.0));
      const Camera camera =
          CameraLookingAt(model, SkewedIntrinsics(), cMw, cMw.inverse() * test::SceneCentroid());
      ASSERT_TRUE(MatricesNear(camera.c_centroid, test::SceneCentroid(), 1e-12));
      const CameraCentre centre = CentreOf(camera);
      EXPECT_EQ(centre.at_infinity, model != ProjectionModel::kPerspective);
      const Eigen::Vector4d homogeneous(
          centre.w_point_or_direction.x(), centre.w_point_or_direction.y(),
          centre.w_point_or_direction.z(), centre.at_infinity ? 0.0 : 1.0);
      const Matrix34d P = ProjectionMatrix(camera);
      EXPECT_LE((P * homogeneous).norm(), 1e-12 * P.norm() * homogeneous.norm());
    }
  }
}

TEST(CameraModelTest, ProjectUsesThePose) {
  const Eigen::Isometry3d cMw =
      test::Pose(test::Rotation(0.3, Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(0.1, 0.2, 0.3));
  Camera camera;
  camera.intrinsics = SkewedIntrinsics();
  camera.cMw = cMw;
  const Eigen::Vector3d w_point(0.5, -0.2, 3.0);
  EXPECT_TRUE(
      MatricesNear(Project(camera, w_point), Perspective(SkewedIntrinsics(), cMw * w_point), 1e-9));
}

TEST(CameraModelTest, BadInputThrows) {
  PinholeIntrinsics flat = SkewedIntrinsics();
  flat.alpha_u = 0.0;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] {
        CameraFrameProjectionMatrix(ProjectionModel::kPerspective, flat, {0, 0, 1});
      },
      "alpha_u must be > 0, got 0"));
  PinholeIntrinsics not_finite = SkewedIntrinsics();
  not_finite.v0 = std::nan("");
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] {
        CameraFrameProjectionMatrix(ProjectionModel::kPerspective, not_finite, {0, 0, 1});
      },
      "v0 is not finite"));
  for (ProjectionModel model :
       {ProjectionModel::kParaPerspective, ProjectionModel::kOrthoPerspective,
        ProjectionModel::kOrthographic}) {
    EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
        [&] {
          CameraFrameProjectionMatrix(model, SkewedIntrinsics(), {0.1, 0.1, -2.0});
        },
        "centroid depth Z0 must be > 0"));
  }
  Camera camera;
  camera.intrinsics = SkewedIntrinsics();
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] {
        Project(camera, {1.0, 1.0, 0.0});
      },
      "has no image"));
}

}  // namespace
}  // namespace eyeloop::projection
