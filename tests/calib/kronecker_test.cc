#include "calib/kronecker.h"

#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eyeloop::calib {
namespace {

using test::Pose;
using test::Rot;

using test::MatricesNear;
using test::PosesNear;

class KroneckerTest : public ::testing::Test {
 protected:
  KroneckerTest() : rng_(2024) {
    eMc_ = Pose(Rot(1.1, {0.3, -0.5, 0.8}), {0.05, -0.02, 0.11});
    fMo_ = Pose(Rot(2.0, {1, 1, 0}), {0.8, 0.1, -0.3});
  }
  std::vector<Station> Stations(const std::vector<Eigen::Isometry3d>& fMe) const {
    return test::StationsFromRobotPoses(fMe, eMc_, fMo_);
  }
  std::mt19937 rng_;
  Eigen::Isometry3d eMc_, fMo_;
};

TEST_F(KroneckerTest, GeneralMotionsRecoverEMcExactly) {
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 5; ++i) fMe.push_back(test::RandomPose(rng_, 1.0, 0.5));
  const HandEyeEstimate estimate = SolveLinear(Stations(fMe));
  ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  EXPECT_TRUE(PosesNear(estimate.eMc, eMc_, 1e-9, 1e-9));
  EXPECT_FALSE(estimate.decoupled);
  EXPECT_LT(estimate.rotation_residual_rms, 1e-9);
  EXPECT_LT(estimate.translation_residual_rms, 1e-9);
}

TEST_F(KroneckerTest, ThreeStationsSmallMotionsAreEnough) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  const std::vector<Eigen::Isometry3d> fMe = {
      start, start * Pose(Rot(0.02, {1, 0, 0}), {0.003, 0, 0}),
      start * Pose(Rot(0.02, {0, 1, 0}), {0, 0.002, 0.001})};
  const HandEyeEstimate estimate = SolveLinear(Stations(fMe));
  ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  EXPECT_TRUE(PosesNear(estimate.eMc, eMc_, 1e-9, 1e-9));
}

// Table 3.1, rotation x rotation: pure robot rotations give the decoupled solution.
TEST_F(KroneckerTest, PureRobotRotationsGiveTheDecoupledSolution) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> fMe = {start};
  for (const Eigen::Vector3d& axis :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 1, 1)}) {
    fMe.push_back(start * Pose(Rot(0.4, axis), Eigen::Vector3d::Zero()));
  }
  // Every motion is relative to `start`: consecutive and long pairs all have t_B = 0.
  const std::vector<Motion> motions = {MotionBetween(Stations(fMe), 0, 1),
                                       MotionBetween(Stations(fMe), 0, 2),
                                       MotionBetween(Stations(fMe), 0, 3)};
  const HandEyeEstimate estimate = SolveLinear(motions);
  ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  EXPECT_TRUE(estimate.decoupled);
  EXPECT_TRUE(PosesNear(estimate.eMc, eMc_, 1e-9, 1e-9));
}

// Table 3.1, one rotation axis with translations: cRe and cte = t_perp + alpha n.
TEST_F(KroneckerTest, SingleRotationAxisDeterminesTranslationUpToALine) {
  const Eigen::Vector3d axis_f(0, 0, 1);
  std::vector<Eigen::Isometry3d> fMe;
  const double angles[] = {0.0, 0.3, 0.3, 0.9, -0.2};
  const Eigen::Vector3d positions[] = {
      {0.5, 0, 0.4}, {0.5, 0.1, 0.4}, {0.6, 0.1, 0.3}, {0.4, 0.2, 0.5}, {0.45, -0.1, 0.4}};
  for (int i = 0; i < 5; ++i) fMe.push_back(Pose(Rot(angles[i], axis_f), positions[i]));
  const HandEyeEstimate estimate = SolveLinear(Stations(fMe));
  ASSERT_EQ(estimate.observability, Observability::kTranslationUpToLine) << estimate.message;
  ASSERT_TRUE(estimate.free_translation_axis.has_value());
  EXPECT_TRUE(MatricesNear(estimate.eMc.linear(), eMc_.linear(), 1e-9));
  // The rotation axis in the end-effector frame is z (the robot rotates about its own z).
  EXPECT_NEAR(std::abs(estimate.free_translation_axis->dot(Eigen::Vector3d::UnitZ())), 1.0, 1e-9);
  // t_perp is the truth minus its component along the axis, in the end-effector frame.
  const Eigen::Vector3d n = *estimate.free_translation_axis;
  const Eigen::Vector3d truth_perp = eMc_.translation() - n * n.dot(eMc_.translation());
  EXPECT_TRUE(MatricesNear(estimate.eMc.translation(), truth_perp, 1e-9));
}

