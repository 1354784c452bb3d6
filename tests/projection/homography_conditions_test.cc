#include "projection/homography_conditions.h"

#include "projection/homography.h"
#include "projection/projection_test_scene.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

namespace eyeloop::projection {
namespace {

using test::SceneCentroid;
using test::SkewedIntrinsics;

// Camera 1 is the world frame, as in RR-3682; it linearises about the scene centroid.
Camera FirstCamera(ProjectionModel model) {
  return CameraLookingAt(model, SkewedIntrinsics(), Eigen::Isometry3d::Identity(), SceneCentroid());
}

// RR-3682's assumption in 6.2.2 and 6.3.1: one set of (hatted) intrinsics for both images, i.e.
// the same centroid coordinates in both camera frames.
Camera SecondCameraWithTheSameIntrinsics(const Camera& camera1, const Eigen::Isometry3d& c2Mc1) {
  Camera camera2 = camera1;
  camera2.cMw = c2Mc1 * camera1.cMw;
  return camera2;
}

Camera SecondCameraLookingAtTheCentroid(ProjectionModel model, const Eigen::Isometry3d& c2Mc1) {
  return CameraLookingAt(model, SkewedIntrinsics(), c2Mc1, SceneCentroid());
}

HomographyFit FitImages(const Camera& camera1, const Camera& camera2,
                        const std::vector<Eigen::Vector3d>& w_points) {
  return FitHomography(test::ProjectAll(camera1, w_points), test::ProjectAll(camera2, w_points));
}

// The DLT fit of the images, its largest transfer error recorded under `name` (pixels).
double ExactFitError(const std::string& name, const Camera& camera1, const Camera& camera2,
                     const std::vector<Eigen::Vector3d>& w_points) {
  static int count = 0;
  const HomographyFit fit = FitImages(camera1, camera2, w_points);
  EXPECT_TRUE(fit.determined) << fit.message;
  ::testing::Test::RecordProperty(name + "_max_px_" + std::to_string(count++),
                                  test::Figure(fit.max_transfer_error));
  return fit.max_transfer_error;
}

double LargestTransferError(const Eigen::Matrix3d& H, const Camera& camera1, const Camera& camera2,
                            const std::vector<Eigen::Vector3d>& w_points) {
  const std::vector<double> errors =
      TransferErrors(H, test::ProjectAll(camera1, w_points), test::ProjectAll(camera2, w_points));
  return *std::max_element(errors.begin(), errors.end());
}

// (M)_-3 of RR-3682 6.2: the 3x4 matrix without its third column.
Eigen::Matrix3d WithoutThirdColumn(const Matrix34d& M) {
  Eigen::Matrix3d reduced;
  reduced << M.col(0), M.col(1), M.col(3);
  return reduced;
}

Matrix34d CameraFrameMatrix(const Camera& camera) {
  return CameraFrameProjectionMatrix(camera.model, camera.intrinsics, camera.c_centroid);
}

// H_inf of Lingrand (RR-3682), sections 6.2.2 and 6.3.1: (A2 [R|t])_-3 ((A1)_-3)^-1.
Eigen::Matrix3d LingrandsHomographyOfTheMotion(const Camera& camera1, const Camera& camera2) {
  const Eigen::Isometry3d c2Mc1 = camera2.cMw * camera1.cMw.inverse();
  return WithoutThirdColumn(CameraFrameMatrix(camera2) * c2Mc1.matrix()) *
         WithoutThirdColumn(CameraFrameMatrix(camera1)).inverse();
}

// H_para of 6.2.1 (and H_ortho of 6.3.2) for the plane Z = n . (X, Y, 1) of camera 1's frame:
// m2 = [(A2 [R|t])_-3 + (A2 [R|t])_3 n] B^-1 m1 with B = (A1)_-3 + (A1)_3 n. (RR-3682 prints
// (A2 [R|t])_-3 ((A1)_-3)^-1 + n B^-1, whose terms do not have matching sizes.)
Eigen::Matrix3d SeedHomographyOfThePlane(const Camera& camera1, const Camera& camera2,
                                         const Eigen::RowVector3d& n) {
  const Eigen::Isometry3d c2Mc1 = camera2.cMw * camera1.cMw.inverse();
  const Matrix34d A1 = CameraFrameMatrix(camera1);
  const Matrix34d A2Rt = CameraFrameMatrix(camera2) * c2Mc1.matrix();
  const Eigen::Matrix3d B = WithoutThirdColumn(A1) + A1.col(2) * n;
  return (WithoutThirdColumn(A2Rt) + A2Rt.col(2) * n) * B.inverse();
}

// RR-3682 6.1, motion condition: a perspective pair without translation. 5 cm of translation
// leaves a parallax of the order of f t dZ / Z^2 = 0.5 px over the scene's depth.
TEST(HomographyConditionsTest, PerspectiveWithoutTranslation) {
  std::mt19937 rng(67);
  const std::vector<Eigen::Vector3d> points = test::RandomPoints(rng, SceneCentroid(), 0.6, 60);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix3d R = test::Rotation(0.3, test::RandomDirection(rng));
    const Camera camera1 = FirstCamera(ProjectionModel::kPerspective);
    const Camera camera2 =
        SecondCameraWithTheSameIntrinsics(camera1, test::Pose(R, Eigen::Vector3d::Zero()));
    const HomographyConditions conditions = CheckHomographyConditions(camera1, camera2);
    EXPECT_TRUE(conditions.motion);
    EXPECT_FALSE(conditions.scene_plane);
    EXPECT_TRUE(conditions.HomographyExists());
    EXPECT_NE(conditions.description.find("no translation"), std::string::npos);
    EXPECT_LE(LargestTransferError(conditions.H, camera1, camera2, points), 1e-9);
    const Eigen::Matrix3d A = test::PinholeMatrix(SkewedIntrinsics());
    EXPECT_LE(test::ProjectiveDistance(conditions.H, A * R * A.inverse()), 1e-12);
    EXPECT_LE(ExactFitError("fit", camera1, camera2, points), 1e-9);

    const Camera translated = SecondCameraWithTheSameIntrinsics(
        camera1, test::Pose(R, 0.05 * test::RandomDirection(rng)));
    const HomographyConditions off = CheckHomographyConditions(camera1, translated);
    EXPECT_FALSE(off.HomographyExists());
    EXPECT_NEAR(off.centre_separation, 0.05, 1e-12);
    EXPECT_EQ(off.H.norm(), 0.0);
    const HomographyFit off_fit = FitImages(camera1, translated, points);
    RecordProperty("perspective_translated_5cm_rms_px_" + std::to_string(trial),
                   test::Figure(off_fit.rms_transfer_error));
    EXPECT_GT(off_fit.rms_transfer_error, 0.05);
  }
}

// RR-3682 6.1, geometric condition: any plane (through neither centre), any motion; the plane's
// homography is A2 (R + t n^T / d) A1^-1 with n^T M1 = d in camera 1's frame.
TEST(HomographyConditionsTest, PerspectivePlane) {
  std::mt19937 rng(71);
  const double a = 0.1, b = -0.2, c = 4.0;  // Z = a X + b Y + c: n = (-a, -b, 1), d = c
  const std::vector<Eigen::Vector3d> on_plane =
      test::RandomPlanePoints(rng, a, b, c, SceneCentroid(), 0.8, 60);
  std::uniform_real_distribution<double> off_plane(-0.05, 0.05);
  std::vector<Eigen::Vector3d> near_plane = on_plane;
  for (Eigen::Vector3d& point : near_plane) point.z() += off_plane(rng);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Isometry3d c2Mc1 = test::RandomMotion(rng, 0.3, 0.4);
    const Camera camera1 = FirstCamera(ProjectionModel::kPerspective);
    const Camera camera2 = SecondCameraWithTheSameIntrinsics(camera1, c2Mc1);
    const HomographyConditions conditions =
        CheckHomographyConditions(camera1, camera2, test::PlaneZ(a, b, c));
    EXPECT_FALSE(conditions.motion);
    EXPECT_TRUE(conditions.scene_plane);
    EXPECT_NE(conditions.description.find("geometric condition"), std::string::npos);
    const Eigen::Matrix3d A = test::PinholeMatrix(SkewedIntrinsics());
    const Eigen::Matrix3d seed_H =
        A * (c2Mc1.linear() + c2Mc1.translation() * Eigen::RowVector3d(-a, -b, 1.0) / c) *
        A.inverse();
    EXPECT_LE(test::ProjectiveDistance(conditions.H, seed_H), 1e-12);
    EXPECT_LE(LargestTransferError(conditions.H, camera1, camera2, on_plane), 1e-9);
    EXPECT_LE(ExactFitError("fit", camera1, camera2, on_plane), 1e-9);
    const HomographyFit off_fit = FitImages(camera1, camera2, near_plane);
    RecordProperty("perspective_off_plane_5cm_rms_px_" + std::to_string(trial),
                   test::Figure(off_fit.rms_transfer_error));
    EXPECT_GT(off_fit.rms_transfer_error, 0.05);

    // A plane through camera 2's centre images to a line there: no homography.
    const Eigen::Vector3d normal(-a, -b, 1.0);
    const Eigen::Vector3d centre2 = c2Mc1.inverse().translation();
    const HomographyConditions through_centre = CheckHomographyConditions(
        camera1, camera2, Eigen::Hyperplane<double, 3>(normal, -normal.dot(centre2)));
    EXPECT_FALSE(through_centre.HomographyExists());
    EXPECT_LE(through_centre.plane_clearance, 1e-12);
  }
}

