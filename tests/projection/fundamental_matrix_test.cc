#include "projection/fundamental_matrix.h"

#include "projection/projection_test_scene.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace eyeloop::projection {
namespace {

using eyeloop::test::MatricesNear;

constexpr ProjectionModel kModels[] = {
    ProjectionModel::kPerspective, ProjectionModel::kParaPerspective,
    ProjectionModel::kOrthoPerspective, ProjectionModel::kOrthographic};

// Camera 1 is the world frame (RR-3682's convention); camera 2 is at c2Mc1. Both linearise
// about the same scene centroid.
struct CameraPair {
  Camera camera1;
  Camera camera2;
};

CameraPair MakePair(ProjectionModel model, const Eigen::Isometry3d& c2Mc1,
                    const PinholeIntrinsics& intrinsics = test::SkewedIntrinsics()) {
  return {CameraLookingAt(model, intrinsics, Eigen::Isometry3d::Identity(), test::SceneCentroid()),
          CameraLookingAt(model, intrinsics, c2Mc1, test::SceneCentroid())};
}

// Distance (pixels) from m2 to the epipolar line F m1.
double EpipolarDistance(const Eigen::Matrix3d& F, const Eigen::Vector2d& m1,
                        const Eigen::Vector2d& m2) {
  const Eigen::Vector3d line = F * m1.homogeneous();
  return std::abs(m2.homogeneous().dot(line)) / line.head<2>().norm();
}

// |F11 F12; F21 F22| relative to |F| once pixels are divided by 1000 (the image's size): in
// pixels the products u1 u2 of the block dwarf the constant term, so the raw ratio is small for
// any F.
double UpperLeftBlockRatio(const Eigen::Matrix3d& F) {
  const Eigen::Matrix3d per_kilopixel = Eigen::Vector3d(1000.0, 1000.0, 1.0).asDiagonal() * F *
                                        Eigen::Vector3d(1000.0, 1000.0, 1.0).asDiagonal();
  return per_kilopixel.topLeftCorner<2, 2>().norm() / per_kilopixel.norm();
}

Eigen::Isometry3d GeneralMotion(std::mt19937& rng) { return test::RandomMotion(rng, 0.3, 0.5); }

// Eq. 14 for every model: the images of any scene point satisfy m2^T F m1 = 0.
TEST(FundamentalMatrixTest, EpipolarConstraintHoldsForEveryModel) {
  std::mt19937 rng(13);
  for (ProjectionModel model : kModels) {
    SCOPED_TRACE(ModelName(model));
    for (int trial = 0; trial < 5; ++trial) {
      const CameraPair pair = MakePair(model, GeneralMotion(rng));
      const Eigen::Matrix3d F = FundamentalMatrix(pair.camera1, pair.camera2);
      ASSERT_GT(F.norm(), 0.0);
      const std::vector<Eigen::Vector3d> points =
          test::RandomPoints(rng, test::SceneCentroid(), 0.6, 40);
      const std::vector<Eigen::Vector2d> m1 = test::ProjectAll(pair.camera1, points);
      const std::vector<Eigen::Vector2d> m2 = test::ProjectAll(pair.camera2, points);
      double largest = 0.0;
      for (size_t i = 0; i < points.size(); ++i) {
        largest = std::max(largest, EpipolarDistance(F, m1[i], m2[i]));
      }
      EXPECT_LE(largest, 1e-9);  // pixels
      // Not a trivially satisfied constraint: mismatched points are off their lines.
      double mismatched = 0.0;
      for (size_t i = 0; i + 1 < points.size(); ++i) {
        mismatched = std::max(mismatched, EpipolarDistance(F, m1[i], m2[i + 1]));
      }
      EXPECT_GT(mismatched, 1.0);
    }
  }
}

// RR-3682 5.2: det F = 0 "by a simple computation", for every model; F has rank exactly 2.
TEST(FundamentalMatrixTest, DeterminantIsZeroForEveryModel) {
  std::mt19937 rng(17);
  for (ProjectionModel model : kModels) {
    SCOPED_TRACE(ModelName(model));
    for (int trial = 0; trial < 10; ++trial) {
      const CameraPair pair = MakePair(model, GeneralMotion(rng));
      const Eigen::Matrix3d F = FundamentalMatrix(pair.camera1, pair.camera2);
      const Eigen::Vector3d sigma = Eigen::JacobiSVD<Eigen::Matrix3d>(F).singularValues();
      EXPECT_LE(std::abs(F.determinant()), 1e-12 * std::pow(F.norm(), 3));
      EXPECT_LE(sigma(2), 1e-12 * sigma(0));
      EXPECT_GT(sigma(1), 1e-6 * sigma(0));
    }
  }
}

// The 6x6 determinant of eq. 15, evaluated directly, is m2^T F m1 for any m1, m2 (F is its
// expansion, not just proportional to it).
TEST(FundamentalMatrixTest, IsTheExpansionOfEquation15) {
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> pixel(0.0, 640.0);
  for (ProjectionModel model : kModels) {
    SCOPED_TRACE(ModelName(model));
    const CameraPair pair = MakePair(model, GeneralMotion(rng));
    const Matrix34d P1 = ProjectionMatrix(pair.camera1);
    const Matrix34d P2 = ProjectionMatrix(pair.camera2);
    const Eigen::Matrix3d F = FundamentalMatrix(P1, P2);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Vector3d m1{pixel(rng), pixel(rng), 1.0};
      const Eigen::Vector3d m2{pixel(rng), pixel(rng), 1.0};
      Eigen::Matrix<double, 6, 6> eq15 = Eigen::Matrix<double, 6, 6>::Zero();
      eq15.block<3, 1>(0, 0) = m1;
      eq15.block<3, 1>(3, 1) = m2;
      eq15.block<3, 4>(0, 2) = P1;
      eq15.block<3, 4>(3, 2) = P2;
      const double expected = eq15.determinant();
      EXPECT_NEAR(m2.dot(F * m1), expected, 1e-9 * std::abs(expected));
    }
  }
}

