// The rigidity gate on camera motions: the camera must turn by the robot's angle, within the
// motion's own uncertainty.
#include "autocalib/motion_gate.h"

#include "core/rotation.h"
#include "core/units.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eyeloop::autocalib {
namespace {

calib::Motion MotionTurning(double camera_deg, double robot_deg) {
  calib::Motion motion;
  motion.A.linear() = RotationExp(Eigen::Vector3d(0.0, 0.0, camera_deg * kDegree));
  motion.B.linear() = RotationExp(Eigen::Vector3d(robot_deg * kDegree, 0.0, 0.0));
  return motion;
}

TEST(MotionGateTest, EqualAnglesAboutAnyAxesPass) {
  EXPECT_FALSE(RotationAngleMismatch(MotionTurning(12.0, 12.0), 0.0));
  // Within 4 sigmas plus the 0.1 deg floor: 0.45 deg apart with a 0.1 deg sigma.
  EXPECT_FALSE(RotationAngleMismatch(MotionTurning(12.45, 12.0), 0.1 * kDegree));
}

TEST(MotionGateTest, ACameraTurningOtherwiseThanTheRobotIsRefusedWithTheFigures) {
  const auto why = RotationAngleMismatch(MotionTurning(16.0, 12.0), 0.1 * kDegree);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("the camera turns 16.00 deg, the robot 12.00 deg"), std::string::npos)
      << *why;
  EXPECT_NE(why->find("4.00 deg apart"), std::string::npos) << *why;
  // Beyond its own uncertainty only: the same motion with a 1 deg sigma passes.
  EXPECT_FALSE(RotationAngleMismatch(MotionTurning(16.0, 12.0), 1.0 * kDegree));
  // No uncertainty at all: the floor alone.
  EXPECT_TRUE(RotationAngleMismatch(MotionTurning(12.2, 12.0), 0.0));
}

TEST(MotionGateTest, AChainedMotionsAngleSigmaComesFromItsTwoCamerasRotationBlocks) {
  SceneReconstruction::CameraCovariance cameras;
  cameras.images = {0, 1};
  cameras.covariance = Eigen::MatrixXd::Zero(12, 12);
  const double s = 1e-3;
  // Camera 0 rotates with sigma s about z only, camera 1 with sigma 2 s about z, uncorrelated:
  // a motion about z has an angle sigma sqrt(5) s, one about x none.
  cameras.covariance(5, 5) = s * s;
  cameras.covariance(11, 11) = 4.0 * s * s;
  Eigen::Isometry3d about_z = Eigen::Isometry3d::Identity();
  about_z.linear() = RotationExp(Eigen::Vector3d(0.0, 0.0, 0.3));
  EXPECT_NEAR(ChainedAngleSigma(cameras, 0, 1, about_z), std::sqrt(5.0) * s, 1e-12);
  Eigen::Isometry3d about_x = Eigen::Isometry3d::Identity();
  about_x.linear() = RotationExp(Eigen::Vector3d(0.3, 0.0, 0.0));
  EXPECT_NEAR(ChainedAngleSigma(cameras, 0, 1, about_x), 0.0, 1e-12);
  // Perfectly correlated errors cancel in the relative rotation.
  cameras.covariance(11, 11) = s * s;
  cameras.covariance(5, 11) = cameras.covariance(11, 5) = s * s;
  EXPECT_NEAR(ChainedAngleSigma(cameras, 0, 1, about_z), 0.0, 1e-12);
  EXPECT_TRUE(std::isinf(ChainedAngleSigma(cameras, 0, 1, Eigen::Isometry3d::Identity())));
}

TEST(MotionGateTest, ATwoViewMotionsAngleSigmaFallsWithItsInliers) {
  const double hundred = TwoViewAngleSigma(100, 0.5, 600.0);
  EXPECT_NEAR(hundred, 10.0 * 0.5 / 600.0 / 10.0, 1e-15);
  EXPECT_NEAR(TwoViewAngleSigma(400, 0.5, 600.0), hundred / 2.0, 1e-15);
  EXPECT_TRUE(std::isinf(TwoViewAngleSigma(0, 0.5, 600.0)));
}

// A = X B inv(X) for a rigid X, its translation in units of 0.2 m: at the right scale it moves
// along its axis as far as the robot; moved along the axis by 5 mm it does not.
TEST(MotionGateTest, TheScrewPitchAtTheMotionsScaleMustBeTheRobots) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = RotationExp(Eigen::Vector3d(0.2, -1.4, 0.3));
  X.translation() = Eigen::Vector3d(0.03, -0.05, 0.09);
  calib::Motion motion;
  motion.B.linear() = RotationExp(Eigen::Vector3d(0.1, 0.25, -0.05));
  motion.B.translation() = Eigen::Vector3d(0.04, 0.02, 0.03);
  motion.A = X * motion.B * X.inverse();
  const double scale = 0.2;
  motion.A.translation() /= scale;
  const double sigma = 0.05 * kDegree;
  EXPECT_FALSE(ScrewPitchMismatch(motion, scale, sigma));
  calib::Motion moved = motion;
  moved.A.translation() += 0.005 / scale * Eigen::AngleAxisd(moved.A.linear()).axis();
  const auto why = ScrewPitchMismatch(moved, scale, sigma);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("along its rotation axis"), std::string::npos) << *why;
  // Too small a rotation has no axis to judge by.
  calib::Motion small = moved;
  small.B.linear() = RotationExp(Eigen::Vector3d(0.01, 0.0, 0.0));
  small.A.linear() = X.linear() * small.B.linear() * X.linear().transpose();
  EXPECT_FALSE(ScrewPitchMismatch(small, scale, sigma));
}

}  // namespace
}  // namespace eyeloop::autocalib