TEST_F(KroneckerTest, SingleRotationAxisWithCommonScale) {
  std::vector<Eigen::Isometry3d> fMe;
  const double angles[] = {0.0, 0.3, 0.3, 0.9, -0.2};
  const Eigen::Vector3d positions[] = {
      {0.5, 0, 0.4}, {0.5, 0.1, 0.4}, {0.6, 0.1, 0.3}, {0.4, 0.2, 0.5}, {0.45, -0.1, 0.4}};
  for (int i = 0; i < 5; ++i) fMe.push_back(Pose(Rot(angles[i], {0, 0, 1}), positions[i]));
  std::vector<Station> stations = Stations(fMe);
  for (Station& station : stations) station.cMo.translation() *= 0.25;
  LinearOptions options;
  options.scale = ScaleModel::kCommon;
  const HandEyeEstimate estimate = SolveLinear(stations, options);
  ASSERT_EQ(estimate.observability, Observability::kTranslationUpToLine) << estimate.message;
  EXPECT_TRUE(MatricesNear(estimate.eMc.linear(), eMc_.linear(), 1e-9));
  ASSERT_TRUE(estimate.scale.has_value());
  EXPECT_NEAR(*estimate.scale, 4.0, 1e-9);
}

// Table 3.1, translation x translation: cRe only.
TEST_F(KroneckerTest, PureTranslationsDetermineTheRotationOnly) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> fMe = {start};
  fMe.push_back(start * Pose(Eigen::Matrix3d::Identity(), {0.1, 0, 0}));
  fMe.push_back(start * Pose(Eigen::Matrix3d::Identity(), {0.1, 0.1, 0}));
  fMe.push_back(start * Pose(Eigen::Matrix3d::Identity(), {0, 0.1, 0.05}));
  const HandEyeEstimate estimate = SolveLinear(Stations(fMe));
  ASSERT_EQ(estimate.observability, Observability::kRotationOnly) << estimate.message;
  EXPECT_TRUE(MatricesNear(estimate.eMc.linear(), eMc_.linear(), 1e-9));
  EXPECT_TRUE(estimate.IsRotationUsable());
  EXPECT_FALSE(estimate.IsTranslationUsable());
}

TEST_F(KroneckerTest, TranslationsAlongOneLineDetermineNothing) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 4; ++i)
    fMe.push_back(start * Pose(Eigen::Matrix3d::Identity(), {0.05 * i, 0, 0}));
  const HandEyeEstimate estimate = SolveLinear(Stations(fMe));
  EXPECT_EQ(estimate.observability, Observability::kUnobservable);
  EXPECT_FALSE(estimate.message.empty());
}

TEST_F(KroneckerTest, NoMotionDeterminesNothing) {
  const std::vector<Eigen::Isometry3d> fMe(4, test::RandomPose(rng_, 1.0, 0.5));
  const HandEyeEstimate estimate = SolveLinear(Stations(fMe));
  EXPECT_EQ(estimate.observability, Observability::kUnobservable);
  EXPECT_EQ(SolveLinear(std::vector<Motion>{}).observability, Observability::kUnobservable);
}

TEST_F(KroneckerTest, PureRotationsAboutOneAxisDetermineNothing) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 4; ++i)
    fMe.push_back(start * Pose(Rot(0.2 * i, {0, 0, 1}), Eigen::Vector3d::Zero()));
  const HandEyeEstimate estimate = SolveLinear(Stations(fMe));
  EXPECT_EQ(estimate.observability, Observability::kUnobservable) << estimate.message;
}

std::vector<Station> ScaleCameraTranslations(std::vector<Station> stations, double factor) {
  for (Station& station : stations) station.cMo.translation() *= factor;
  return stations;
}

// Chapter 4, eq. 4.3: camera translations known up to one common factor.
TEST_F(KroneckerTest, CommonScaleRecoveredWithEMc) {
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 6; ++i) fMe.push_back(test::RandomPose(rng_, 1.0, 0.5));
  const double lambda = 2.5;  // metric = lambda * reconstructed
  LinearOptions options;
  options.scale = ScaleModel::kCommon;
  const HandEyeEstimate estimate =
      SolveLinear(ScaleCameraTranslations(Stations(fMe), 1.0 / lambda), options);
  ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  ASSERT_TRUE(estimate.scale.has_value());
  EXPECT_NEAR(*estimate.scale, lambda, 1e-9);
  EXPECT_TRUE(PosesNear(estimate.eMc, eMc_, 1e-9, 1e-9));
}

// Eq. 4.4: one factor per motion.
TEST_F(KroneckerTest, PerMotionScalesRecoveredWithEMc) {
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 6; ++i) fMe.push_back(test::RandomPose(rng_, 1.0, 0.5));
  std::vector<Motion> motions = MotionsFromStations(Stations(fMe), PairSelection::kConsecutive);
  std::vector<double> lambdas;
  for (size_t k = 0; k < motions.size(); ++k) {
    lambdas.push_back(0.5 + 0.3 * k);
    motions[k].A.translation() /= lambdas.back();
  }
  LinearOptions options;
  options.scale = ScaleModel::kPerMotion;
  const HandEyeEstimate estimate = SolveLinear(motions, options);
  ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  ASSERT_EQ(estimate.scales.size(), lambdas.size());
  for (size_t k = 0; k < lambdas.size(); ++k) EXPECT_NEAR(estimate.scales[k], lambdas[k], 1e-9);
  EXPECT_TRUE(PosesNear(estimate.eMc, eMc_, 1e-9, 1e-9));
}