// RR-3682 5.2: for affine cameras a_3 = a_6 = (0, 0, 0, 1), so every minor holding rows 3 and 6
// vanishes and F = [0 0 d1256; 0 0 -d1246; d2345 -d1345 d1245]. Not so for perspective cameras
// in a general motion.
TEST(FundamentalMatrixTest, AffineCamerasHaveAZeroUpperLeftBlock) {
  std::mt19937 rng(23);
  for (ProjectionModel model :
       {ProjectionModel::kParaPerspective, ProjectionModel::kOrthographic}) {
    SCOPED_TRACE(ModelName(model));
    for (int trial = 0; trial < 10; ++trial) {
      const CameraPair pair = MakePair(model, GeneralMotion(rng));
      const Eigen::Matrix3d F = FundamentalMatrix(pair.camera1, pair.camera2);
      EXPECT_LE(UpperLeftBlockRatio(F), 1e-14);
      EXPECT_GT((F.block<2, 1>(0, 2).norm()), 1e-6 * F.norm());
      EXPECT_GT((F.block<1, 2>(2, 0).norm()), 1e-6 * F.norm());
    }
  }
  for (int trial = 0; trial < 10; ++trial) {
    const CameraPair pair = MakePair(ProjectionModel::kPerspective, GeneralMotion(rng));
    EXPECT_GT(UpperLeftBlockRatio(FundamentalMatrix(pair.camera1, pair.camera2)), 1e-3);
  }
}

// RR-3682 5.2 citing [VL95]: under perspective, a retinal motion (translation parallel to the image
// plane, rotation about the optical axis) gives the same structure. Tilting the axis by 0.05 rad
// or adding a translation along the optical axis breaks it.
TEST(FundamentalMatrixTest, RetinalMotionGivesTheAffineStructureUnderPerspective) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  std::uniform_real_distribution<double> shift(-0.5, 0.5);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Matrix3d R = test::Rotation(angle(rng), Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d t{shift(rng), shift(rng), 0.0};
    const CameraPair retinal = MakePair(ProjectionModel::kPerspective, test::Pose(R, t));
    EXPECT_LE(UpperLeftBlockRatio(FundamentalMatrix(retinal.camera1, retinal.camera2)), 1e-14);

    const CameraPair tilted =
        MakePair(ProjectionModel::kPerspective,
                 test::Pose(test::Rotation(0.05, Eigen::Vector3d::UnitX()) * R, t));
    const double tilted_ratio =
        UpperLeftBlockRatio(FundamentalMatrix(tilted.camera1, tilted.camera2));
    RecordProperty("tilted_block_ratio_" + std::to_string(trial), test::Figure(tilted_ratio));
    EXPECT_GT(tilted_ratio, 1e-3);
    const CameraPair forward =
        MakePair(ProjectionModel::kPerspective, test::Pose(R, t + Eigen::Vector3d(0.0, 0.0, 0.1)));
    const double forward_ratio =
        UpperLeftBlockRatio(FundamentalMatrix(forward.camera1, forward.camera2));
    RecordProperty("forward_block_ratio_" + std::to_string(trial), test::Figure(forward_ratio));
    EXPECT_GT(forward_ratio, 1e-3);
  }
}

