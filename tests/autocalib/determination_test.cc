// The per-component verdict of a target-free calibration: from the covariance, with the true
// reason when a component is not determined.
#include "autocalib/determination.h"

#include "core/rotation.h"
#include "core/units.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace eyeloop::autocalib {
namespace {

calib::Motion RobotMotion(const Eigen::Vector3d& rotation_vector, const Eigen::Vector3d& t) {
  calib::Motion motion;
  motion.B.linear() = RotationExp(rotation_vector);
  motion.B.translation() = t;
  motion.A = motion.B;
  return motion;
}

std::vector<calib::Motion> GeneralMotions() {
  return {RobotMotion({0.3, 0.0, 0.1}, {0.05, 0.0, 0.0}),
          RobotMotion({0.0, 0.3, -0.1}, {0.0, 0.04, 0.01}),
          RobotMotion({-0.2, 0.2, 0.2}, {0.02, -0.03, 0.0}),
          RobotMotion({0.1, -0.3, 0.0}, {-0.04, 0.0, 0.02})};
}

// An estimate that claims everything, with one-sigma bounds of `rotation_deg` and
// `translation_mm` per axis.
calib::HandEyeEstimate FullEstimate(double rotation_deg, double translation_mm) {
  calib::HandEyeEstimate estimate;
  estimate.observability = calib::Observability::kFull;
  estimate.eMc.translation() = Eigen::Vector3d(0.05, 0.02, 0.09);
  estimate.scale = 0.13;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  covariance.diagonal().head<3>().setConstant(std::pow(1e-3 * translation_mm, 2));
  covariance.diagonal().tail<3>().setConstant(std::pow(rotation_deg * kDegree, 2));
  estimate.covariance = covariance;
  return estimate;
}

// The verdicts on `estimate` for the general motions, one segment, lambda's relative sigma
// `scale_sigma`.
ComponentVerdicts Decide(double scale_sigma, calib::HandEyeEstimate* estimate,
                         const DeterminationOptions& options = {}, int segments = 1) {
  return DecideComponents(options, SummarizeRobotMotions(GeneralMotions()), segments, scale_sigma,
                          estimate);
}

TEST(DeterminationTest, TheSummaryMeasuresAnglesAxesAndTranslations) {
  const RobotMotionSummary general = SummarizeRobotMotions(GeneralMotions());
  EXPECT_EQ(general.motions, 4);
  EXPECT_GT(general.axis_spread, 0.5);
  EXPECT_NEAR(general.largest_translation_m, 0.05, 1e-12);
  const RobotMotionSummary one_axis = SummarizeRobotMotions(
      {RobotMotion({0.0, 0.0, 0.3}, {0.01, 0.0, 0.0}), RobotMotion({0.0, 0.01, -0.4}, {0, 0, 0})});
  EXPECT_LT(one_axis.axis_spread, 0.05);
  EXPECT_NEAR(one_axis.largest_angle_rad, std::hypot(0.01, 0.4), 1e-12);
}

TEST(DeterminationTest, TheReasonIsWhatIsWeakAndOnlyThat) {
  // A robot that translates is never said to only rotate.
  const std::string one_axis =
      WeakestPoints(SummarizeRobotMotions({RobotMotion({0, 0, 0.3}, {0.1, 0, 0}),
                                           RobotMotion({0, 0, -0.3}, {0, 0.1, 0}),
                                           RobotMotion({0, 0, 0.2}, {0, 0, 0.1})}),
                    1, true);
  EXPECT_NE(one_axis.find("one dominant rotation axis"), std::string::npos) << one_axis;
  EXPECT_EQ(one_axis.find("only rotates"), std::string::npos) << one_axis;
  const std::string pure_rotations =
      WeakestPoints(SummarizeRobotMotions({RobotMotion({0.3, 0, 0}, {0, 0, 0}),
                                           RobotMotion({0, 0.3, 0}, {0, 0, 0}),
                                           RobotMotion({0, 0, 0.3}, {0, 0, 0})}),
                    1, true);
  EXPECT_NE(pure_rotations.find("the robot only rotates"), std::string::npos) << pure_rotations;
  const std::string small =
      WeakestPoints(SummarizeRobotMotions({RobotMotion({0.01, 0, 0}, {0.01, 0, 0}),
                                           RobotMotion({0, 0.02, 0}, {0, 0.01, 0})}),
                    3, true);
  EXPECT_NE(small.find("few motions (2)"), std::string::npos) << small;
  EXPECT_NE(small.find("small rotations (the largest 1.15 deg)"), std::string::npos) << small;
  EXPECT_NE(small.find("a broken chain (3 segments"), std::string::npos) << small;
  // Nothing weak in the robot's motions: then it is the images.
  const std::string images = WeakestPoints(SummarizeRobotMotions(GeneralMotions()), 1, true);
  EXPECT_NE(images.find("the camera motions from the images"), std::string::npos) << images;
}

TEST(DeterminationTest, AWellDeterminedEstimateIsClaimedWhole) {
  calib::HandEyeEstimate estimate = FullEstimate(0.1, 1.0);
  const ComponentVerdicts verdicts = Decide(0.002, &estimate);
  EXPECT_TRUE(verdicts.rotation.determined);
  EXPECT_TRUE(verdicts.translation.determined);
  EXPECT_TRUE(verdicts.scale.determined);
  EXPECT_NEAR(verdicts.rotation.sigma, 0.1 * kDegree, 1e-12);
  EXPECT_NEAR(verdicts.translation.sigma, 1e-3, 1e-12);
  EXPECT_EQ(estimate.observability, calib::Observability::kFull);
  EXPECT_TRUE(estimate.scale);
}

TEST(DeterminationTest, AWideRotationIsNotDeterminedAndNeitherIsAnythingElse) {
  calib::HandEyeEstimate estimate = FullEstimate(0.8, 1.0);
  const ComponentVerdicts verdicts = Decide(0.002, &estimate);
  EXPECT_FALSE(verdicts.rotation.determined);
  EXPECT_NE(verdicts.rotation.reason.find("0.800 deg is above 0.500 deg"), std::string::npos)
      << verdicts.rotation.reason;
  EXPECT_FALSE(verdicts.translation.determined);
  EXPECT_FALSE(verdicts.scale.determined);
  EXPECT_EQ(estimate.observability, calib::Observability::kUnobservable);
  EXPECT_FALSE(estimate.scale);
  EXPECT_NE(estimate.message.find("the rotation is not determined"), std::string::npos);
}

TEST(DeterminationTest, AWideTranslationLeavesTheRotationAndSaysWhy) {
  calib::HandEyeEstimate estimate = FullEstimate(0.1, 8.0);
  const ComponentVerdicts verdicts = Decide(0.002, &estimate);
  EXPECT_TRUE(verdicts.rotation.determined);
  EXPECT_FALSE(verdicts.translation.determined);
  EXPECT_NE(verdicts.translation.reason.find("8.00 mm is above 5.00 mm"), std::string::npos)
      << verdicts.translation.reason;
  EXPECT_EQ(estimate.observability, calib::Observability::kRotationOnly);
  EXPECT_TRUE(estimate.eMc.translation().isZero());
  // The options set the thresholds.
  calib::HandEyeEstimate lenient = FullEstimate(0.1, 8.0);
  DeterminationOptions options;
  options.max_translation_sigma_m = 0.01;
  EXPECT_TRUE(Decide(0.002, &lenient, options).translation.determined);
}

TEST(DeterminationTest, AnUncertainScaleIsLeftOutWithItsSigma) {
  calib::HandEyeEstimate estimate = FullEstimate(0.1, 1.0);
  const ComponentVerdicts verdicts = Decide(0.03, &estimate);
  EXPECT_TRUE(verdicts.translation.determined);
  EXPECT_FALSE(verdicts.scale.determined);
  EXPECT_NE(verdicts.scale.reason.find("3.00 % is above 1.00 %"), std::string::npos)
      << verdicts.scale.reason;
  EXPECT_FALSE(estimate.scale);
}

TEST(DeterminationTest, NoCovarianceIsNoClaim) {
  calib::HandEyeEstimate estimate = FullEstimate(0.1, 1.0);
  estimate.covariance.reset();
  const ComponentVerdicts verdicts = Decide(0.002, &estimate);
  EXPECT_FALSE(verdicts.rotation.determined);
  EXPECT_NE(verdicts.rotation.reason.find("no covariance"), std::string::npos);
  EXPECT_EQ(estimate.observability, calib::Observability::kUnobservable);
}

TEST(DeterminationTest, PerMotionScalesAreNoSingleLambda) {
  calib::HandEyeEstimate estimate = FullEstimate(0.1, 1.0);
  estimate.scale.reset();
  estimate.scales = {0.1, 0.2};
  const ComponentVerdicts verdicts = Decide(INFINITY, &estimate, {}, 2);
  EXPECT_TRUE(verdicts.translation.determined);
  EXPECT_FALSE(verdicts.scale.determined);
  EXPECT_NE(verdicts.scale.reason.find("one scale per motion"), std::string::npos);
}

// About one axis with every translation across it, (Rot(n, pi) X, -lambda) fits as well as
// (X, lambda): a negative lambda is that mirror, 180 deg off.
TEST(DeterminationTest, ANegativeScaleIsAMirrorSolutionAndNothingIsDetermined) {
  calib::HandEyeEstimate estimate = FullEstimate(0.05, 1.0);
  estimate.scale = -0.13;
  const ComponentVerdicts verdicts = Decide(-0.0005, &estimate);
  EXPECT_FALSE(verdicts.rotation.determined);
  EXPECT_NE(verdicts.rotation.reason.find("mirror"), std::string::npos) << verdicts.rotation.reason;
  EXPECT_FALSE(verdicts.translation.determined);
  EXPECT_FALSE(verdicts.scale.determined);
  EXPECT_EQ(estimate.observability, calib::Observability::kUnobservable);
  EXPECT_FALSE(estimate.scale);
}

TEST(DeterminationTest, OneAxisWithoutAPreciseScaleLeavesTheRotationUndetermined) {
  calib::HandEyeEstimate estimate = FullEstimate(0.05, 1.0);
  estimate.observability = calib::Observability::kTranslationUpToLine;
  const ComponentVerdicts verdicts = Decide(0.05, &estimate);
  EXPECT_FALSE(verdicts.rotation.determined);
  EXPECT_NE(verdicts.rotation.reason.find("one axis"), std::string::npos)
      << verdicts.rotation.reason;
  // With a precise lambda the rotation stands (the translation stays up to a line).
  calib::HandEyeEstimate precise = FullEstimate(0.05, 1.0);
  precise.observability = calib::Observability::kTranslationUpToLine;
  const ComponentVerdicts kept = Decide(0.002, &precise);
  EXPECT_TRUE(kept.rotation.determined);
  EXPECT_FALSE(kept.translation.determined);
}

TEST(DeterminationTest, ANegativeOrNanSigmaIsNoBound) {
  for (const double sigma : {-0.01, std::nan("")}) {
    calib::HandEyeEstimate estimate = FullEstimate(0.05, 1.0);
    EXPECT_FALSE(Decide(sigma, &estimate).scale.determined) << sigma;
  }
}

// A solver leaves zero where it determined nothing, and NaN where it failed: neither is a bound.
TEST(DeterminationTest, AZeroOrNonFiniteCovarianceBlockIsNoBound) {
  calib::HandEyeEstimate zero_translation = FullEstimate(0.1, 1.0);
  zero_translation.covariance->block<3, 3>(0, 0).setZero();
  const ComponentVerdicts kept = Decide(0.002, &zero_translation);
  EXPECT_TRUE(kept.rotation.determined);
  EXPECT_FALSE(kept.translation.determined);
  for (const double bad : {0.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    calib::HandEyeEstimate estimate = FullEstimate(0.1, 1.0);
    estimate.covariance->block<3, 3>(3, 3).setConstant(bad);
    const ComponentVerdicts verdicts = Decide(0.002, &estimate);
    EXPECT_FALSE(verdicts.rotation.determined) << bad;
    EXPECT_FALSE(verdicts.translation.determined) << bad;
    EXPECT_EQ(estimate.observability, calib::Observability::kUnobservable) << bad;
  }
}

}  // namespace
}  // namespace eyeloop::autocalib