// RR-3682 6.2.2 with one set of intrinsics (one viewing direction g in both camera frames): the
// rotation axis along g, any angle, any translation. The skew gamma != 0 does not move the axis:
// the direction of projection is the ray to the centroid whatever gamma. Tilting the axis by
// 0.05 rad breaks the homography.
TEST(HomographyConditionsTest, ParaPerspectiveRotationAboutTheViewingDirection) {
  std::mt19937 rng(73);
  const std::vector<Eigen::Vector3d> points = test::RandomPoints(rng, SceneCentroid(), 0.6, 60);
  const Camera camera1 = FirstCamera(ProjectionModel::kParaPerspective);
  const Eigen::Vector3d g = camera1.c_centroid.normalized();
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Vector3d t = 0.4 * test::RandomDirection(rng);
    const double theta = angle(rng);
    const Camera camera2 =
        SecondCameraWithTheSameIntrinsics(camera1, test::Pose(test::Rotation(theta, g), t));
    const HomographyConditions conditions = CheckHomographyConditions(camera1, camera2);
    EXPECT_TRUE(conditions.motion);
    EXPECT_NE(conditions.description.find("rotation axis is along it"), std::string::npos);
    EXPECT_LE(
        test::ProjectiveDistance(conditions.H, LingrandsHomographyOfTheMotion(camera1, camera2)),
        1e-12);
    EXPECT_LE(LargestTransferError(conditions.H, camera1, camera2, points), 1e-9);
    EXPECT_LE(ExactFitError("fit", camera1, camera2, points), 1e-9);

    const Eigen::Vector3d tilt_axis = g.cross(test::RandomDirection(rng)).normalized();
    const Eigen::Vector3d tilted_axis = test::Rotation(0.05, tilt_axis) * g;
    const Camera off_camera =
        SecondCameraWithTheSameIntrinsics(camera1, test::Pose(test::Rotation(0.5, tilted_axis), t));
    const HomographyConditions off = CheckHomographyConditions(camera1, off_camera);
    EXPECT_FALSE(off.HomographyExists());
    const HomographyFit off_fit = FitImages(camera1, off_camera, points);
    RecordProperty("para_axis_tilted_0.05rad_rms_px_" + std::to_string(trial),
                   test::Figure(off_fit.rms_transfer_error));
    EXPECT_GT(off_fit.rms_transfer_error, 0.5);
  }
}

