// core/pose.h: ValidatePose and the quaternion conversions.
#include "core/pose.h"

#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"
#include "test_utilities/random_poses.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>

namespace eyeloop {
namespace {

using test::MatricesNear;
using ::testing::AllOf;
using ::testing::HasSubstr;
using test::InputErrorMessage;

TEST(PoseHelpersTest, QuaternionWxyzRoundTripsWithCanonicalSign) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const double angle = trial < 20 ? M_PI - 1e-9 * trial : M_PI * (trial % 50) / 50.0;
    const Eigen::Matrix3d aRb = test::RandomRotation(rng, angle);
    const Eigen::Vector4d wxyz = QuaternionWxyz(aRb);
    EXPECT_GE(wxyz[0], 0.0);
    EXPECT_NEAR(wxyz.norm(), 1.0, 4 * test::kEpsilon);
    const Eigen::Isometry3d aMb = PoseFromTranslationQuaternion(Eigen::Vector3d(1, 2, 3), wxyz);
    EXPECT_TRUE(MatricesNear(aMb.linear(), aRb, 8 * test::kEpsilon)) << "trial " << trial;
    EXPECT_TRUE(MatricesNear(aMb.translation(), Eigen::Vector3d(1, 2, 3), 0.0));
  }
}

TEST(PoseHelpersTest, QuaternionWxyzOfHalfTurnsHasFirstNonZeroVectorComponentPositive) {
  // Exact half turns R = 2 n n^T - I have w = 0, so q and -q tie on w; the first non-zero of
  // x, y, z decides. Both signs occur among Eigen's raw results for these axes.
  for (const Eigen::Vector3d& n :
       {Eigen::Vector3d(0.6, -0.8, 0.0), Eigen::Vector3d(-0.6, 0.8, 0.0),
        Eigen::Vector3d(0.0, -1.0, 0.0), Eigen::Vector3d(0.0, 0.0, 1.0),
        Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d(0.0, 0.6, -0.8)}) {
    const Eigen::Matrix3d aRb = 2.0 * n * n.transpose() - Eigen::Matrix3d::Identity();
    const Eigen::Vector4d wxyz = QuaternionWxyz(aRb);
    EXPECT_EQ(wxyz[0], 0.0) << "axis " << n.transpose();
    EXPECT_FALSE(std::signbit(wxyz[0])) << "w is -0 for axis " << n.transpose();
    const Eigen::Vector3d canonical_axis = n[0] < 0 || (n[0] == 0 && n[1] < 0) ? -n : n;
    EXPECT_TRUE(MatricesNear(wxyz.tail<3>(), canonical_axis, 4 * test::kEpsilon))
        << "axis " << n.transpose();
  }
}

TEST(PoseHelpersTest, PoseFromTranslationQuaternionNormalisesNearUnitAndRejectsOthers) {
  const Eigen::Isometry3d aMb = PoseFromTranslationQuaternion(
      Eigen::Vector3d(0, 0, 0), Eigen::Vector4d(1.0005, 0.0, 0.0, 0.0));
  EXPECT_TRUE(MatricesNear(aMb.linear(), Eigen::Matrix3d::Identity(), 0.0));
  EXPECT_THAT(InputErrorMessage([] {
                PoseFromTranslationQuaternion(Eigen::Vector3d::Zero(), Eigen::Vector4d::Zero());
              }),
              HasSubstr("has norm 0"));
  EXPECT_THAT(InputErrorMessage([] {
                PoseFromTranslationQuaternion(Eigen::Vector3d::Zero(),
                                              Eigen::Vector4d(1.002, 0, 0, 0));
              }),
              HasSubstr("has norm 1.002"));
  EXPECT_THAT(InputErrorMessage([] {
                PoseFromTranslationQuaternion(Eigen::Vector3d(NAN, 0, 0),
                                              Eigen::Vector4d(1, 0, 0, 0));
              }),
              HasSubstr("non-finite"));
}

TEST(PoseHelpersTest, ValidatePoseAcceptsRotationsAndNamesEachProblemAfterWhere) {
  std::mt19937 rng(3);
  EXPECT_NO_THROW(ValidatePose(test::RandomPose(rng, M_PI, 2.0), "anything"));

  Eigen::Isometry3d non_finite = Eigen::Isometry3d::Identity();
  non_finite.translation().y() = INFINITY;
  EXPECT_THAT(InputErrorMessage([&] { ValidatePose(non_finite, "cam.csv:7: fMe"); }),
              AllOf(::testing::StartsWith("cam.csv:7: fMe: "), HasSubstr("non-finite")));

  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 1.01;
  EXPECT_THAT(InputErrorMessage([&] { ValidatePose(scaled, "here"); }),
              AllOf(::testing::StartsWith("here: "), HasSubstr("not orthonormal")));

  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation().z() = -1e200;
  EXPECT_THAT(InputErrorMessage([&] { ValidatePose(far, "here"); }),
              AllOf(::testing::StartsWith("here: "), HasSubstr("translation z: -1e+200 m is beyond")));
  far.translation().z() = -kMaxTranslationM;  // the bound itself: accepted
  EXPECT_NO_THROW(ValidatePose(far, "here"));

  Eigen::Isometry3d barely = Eigen::Isometry3d::Identity();
  barely.linear()(0, 1) = 1e-7;  // |R^T R - I| = 1e-7 <= 1e-6: accepted
  EXPECT_NO_THROW(ValidatePose(barely, "here"));

  Eigen::Isometry3d reflection = Eigen::Isometry3d::Identity();
  reflection.linear()(2, 2) = -1.0;
  EXPECT_THAT(InputErrorMessage([&] { ValidatePose(reflection, "here"); }),
              AllOf(::testing::StartsWith("here: "), HasSubstr("determinant -1")));

  Eigen::Isometry3d bad_bottom = Eigen::Isometry3d::Identity();
  bad_bottom.matrix()(3, 0) = 0.5;
  EXPECT_THAT(InputErrorMessage([&] { ValidatePose(bad_bottom, "here"); }),
              HasSubstr("bottom row"));
}

TEST(PoseHelpersTest, TranslationsBeyondTheBoundAreRefusedNamingTheAxis) {
  const Eigen::Vector4d identity(1, 0, 0, 0);
  EXPECT_NO_THROW(PoseFromTranslationQuaternion(Eigen::Vector3d(kMaxTranslationM, 0, 0), identity));
  EXPECT_TRUE(test::ThrowsInputErrorMentioning(
      [&] { PoseFromTranslationQuaternion(Eigen::Vector3d(0, 0, -1e155), identity); },
      "translation z: -1e+155 m is beyond the bound |translation| <= 1e+06 m"));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation().y() = 2e6;
  EXPECT_TRUE(test::ThrowsInputErrorMentioning([&] { ValidatePose(pose, "f.csv:3: fMe"); },
                                               "f.csv:3: fMe: translation y: 2e+06 m"));
  pose.translation().y() = -1e6;
  EXPECT_NO_THROW(ValidatePose(pose, "control"));
}

}  // namespace
}  // namespace eyeloop
