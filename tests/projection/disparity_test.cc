#include "projection/disparity.h"

#include "projection/projection_test_scene.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace eyeloop::projection {
namespace {

using eyeloop::test::MatricesNear;
using test::SceneCentroid;

// Camera 1 is the world frame, as in RR-3682; both cameras linearise about the scene centroid.
Camera FirstCamera(ProjectionModel model,
                   const PinholeIntrinsics& intrinsics = test::SkewedIntrinsics()) {
  return CameraLookingAt(model, intrinsics, Eigen::Isometry3d::Identity(), SceneCentroid());
}

Camera SecondCamera(ProjectionModel model, const Eigen::Isometry3d& c2Mc1,
                    const PinholeIntrinsics& intrinsics = test::SkewedIntrinsics()) {
  return CameraLookingAt(model, intrinsics, c2Mc1, SceneCentroid());
}

Eigen::Isometry3d GeneralMotion(std::mt19937& rng) { return test::RandomMotion(rng, 0.3, 0.4); }

AffineDisparityFit FitImages(const Camera& camera1, const Camera& camera2,
                             const std::vector<Eigen::Vector3d>& w_points) {
  return FitAffineDisparity(test::ProjectAll(camera1, w_points),
                            test::ProjectAll(camera2, w_points));
}

TEST(DisparityTest, IsTheDifferenceOfTheImages) {
  const Camera camera1 = FirstCamera(ProjectionModel::kPerspective);
  const Camera camera2 = SecondCamera(ProjectionModel::kPerspective,
                                      test::Pose(Eigen::Matrix3d::Identity(), {0.1, 0.0, 0.0}));
  // A translation of 0.1 m along x moves a point at depth 4 m by 800 * 0.1 / 4 = 20 px in u.
  EXPECT_TRUE(MatricesNear(Disparity(camera1, camera2, {0.0, 0.0, 4.0}), Eigen::Vector2d(20.0, 0.0),
                           1e-12));
}

// Seeds 4.2, 4.3: for para-perspective and orthographic cameras the disparity of the points of
// a plane is affine in (u, v), whatever the motion; the fit is exact and equals the closed form.
// Points at one depth (a fronto-parallel plane) are the first case.
TEST(DisparityTest, IsAffineOnAPlaneForAffineCameras) {
  std::mt19937 rng(103);
  for (ProjectionModel model :
       {ProjectionModel::kParaPerspective, ProjectionModel::kOrthographic}) {
    SCOPED_TRACE(ModelName(model));
    for (int trial = 0; trial < 5; ++trial) {
      const Camera camera1 = FirstCamera(model);
      const Camera camera2 = SecondCamera(model, GeneralMotion(rng));
      for (const Eigen::Vector3d& plane : {Eigen::Vector3d(0.0, 0.0, 4.0),      // one depth
                                           Eigen::Vector3d(0.3, -0.2, 4.1)}) {  // tilted
        const std::vector<Eigen::Vector3d> points =
            test::RandomPlanePoints(rng, plane.x(), plane.y(), plane.z(), SceneCentroid(), 0.8, 50);
        const AffineDisparityFit fit = FitImages(camera1, camera2, points);
        ASSERT_TRUE(fit.determined) << fit.message;
        RecordProperty(ModelName(model) + "_plane_max_residual_px_" + std::to_string(trial),
                       test::Figure(fit.max_residual));
        EXPECT_LE(fit.max_residual, 1e-9);
        const AffineDisparityCoefficients closed_form =
            AffineDisparityOfPlane(camera1, camera2, test::PlaneZ(plane.x(), plane.y(), plane.z()));
        EXPECT_TRUE(MatricesNear(fit.D, closed_form, 1e-8));
      }
      // Points at two depths: one affine map no longer explains them (m2 = H m1 + Z1 K).
      std::vector<Eigen::Vector3d> two_depths =
          test::RandomPlanePoints(rng, 0.0, 0.0, 3.6, SceneCentroid(), 0.8, 25);
      for (const Eigen::Vector3d& point :
           test::RandomPlanePoints(rng, 0.0, 0.0, 4.4, SceneCentroid(), 0.8, 25)) {
        two_depths.push_back(point);
      }
      const AffineDisparityFit mixed = FitImages(camera1, camera2, two_depths);
      RecordProperty(ModelName(model) + "_two_depths_rms_px_" + std::to_string(trial),
                     test::Figure(mixed.rms_residual));
      EXPECT_GT(mixed.rms_residual, 0.5);
    }
  }
}

// RR-3682 4.3's coefficients for gamma = 0, with the plane Z = NX X + NY Y + ZN of camera 1's
// frame, [R | t] = c2Mc1, hatted alpha of camera 1 and primed ones of camera 2 (c read as
// alpha'_v / alpha_u, printed "alpha_v / alpha_p"). With gamma != 0 the printed b, Cu, Cv lose
// a factor 1 / alpha_v in their gamma terms; gamma = 0 avoids them.
TEST(DisparityTest, OrthographicMatchesLingrandsFormulas) {
  std::mt19937 rng(107);
  const PinholeIntrinsics intrinsics = test::ZeroSkewIntrinsics();
  const double NX = 0.3, NY = -0.2, ZN = 4.1;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Isometry3d c2Mc1 = GeneralMotion(rng);
    const Camera camera1 = FirstCamera(ProjectionModel::kOrthographic, intrinsics);
    const Camera camera2 = SecondCamera(ProjectionModel::kOrthographic, c2Mc1, intrinsics);
    const double au = intrinsics.alpha_u / camera1.c_centroid.z();
    const double av = intrinsics.alpha_v / camera1.c_centroid.z();
    const double au2 = intrinsics.alpha_u / camera2.c_centroid.z();
    const double av2 = intrinsics.alpha_v / camera2.c_centroid.z();
    const double u0 = intrinsics.u0, v0 = intrinsics.v0, u02 = intrinsics.u0, v02 = intrinsics.v0;
    const Eigen::Matrix3d& r = c2Mc1.linear();
    const double r11 = r(0, 0), r12 = r(0, 1), r13 = r(0, 2), r21 = r(1, 0), r22 = r(1, 1),
                 r23 = r(1, 2);
    const double t0 = c2Mc1.translation().x(), t1 = c2Mc1.translation().y();
    AffineDisparityCoefficients seed;
    seed(0, 2) = u02 + au2 * (r13 * ZN + t0) - u0 / au * au2 * (r11 + NX * r13) -
                 v0 / av * au2 * (r12 + NY * r13);
    seed(1, 2) = v02 + av2 * (r23 * ZN + t1) - u0 * av2 / au * (r21 + NX * r23) -
                 v0 * av2 / av * (r22 + NY * r23);
    seed(0, 0) = au2 * (r11 + NX * r13) / au - 1.0;
    seed(0, 1) = au2 * (r12 + NY * r13) / av;
    seed(1, 0) = av2 / au * (r21 + NX * r23);
    seed(1, 1) = av2 / av * (r22 + NY * r23) - 1.0;
    EXPECT_TRUE(MatricesNear(AffineDisparityOfPlane(camera1, camera2, test::PlaneZ(NX, NY, ZN)),
                             seed, 1e-9));
  }
}