// The same condition for two cameras that each linearise about the scene point they look at:
// the directions of projection are parallel when camera 2's centre lies on camera 1's ray to the
// centroid, whatever the rotation. 10 cm sideways breaks it.
TEST(HomographyConditionsTest, ParaPerspectiveCentresOnOneRayToTheCentroid) {
  std::mt19937 rng(79);
  const std::vector<Eigen::Vector3d> points = test::RandomPoints(rng, SceneCentroid(), 0.6, 60);
  const Camera camera1 = FirstCamera(ProjectionModel::kParaPerspective);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix3d R = test::Rotation(0.3, test::RandomDirection(rng));
    const Eigen::Vector3d w_centre2 = 0.25 * SceneCentroid();
    const Camera camera2 = SecondCameraLookingAtTheCentroid(ProjectionModel::kParaPerspective,
                                                            test::Pose(R, -R * w_centre2));
    const HomographyConditions conditions = CheckHomographyConditions(camera1, camera2);
    EXPECT_TRUE(conditions.motion);
    EXPECT_LE(ExactFitError("fit", camera1, camera2, points), 1e-9);

    const Eigen::Vector3d sideways = 0.1 * SceneCentroid().unitOrthogonal();
    const Camera off_camera = SecondCameraLookingAtTheCentroid(
        ProjectionModel::kParaPerspective, test::Pose(R, -R * (w_centre2 + sideways)));
    EXPECT_FALSE(CheckHomographyConditions(camera1, off_camera).HomographyExists());
    const HomographyFit off_fit = FitImages(camera1, off_camera, points);
    RecordProperty("para_centre_off_ray_10cm_rms_px_" + std::to_string(trial),
                   test::Figure(off_fit.rms_transfer_error));
    EXPECT_GT(off_fit.rms_transfer_error, 0.5);
  }
}