// RR-3507 4.2: with pure robot rotations the scale is unobservable; the rotation is still right.
TEST_F(KroneckerTest, PureRobotRotationsLeaveTheScaleUnobservable) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> fMe = {start};
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)}) {
    fMe.push_back(start * Pose(Rot(0.4, axis), Eigen::Vector3d::Zero()));
  }
  const auto stations = ScaleCameraTranslations(Stations(fMe), 0.3);
  const std::vector<Motion> motions = {MotionBetween(stations, 0, 1),
                                       MotionBetween(stations, 0, 2)};
  for (ScaleModel model : {ScaleModel::kCommon, ScaleModel::kPerMotion}) {
    LinearOptions options;
    options.scale = model;
    const HandEyeEstimate estimate = SolveLinear(motions, options);
    EXPECT_FALSE(estimate.scale_observable);
    EXPECT_FALSE(estimate.scale.has_value());
    EXPECT_TRUE(estimate.scales.empty());
    EXPECT_EQ(estimate.observability, Observability::kRotationOnly) << estimate.message;
    EXPECT_TRUE(MatricesNear(estimate.eMc.linear(), eMc_.linear(), 1e-9));
    EXPECT_NE(estimate.message.find("scale"), std::string::npos);
  }
}

TEST_F(KroneckerTest, PureTranslationsWithCommonScaleGiveRotationAndScale) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> fMe = {start};
  fMe.push_back(start * Pose(Eigen::Matrix3d::Identity(), {0.1, 0, 0}));
  fMe.push_back(start * Pose(Eigen::Matrix3d::Identity(), {0.1, 0.1, 0}));
  LinearOptions options;
  options.scale = ScaleModel::kCommon;
  const HandEyeEstimate estimate =
      SolveLinear(ScaleCameraTranslations(Stations(fMe), 0.5), options);
  ASSERT_EQ(estimate.observability, Observability::kRotationOnly) << estimate.message;
  EXPECT_TRUE(MatricesNear(estimate.eMc.linear(), eMc_.linear(), 1e-9));
  ASSERT_TRUE(estimate.scale.has_value());
  EXPECT_NEAR(*estimate.scale, 2.0, 1e-9);
}

// With pose noise the verdicts must hold: a single robot axis stays up to a line, however the
// noise spreads the cameras' axes, and general motions stay full.
TEST_F(KroneckerTest, VerdictsHoldUnderNoise) {
  std::normal_distribution<double> noise(0.0, 1e-3);
  const auto perturb = [&](std::vector<Station> stations) {
    for (Station& station : stations) {
      station.cMo.linear() =
          station.cMo.linear() *
          Rot(std::abs(noise(rng_)), Eigen::Vector3d{noise(rng_), noise(rng_), noise(rng_)});
      station.cMo.translation() += Eigen::Vector3d{noise(rng_), noise(rng_), noise(rng_)};
    }
    return stations;
  };
  int single_axis_right = 0, general_right = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Isometry3d> planar, general;
    for (int i = 0; i < 8; ++i) {
      planar.push_back(Pose(Rot(0.4 * (i % 3) - 0.3 * (i % 2), {0, 0, 1}),
                            {0.5 + 0.05 * i, 0.1 * (i % 3), 0.4}));
      general.push_back(test::RandomPose(rng_, 0.8, 0.5));
    }
    const HandEyeEstimate planar_estimate = SolveLinear(perturb(Stations(planar)));
    const HandEyeEstimate general_estimate = SolveLinear(perturb(Stations(general)));
    single_axis_right += planar_estimate.observability == Observability::kTranslationUpToLine;
    general_right += general_estimate.observability == Observability::kFull &&
                     PosesNear(general_estimate.eMc, eMc_, 0.02, 0.02);
  }
  EXPECT_EQ(single_axis_right, 20);
  EXPECT_EQ(general_right, 20);
}

TEST(KroneckerHelpersTest, PropositionTwoScalesAKernelVectorToARotation) {
  const Eigen::Matrix3d R = Rot(0.7, {1, 2, 3});
  Eigen::Matrix<double, 9, 1> v;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) v(3 * i + j) = -2.0 * R(i, j);  // row-major vec, scaled by -2
  }
  EXPECT_TRUE(MatricesNear(RotationFromKernelVector(v), R, 1e-12));
}

TEST(KroneckerHelpersTest, InvariantNoiseIsZeroForExactMotions) {
  std::mt19937 rng(3);
  const Eigen::Isometry3d X = test::RandomPose(rng, 2.0, 0.3);
  std::vector<Motion> motions(3);
  for (Motion& motion : motions) {
    motion.B = test::RandomPose(rng, 1.0, 0.3);
    motion.A = X * motion.B * X.inverse();
  }
  EXPECT_LT(RotationNoiseFromInvariants(motions), 1e-12);
}

}  // namespace
}  // namespace eyeloop::calib