// RR-3682 4.1, 4.4: under perspective the disparity is rational, not affine, even for points at one
// depth; it is affine for a retinal motion (t2 = 0, rotation axis along the optical axis).
TEST(DisparityTest, IsNotAffineForPerspectiveExceptRetinalMotion) {
  std::mt19937 rng(109);
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  std::uniform_real_distribution<double> shift(-0.4, 0.4);
  const Camera camera1 = FirstCamera(ProjectionModel::kPerspective);
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<Eigen::Vector3d> one_depth =
        test::RandomPlanePoints(rng, 0.0, 0.0, 4.0, SceneCentroid(), 0.8, 50);
    const AffineDisparityFit general = FitImages(
        camera1, SecondCamera(ProjectionModel::kPerspective, GeneralMotion(rng)), one_depth);
    RecordProperty("perspective_one_depth_rms_px_" + std::to_string(trial),
                   test::Figure(general.rms_residual));
    EXPECT_GT(general.rms_residual, 0.5);

    const std::vector<Eigen::Vector3d> tilted =
        test::RandomPlanePoints(rng, 0.3, -0.2, 4.1, SceneCentroid(), 0.8, 50);
    const Eigen::Isometry3d retinal =
        test::Pose(test::Rotation(angle(rng), Eigen::Vector3d::UnitZ()),
                   Eigen::Vector3d{shift(rng), shift(rng), 0.0});
    EXPECT_LE(FitImages(camera1, SecondCamera(ProjectionModel::kPerspective, retinal), tilted)
                  .max_residual,
              1e-9);
  }
}