// RR-3682 6.2.1: a plane Z = a (X - X0) + b (Y - Y0) + Z0 through the centroid, any motion, unless
// the plane contains the optical centre (Z0 = a X0 + b Y0, the table's footnote).
TEST(HomographyConditionsTest, ParaPerspectivePlane) {
  std::mt19937 rng(83);
  const double X0 = SceneCentroid().x(), Y0 = SceneCentroid().y(), Z0 = SceneCentroid().z();
  const double a = 0.2, b = -0.1;
  const Eigen::RowVector3d n(a, b, Z0 - a * X0 - b * Y0);  // Z = n . (X, Y, 1)
  const std::vector<Eigen::Vector3d> on_plane =
      test::RandomPlanePoints(rng, n(0), n(1), n(2), SceneCentroid(), 0.8, 60);
  std::uniform_real_distribution<double> off_plane(-0.05, 0.05);
  std::vector<Eigen::Vector3d> near_plane = on_plane;
  for (Eigen::Vector3d& point : near_plane) point.z() += off_plane(rng);
  const Camera camera1 = FirstCamera(ProjectionModel::kParaPerspective);
  for (int trial = 0; trial < 5; ++trial) {
    const Camera camera2 = SecondCameraLookingAtTheCentroid(ProjectionModel::kParaPerspective,
                                                            test::RandomMotion(rng, 0.3, 0.4));
    const HomographyConditions conditions =
        CheckHomographyConditions(camera1, camera2, test::PlaneZ(n(0), n(1), n(2)));
    EXPECT_FALSE(conditions.motion);
    EXPECT_TRUE(conditions.scene_plane);
    EXPECT_LE(test::ProjectiveDistance(conditions.H, SeedHomographyOfThePlane(camera1, camera2, n)),
              1e-12);
    EXPECT_LE(LargestTransferError(conditions.H, camera1, camera2, on_plane), 1e-9);
    EXPECT_LE(ExactFitError("fit", camera1, camera2, on_plane), 1e-9);
    const HomographyFit off_fit = FitImages(camera1, camera2, near_plane);
    RecordProperty("para_off_plane_5cm_rms_px_" + std::to_string(trial),
                   test::Figure(off_fit.rms_transfer_error));
    EXPECT_GT(off_fit.rms_transfer_error, 0.05);
  }
  // b chosen so that Z0 = a X0 + b Y0: the plane holds the centroid and the optical centre, so
  // camera 1's direction of projection, and images to a line.
  const double b_through_centre = (Z0 - a * X0) / Y0;
  const Camera camera2 = SecondCameraLookingAtTheCentroid(
      ProjectionModel::kParaPerspective,
      test::Pose(test::Rotation(0.3, Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(0.2, 0.1, 0.0)));
  const HomographyConditions through_centre = CheckHomographyConditions(
      camera1, camera2, test::PlaneZ(a, b_through_centre, Z0 - a * X0 - b_through_centre * Y0));
  EXPECT_FALSE(through_centre.HomographyExists());
  EXPECT_LE(through_centre.plane_clearance, 1e-12);
}

// RR-3682 6.3.1: orthographic cameras, rotation axis along the optical axis, any translation
// (also along the axis, which only rescales the image).
TEST(HomographyConditionsTest, OrthographicRotationAboutTheOpticalAxis) {
  std::mt19937 rng(89);
  const std::vector<Eigen::Vector3d> points = test::RandomPoints(rng, SceneCentroid(), 0.6, 60);
  const Camera camera1 = FirstCamera(ProjectionModel::kOrthographic);
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix3d R = test::Rotation(angle(rng), Eigen::Vector3d::UnitZ());
    const Eigen::Isometry3d c2Mc1 = test::Pose(R, 0.4 * test::RandomDirection(rng));
    for (const Camera& camera2 :
         {SecondCameraWithTheSameIntrinsics(camera1, c2Mc1),
          SecondCameraLookingAtTheCentroid(ProjectionModel::kOrthographic, c2Mc1)}) {
      const HomographyConditions conditions = CheckHomographyConditions(camera1, camera2);
      EXPECT_TRUE(conditions.motion);
      EXPECT_NE(conditions.description.find("optical axes are parallel"), std::string::npos);
      EXPECT_LE(
          test::ProjectiveDistance(conditions.H, LingrandsHomographyOfTheMotion(camera1, camera2)),
          1e-12);
      EXPECT_LE(ExactFitError("fit", camera1, camera2, points), 1e-9);
    }
    const Camera off_camera = SecondCameraWithTheSameIntrinsics(
        camera1, test::Pose(test::Rotation(0.05, Eigen::Vector3d::UnitX()) * c2Mc1.linear(),
                            c2Mc1.translation()));
    EXPECT_FALSE(CheckHomographyConditions(camera1, off_camera).HomographyExists());
    const HomographyFit off_fit = FitImages(camera1, off_camera, points);
    RecordProperty("ortho_axis_tilted_0.05rad_rms_px_" + std::to_string(trial),
                   test::Figure(off_fit.rms_transfer_error));
    EXPECT_GT(off_fit.rms_transfer_error, 0.5);
  }
}

