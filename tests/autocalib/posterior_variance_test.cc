// The a posteriori variance factor of a hand-eye fit: about 1 when the camera poses scatter as
// their covariance says, the square of the excess when they scatter more.
#include "autocalib/posterior_variance.h"

#include "autocalib/bundle_adjustment.h"
#include "core/rotation.h"

#include <gtest/gtest.h>

#include <random>

namespace eyeloop::autocalib {
namespace {

struct Segment {
  std::vector<Eigen::Isometry3d> fMe;
  std::vector<std::optional<Eigen::Isometry3d>> cMw;
  SceneReconstruction::CameraCovariance cameras;
  std::vector<int> inliers;
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();
};

// `count` stations whose camera poses (metres: lambda 1) carry independent noise of
// `scatter` times the covariance they are given (1 mm and 1 mrad per axis), no cross terms.
Segment NoisySegment(int count, double scatter, std::uint32_t seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> gaussian;
  Segment segment;
  segment.eMc.linear() = RotationExp(Eigen::Vector3d(0.1, -0.2, 1.5));
  segment.eMc.translation() = Eigen::Vector3d(0.03, -0.02, 0.08);
  Eigen::Isometry3d fMw = Eigen::Isometry3d::Identity();
  fMw.translation() = Eigen::Vector3d(0.7, 0.0, 0.0);
  const double sigma = 1e-3;
  segment.cameras.covariance = Eigen::MatrixXd::Identity(6 * count, 6 * count) * sigma * sigma;
  for (int i = 0; i < count; ++i) {
    Eigen::Isometry3d fMe = Eigen::Isometry3d::Identity();
    fMe.linear() =
        RotationExp(Eigen::Vector3d(0.3 * std::sin(i), 0.3 * std::cos(1.3 * i), 0.2 * i));
    fMe.translation() = Eigen::Vector3d(0.3 + 0.05 * std::cos(i), 0.05 * std::sin(2 * i), 0.4);
    Eigen::Matrix<double, 6, 1> delta;
    for (int d = 0; d < 6; ++d) delta[d] = scatter * sigma * gaussian(random);
    segment.fMe.push_back(fMe);
    segment.cMw.push_back(PerturbPose(delta) * (fMe * segment.eMc).inverse() * fMw);
    segment.cameras.images.push_back(i);
    segment.inliers.push_back(i);
  }
  return segment;
}

std::optional<PosteriorVariance> FactorOf(const Segment& segment, double lambda = 1.0) {
  PosteriorVarianceOptions options;
  options.floor_translation_m = options.floor_rotation_rad = 1e-9;
  return HandEyePosteriorVariance(segment.fMe, segment.cMw, segment.cameras, segment.inliers,
                                  segment.eMc, lambda, options);
}

// The same segment in units of 0.2 m (its translations and their sigmas divided by 0.2), told
// lambda = 0.2: the same factor.
TEST(PosteriorVarianceTest, TheReconstructionsUnitIsTakenOutByLambda) {
  const Segment metric = NoisySegment(41, 1.0, 5);
  Segment scaled = metric;
  const double lambda = 0.2;
  for (std::optional<Eigen::Isometry3d>& cMw : scaled.cMw) cMw->translation() /= lambda;
  for (int block = 0; block < 41; ++block) {
    for (int other = 0; other < 41; ++other) {
      scaled.cameras.covariance.block<3, 3>(6 * block, 6 * other) /= lambda * lambda;
    }
  }
  EXPECT_NEAR(FactorOf(scaled, lambda)->factor, FactorOf(metric)->factor, 1e-6);
  EXPECT_GT(FactorOf(scaled, 1.0)->factor, 10.0 * FactorOf(metric)->factor);
}

TEST(PosteriorVarianceTest, PosesThatScatterAsTheirCovarianceSaysGiveAFactorNearOne) {
  const auto posterior = FactorOf(NoisySegment(201, 1.0, 1));
  ASSERT_TRUE(posterior);
  EXPECT_EQ(posterior->motions, 201 * 200 / 2);
  EXPECT_NEAR(posterior->factor, 1.0, 0.2);
}

TEST(PosteriorVarianceTest, PosesThatScatterThreeTimesMoreGiveAboutNine) {
  const auto posterior = FactorOf(NoisySegment(201, 3.0, 2));
  ASSERT_TRUE(posterior);
  EXPECT_NEAR(posterior->factor, 9.0, 1.8);
}

TEST(PosteriorVarianceTest, OnlyMotionsBetweenInliersCountAndTooFewGiveNothing) {
  Segment segment = NoisySegment(5, 1.0, 3);
  segment.inliers = {1, 3};  // the pair 1-3 only
  EXPECT_FALSE(FactorOf(segment));
  segment.inliers = {0, 2, 4};
  const auto posterior = FactorOf(segment);
  ASSERT_TRUE(posterior);
  EXPECT_EQ(posterior->motions, 3);
}

// A 2.9 deg error of eMc leaves residuals of about a tenth of the motions' 0.3 rad: several
// times the poses' 1 mrad.
TEST(PosteriorVarianceTest, AWrongHandEyeShowsAsALargeFactor) {
  Segment segment = NoisySegment(41, 1.0, 4);
  segment.eMc = segment.eMc * Eigen::Isometry3d(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  const auto posterior = FactorOf(segment);
  ASSERT_TRUE(posterior);
  EXPECT_GT(posterior->factor, 5.0);
}

}  // namespace
}  // namespace eyeloop::autocalib
