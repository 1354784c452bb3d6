#include "servo/twist_transform.h"

#include "core/rotation.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpVelocityTwistMatrix.h>

#include <random>
#include <vector>

namespace eyeloop::servo {
namespace {

using test::kEpsilon;
using test::MatricesNear;

std::vector<Eigen::Isometry3d> TestPoses() {
  std::mt19937 rng(7);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 10; ++i) poses.push_back(test::RandomPose(rng, 3.0, 0.5));
  return poses;
}

Vector6d TestTwist() {
  Vector6d twist;
  twist << 0.03, -0.05, 0.02, 0.2, -0.1, 0.35;
  return twist;
}

// The twist (v, w) of the motion aMb over unit time, to first order: (atb, thetau(aRb)).
Vector6d TwistOf(const Eigen::Isometry3d& aMb) {
  Vector6d twist;
  twist << aMb.translation(), eyeloop::RotationLog(aMb.linear());
  return twist;
}

TEST(TwistTransformTest, MatchesVispVelocityTwistMatrix) {
  for (const Eigen::Isometry3d& aMb : TestPoses()) {
    vpHomogeneousMatrix visp_aMb;
    for (unsigned i = 0; i < 4; ++i) {
      for (unsigned j = 0; j < 4; ++j) visp_aMb[i][j] = aMb.matrix()(i, j);
    }
    const vpVelocityTwistMatrix aVb(visp_aMb);
    Matrix6d expected;
    for (unsigned i = 0; i < 6; ++i) {
      for (unsigned j = 0; j < 6; ++j) expected(i, j) = aVb[i][j];
    }
    EXPECT_TRUE(MatricesNear(TwistTransform(aMb), expected, 8 * kEpsilon));
  }
}

// Frames a and b on one rigid body moving with b_twist. A point p of the body moves, in frame b's
// coordinates, at v_b + w_b x b_p; in frame a's at v_a + w_a x a_p. The two are one velocity.
TEST(TwistTransformTest, PointVelocityAgreesInBothFrames) {
  const Vector6d b_twist = TestTwist();
  for (const Eigen::Isometry3d& aMb : TestPoses()) {
    const Vector6d a_twist = TwistTransform(aMb) * b_twist;
    for (const Eigen::Vector3d& b_p :
         {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.3, -0.2, 0.5),
          Eigen::Vector3d(-1.0, 0.4, 0.1)}) {
      const Eigen::Vector3d a_p = aMb * b_p;
      const Eigen::Vector3d in_b = b_twist.head<3>() + b_twist.tail<3>().cross(b_p);
      const Eigen::Vector3d in_a = a_twist.head<3>() + a_twist.tail<3>().cross(a_p);
      EXPECT_TRUE(MatricesNear(in_a, aMb.linear() * in_b, 1e-15));
    }
  }
}

// The body's pose in a fixed world frame w: wMb(h) = wMb * exp(h b_twist), wMa(h) = wMb(h) * bMa.
// The twist of frame a, inv(wMa(0)) * wMa(h) over h, is aVb b_twist.
TEST(TwistTransformTest, MatchesFiniteDifferencesOfARigidMotion) {
  const Vector6d b_twist = TestTwist();
  const Eigen::Isometry3d wMb = TestPoses()[0];
  constexpr double h = 1e-6;
  for (const Eigen::Isometry3d& aMb : TestPoses()) {
    const Eigen::Isometry3d bMa = aMb.inverse();
    const auto wMa = [&](double time) {
      const Eigen::Isometry3d motion =
          test::Pose(eyeloop::RotationExp(time * b_twist.tail<3>()), time * b_twist.head<3>());
      return wMb * motion * bMa;
    };
    const Vector6d numeric =
        (TwistOf(wMa(0.0).inverse() * wMa(h)) - TwistOf(wMa(0.0).inverse() * wMa(-h))) / (2.0 * h);
    EXPECT_TRUE(MatricesNear(TwistTransform(aMb) * b_twist, numeric, 1e-8));
  }
}

TEST(TwistTransformTest, ComposesAndInvertsLikeThePoses) {
  const std::vector<Eigen::Isometry3d> poses = TestPoses();
  for (size_t i = 0; i + 1 < poses.size(); ++i) {
    const Eigen::Isometry3d& aMb = poses[i];
    const Eigen::Isometry3d& bMc = poses[i + 1];
    EXPECT_TRUE(
        MatricesNear(TwistTransform(aMb * bMc), TwistTransform(aMb) * TwistTransform(bMc), 1e-14));
    EXPECT_TRUE(MatricesNear(TwistTransform(aMb.inverse()) * TwistTransform(aMb),
                             Matrix6d::Identity(), 1e-14));
  }
}

// The flange moves by TwistTransform(eMc) * c_twist + MountDriftCompensation while the camera
// drifts on it by calib's model: the camera's own motion, by finite differences of
// fMe(tau) * eMc(tau), is c_twist.
TEST(TwistTransformTest, TheDriftCompensationLeavesTheCameraMovingAsCommanded) {
  const Vector6d c_twist = TestTwist();
  Vector6d drift;
  drift << 2e-4, -1e-4, 3e-4, 5e-4, 8e-4, -6e-4;
  const Eigen::Isometry3d fMe0 = TestPoses()[1];
  constexpr double h = 1e-6;
  for (const Eigen::Isometry3d& eMc0 : TestPoses()) {
    const Vector6d e_twist = TwistTransform(eMc0) * c_twist + MountDriftCompensation(eMc0, drift);
    const auto fMc = [&](double time) {
      const Eigen::Isometry3d flange =
          test::Pose(eyeloop::RotationExp(time * e_twist.tail<3>()), time * e_twist.head<3>());
      const Eigen::Isometry3d eMc =
          test::Pose(eyeloop::RotationExp(time * drift.tail<3>()) * eMc0.linear(),
                     eMc0.translation() + time * drift.head<3>());
      return fMe0 * flange * eMc;
    };
    const Vector6d numeric =
        (TwistOf(fMc(0.0).inverse() * fMc(h)) - TwistOf(fMc(0.0).inverse() * fMc(-h))) / (2.0 * h);
    EXPECT_TRUE(MatricesNear(c_twist, numeric, 1e-7));
  }
}

}  // namespace
}  // namespace eyeloop::servo