// RR-3682 eq. 7: for the plane Z = NX X + NY Y + ZN the perspective disparity is affine when the
// coefficients e and g of 4.4 vanish, i.e. (Cayley rotation, in which e and g are written)
// t2 NX = ZN r31 and t2 NY = ZN r32. Eq. 7's first line is the first; the second, solved for r2,
// reads r2 = 2 (NX r0 + NY r1) / (NY r0 - NX r1), not the printed 2 (NY / NX)(r0 - NX r1) /
// (r0 + NY r1), with which the disparity stays rational.
TEST(DisparityTest, Equation7MakesThePerspectiveDisparityAffine) {
  std::mt19937 rng(113);
  const double NX = 0.3, NY = 0.2, ZN = 4.0;
  const std::vector<Eigen::Vector3d> points =
      test::RandomPlanePoints(rng, NX, NY, ZN, Eigen::Vector3d(0.0, 0.0, 4.0), 0.8, 50);
  const Camera camera1 = FirstCamera(ProjectionModel::kPerspective);
  const auto residual = [&](double r0, double r1, double r2) {
    const Eigen::Vector3d r(r0, r1, r2);
    const double t2 = 2.0 * ZN / NX * (r2 * r0 - 2.0 * r1) / (r.squaredNorm() + 4.0);
    const Eigen::Isometry3d c2Mc1 = test::Pose(test::CayleyRotation(r), {0.1, -0.2, t2});
    return FitImages(camera1, SecondCamera(ProjectionModel::kPerspective, c2Mc1), points)
        .max_residual;
  };
  const Eigen::Vector2d r01s[] = {{0.05, -0.04}, {-0.1, 0.03}, {0.02, 0.08}};
  for (int trial = 0; trial < 3; ++trial) {
    const double r0 = r01s[trial].x(), r1 = r01s[trial].y();
    const double r2 = 2.0 * (NX * r0 + NY * r1) / (NY * r0 - NX * r1);
    const double corrected = residual(r0, r1, r2);
    RecordProperty("corrected_eq7_max_residual_px_" + std::to_string(trial),
                   test::Figure(corrected));
    EXPECT_LE(corrected, 1e-9);
    const double printed_r2 = 2.0 * NY / NX * (r0 - NX * r1) / (r0 + NY * r1);
    const double printed = residual(r0, r1, printed_r2);
    RecordProperty("printed_eq7_max_residual_px_" + std::to_string(trial), test::Figure(printed));
    EXPECT_GT(printed, 1e-3);
  }
}

TEST(DisparityTest, BadInputIsReported) {
  EXPECT_THROW(FitAffineDisparity({{0, 0}, {1, 0}}, {{0, 0}, {1, 0}}), InputError);
  EXPECT_THROW(FitAffineDisparity({{0, 0}, {1, 0}, {0, 1}}, {{0, 0}, {1, 0}}), InputError);
  const AffineDisparityFit collinear =
      FitAffineDisparity({{0, 0}, {1, 1}, {2, 2}, {3, 3}}, {{0, 0}, {1, 1}, {2, 2}, {3, 3}});
  EXPECT_FALSE(collinear.determined);
  EXPECT_NE(collinear.message.find("collinear"), std::string::npos);
  const Camera perspective = FirstCamera(ProjectionModel::kPerspective);
  EXPECT_THROW(AffineDisparityOfPlane(perspective, perspective, test::PlaneZ(0.0, 0.0, 4.0)),
               InputError);
}

}  // namespace
}  // namespace eyeloop::projection