// RR-3682 6.3.2: a plane Z = a X + b Y + Z0, any motion; a plane parallel to the optical axis
// images to a line.
TEST(HomographyConditionsTest, OrthographicPlane) {
  std::mt19937 rng(97);
  const Eigen::RowVector3d n(0.3, 0.2, 4.0);
  const std::vector<Eigen::Vector3d> on_plane =
      test::RandomPlanePoints(rng, n(0), n(1), n(2), SceneCentroid(), 0.8, 60);
  const Camera camera1 = FirstCamera(ProjectionModel::kOrthographic);
  for (int trial = 0; trial < 5; ++trial) {
    const Camera camera2 = SecondCameraLookingAtTheCentroid(ProjectionModel::kOrthographic,
                                                            test::RandomMotion(rng, 0.3, 0.4));
    const HomographyConditions conditions =
        CheckHomographyConditions(camera1, camera2, test::PlaneZ(n(0), n(1), n(2)));
    EXPECT_FALSE(conditions.motion);
    EXPECT_TRUE(conditions.scene_plane);
    EXPECT_NE(conditions.description.find("parallel to neither optical axis"), std::string::npos);
    EXPECT_LE(test::ProjectiveDistance(conditions.H, SeedHomographyOfThePlane(camera1, camera2, n)),
              1e-12);
    EXPECT_LE(ExactFitError("fit", camera1, camera2, on_plane), 1e-9);
  }
  const Camera camera2 = SecondCameraLookingAtTheCentroid(
      ProjectionModel::kOrthographic,
      test::Pose(test::Rotation(0.3, Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(0.2, 0.1, 0.0)));
  const HomographyConditions parallel_to_axis = CheckHomographyConditions(
      camera1, camera2, Eigen::Hyperplane<double, 3>(Eigen::Vector3d::UnitX(), -0.3));
  EXPECT_FALSE(parallel_to_axis.HomographyExists());
}

// Not in RR-3682's table: the ortho-perspective camera's centre is at infinity along its ray to
// the centroid too, so the para-perspective rule applies.
TEST(HomographyConditionsTest, OrthoPerspectiveRotationAboutTheViewingDirection) {
  std::mt19937 rng(101);
  const std::vector<Eigen::Vector3d> points = test::RandomPoints(rng, SceneCentroid(), 0.6, 60);
  const Camera camera1 = FirstCamera(ProjectionModel::kOrthoPerspective);
  const Eigen::Vector3d g = camera1.c_centroid.normalized();
  const Eigen::Vector3d t(0.1, 0.3, -0.2);
  const Camera camera2 =
      SecondCameraWithTheSameIntrinsics(camera1, test::Pose(test::Rotation(0.6, g), t));
  EXPECT_TRUE(CheckHomographyConditions(camera1, camera2).motion);
  EXPECT_LE(ExactFitError("fit", camera1, camera2, points), 1e-9);
  const Camera off_camera = SecondCameraWithTheSameIntrinsics(
      camera1, test::Pose(test::Rotation(0.6, test::Rotation(0.05, g.unitOrthogonal()) * g), t));
  EXPECT_FALSE(CheckHomographyConditions(camera1, off_camera).HomographyExists());
  EXPECT_GT(FitImages(camera1, off_camera, points).rms_transfer_error, 0.5);
}

TEST(HomographyConditionsTest, BadInputThrows) {
  const Camera perspective = FirstCamera(ProjectionModel::kPerspective);
  const Camera orthographic = FirstCamera(ProjectionModel::kOrthographic);
  EXPECT_THROW(CheckHomographyConditions(perspective, orthographic), InputError);
  EXPECT_THROW(
      CheckHomographyConditions(perspective, perspective,
                                Eigen::Hyperplane<double, 3>(Eigen::Vector3d::Zero(), 1.0)),
      InputError);
  HomographyConditionOptions negative;
  negative.angle_tolerance = -1.0;
  EXPECT_THROW(CheckHomographyConditions(perspective, perspective, std::nullopt, negative),
               InputError);
  EXPECT_THROW(PlaneInducedHomography(ProjectionMatrix(perspective), ProjectionMatrix(perspective),
                                      Eigen::Hyperplane<double, 3>(Eigen::Vector3d::UnitX(), 0.0)),
               InputError);
}

}  // namespace
}  // namespace eyeloop::projection