// RR-3682 5.1: for perspective cameras F = [A2 t]x A2 R A1^-1 (up to scale), with [R | t] = c2Mc1;
// it vanishes for a pure rotation (RR-3682 6.1).
TEST(FundamentalMatrixTest, PerspectiveIsTheClosedFormOfSection5_1) {
  std::mt19937 rng(31);
  const Eigen::Matrix3d A = test::PinholeMatrix(test::SkewedIntrinsics());
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Isometry3d c2Mc1 = GeneralMotion(rng);
    const CameraPair pair = MakePair(ProjectionModel::kPerspective, c2Mc1);
    const Eigen::Vector3d e = A * c2Mc1.translation();
    Eigen::Matrix3d skew;
    skew << 0, -e.z(), e.y(), e.z(), 0, -e.x(), -e.y(), e.x(), 0;
    const Eigen::Matrix3d closed_form = skew * A * c2Mc1.linear() * A.inverse();
    EXPECT_LE(test::ProjectiveDistance(FundamentalMatrix(pair.camera1, pair.camera2), closed_form),
              1e-12);

    const CameraPair rotation = MakePair(ProjectionModel::kPerspective,
                                         test::Pose(c2Mc1.linear(), Eigen::Vector3d::Zero()));
    const Matrix34d P1 = ProjectionMatrix(rotation.camera1);
    const Matrix34d P2 = ProjectionMatrix(rotation.camera2);
    EXPECT_LE(FundamentalMatrix(P1, P2).norm(), 1e-13 * P1.squaredNorm() * P2.squaredNorm());
  }
}

// RR-3682 5.2, orthographic with gamma = 0: the four non-zero off-corner entries as printed, in the
// Cayley rotation (4 + |r|^2) R = (4 - |r|^2) I + 2 r r^T + 4 [r]x, times 1 / (4 + |r|^2). The
// printed common factor (1 + t2) of F13 and F23 is not there: F does not depend on t2.
TEST(FundamentalMatrixTest, OrthographicMatchesLingrandsClosedForm) {
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> component(-0.8, 0.8);
  const PinholeIntrinsics intrinsics = test::ZeroSkewIntrinsics();
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector3d r{component(rng), component(rng), component(rng)};
    const Eigen::Vector3d t{component(rng), component(rng), 0.0};
    const CameraPair pair = MakePair(ProjectionModel::kOrthographic,
                                     test::Pose(test::CayleyRotation(r), t), intrinsics);
    const Eigen::Matrix3d F = FundamentalMatrix(pair.camera1, pair.camera2);
    const double au = intrinsics.alpha_u / pair.camera1.c_centroid.z();
    const double av = intrinsics.alpha_v / pair.camera1.c_centroid.z();
    const double au2 = intrinsics.alpha_u / pair.camera2.c_centroid.z();
    const double av2 = intrinsics.alpha_v / pair.camera2.c_centroid.z();
    const double r0 = r.x(), r1 = r.y(), r2 = r.z();
    const double scale = 4.0 + r.squaredNorm();
    const double tolerance = 1e-10 * F.norm();
    EXPECT_NEAR(F(0, 2) * scale, -2.0 * au * av * av2 * (-r2 * r1 + 2.0 * r0), tolerance);
    EXPECT_NEAR(F(1, 2) * scale, -2.0 * au * av * au2 * (r2 * r0 + 2.0 * r1), tolerance);
    EXPECT_NEAR(F(2, 0) * scale, 2.0 * av * au2 * av2 * (r2 * r1 + 2.0 * r0), tolerance);
    EXPECT_NEAR(F(2, 1) * scale, -2.0 * au2 * av2 * au * (-2.0 * r1 + r2 * r0), tolerance);

    Camera raised = pair.camera2;
    raised.cMw.translation().z() += 0.7;
    raised.c_centroid = pair.camera2.c_centroid;  // same hatted intrinsics, only t2 changes
    EXPECT_TRUE(MatricesNear(FundamentalMatrix(pair.camera1, raised), F, 1e-12 * F.norm()));
  }
}

// Exchanging the images transposes F exactly: in eq. 15 it exchanges the two blocks of three rows
// (a permutation of sign (-1)^9) and the first two columns (sign -1), so the determinant is
// unchanged.
TEST(FundamentalMatrixTest, ExchangingTheImagesTransposesF) {
  std::mt19937 rng(41);
  for (ProjectionModel model : kModels) {
    const CameraPair pair = MakePair(model, GeneralMotion(rng));
    const Eigen::Matrix3d F12 = FundamentalMatrix(pair.camera1, pair.camera2);
    const Eigen::Matrix3d F21 = FundamentalMatrix(pair.camera2, pair.camera1);
    EXPECT_TRUE(MatricesNear(F21, F12.transpose(), 1e-12 * F12.norm()));
  }
}

TEST(FundamentalMatrixTest, MinorIndicesOutsideTheStackThrow) {
  const Matrix34d P = Matrix34d::Identity();
  EXPECT_THROW(StackedMinor(P, P, 1, 2, 3, 7), InputError);
  EXPECT_THROW(StackedMinor(P, P, 0, 2, 3, 4), InputError);
  EXPECT_EQ(StackedMinor(P, P, 1, 2, 3, 6), 0.0);  // a_6 = (0, 0, 1, 0) = a_3
}

}  // namespace
}  // namespace eyeloop::projection
