#include "projection/homography.h"

#include "projection/projection_test_scene.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace eyeloop::projection {
namespace {

std::vector<Eigen::Vector2d> RandomPixels(std::mt19937& rng, int count) {
  std::uniform_real_distribution<double> u(0.0, 640.0);
  std::uniform_real_distribution<double> v(0.0, 480.0);
  std::vector<Eigen::Vector2d> pixels;
  for (int i = 0; i < count; ++i) pixels.push_back({u(rng), v(rng)});
  return pixels;
}

std::vector<Eigen::Vector2d> Map(const Eigen::Matrix3d& H,
                                 const std::vector<Eigen::Vector2d>& points) {
  std::vector<Eigen::Vector2d> mapped;
  for (const Eigen::Vector2d& p : points) mapped.push_back((H * p.homogeneous()).hnormalized());
  return mapped;
}

// A projective map of the image that keeps it finite: near identity plus a perspective row.
Eigen::Matrix3d RandomHomography(std::mt19937& rng) {
  std::uniform_real_distribution<double> small(-0.2, 0.2);
  Eigen::Matrix3d H;
  H << 1.0 + small(rng), small(rng), 50.0 * small(rng), small(rng), 1.0 + small(rng),
      50.0 * small(rng), 1e-4 * small(rng), 1e-4 * small(rng), 1.0;
  return H;
}

TEST(HomographyTest, RecoversAnExactHomography) {
  std::mt19937 rng(43);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d truth = RandomHomography(rng);
    const std::vector<Eigen::Vector2d> points1 = RandomPixels(rng, trial % 2 == 0 ? 4 : 30);
    const HomographyFit fit = FitHomography(points1, Map(truth, points1));
    ASSERT_TRUE(fit.determined) << fit.message;
    EXPECT_LE(fit.max_transfer_error, 1e-9);
    EXPECT_LE(test::ProjectiveDistance(fit.H, truth), 1e-9);
    EXPECT_NEAR(fit.H.norm(), 1.0, 1e-12);
  }
}

TEST(HomographyTest, AnAffinityStaysAffine) {
  std::mt19937 rng(47);
  Eigen::Matrix3d affinity = RandomHomography(rng);
  affinity.row(2) << 0.0, 0.0, 1.0;
  const std::vector<Eigen::Vector2d> points1 = RandomPixels(rng, 20);
  const HomographyFit fit = FitHomography(points1, Map(affinity, points1));
  ASSERT_TRUE(fit.determined);
  EXPECT_LE(std::abs(fit.H(2, 0)) + std::abs(fit.H(2, 1)), 1e-14 * std::abs(fit.H(2, 2)));
}

// Noise of 0.5 px per coordinate in image 2: the residual is of the order of the noise.
TEST(HomographyTest, NoisyCorrespondencesLeaveAResidualOfTheNoiseLevel) {
  std::mt19937 rng(53);
  std::normal_distribution<double> noise(0.0, 0.5);
  const Eigen::Matrix3d truth = RandomHomography(rng);
  const std::vector<Eigen::Vector2d> points1 = RandomPixels(rng, 200);
  std::vector<Eigen::Vector2d> points2 = Map(truth, points1);
  for (Eigen::Vector2d& p : points2) p += Eigen::Vector2d{noise(rng), noise(rng)};
  const HomographyFit fit = FitHomography(points1, points2);
  ASSERT_TRUE(fit.determined);
  // sqrt(2) * 0.5 px = 0.71 px expected for the transfer error of pure noise.
  EXPECT_GT(fit.rms_transfer_error, 0.55);
  EXPECT_LT(fit.rms_transfer_error, 0.8);
}

TEST(HomographyTest, UnrelatedPointsAreNotExplained) {
  std::mt19937 rng(59);
  const std::vector<Eigen::Vector2d> pixels1 = RandomPixels(rng, 20);
  const HomographyFit fit = FitHomography(pixels1, RandomPixels(rng, 20));
  ASSERT_TRUE(fit.determined);
  EXPECT_GT(fit.rms_transfer_error, 10.0);
}

TEST(HomographyTest, CollinearPointsDoNotDetermineAHomography) {
  std::vector<Eigen::Vector2d> points1;
  for (int i = 0; i < 10; ++i) points1.emplace_back(10.0 * i, 5.0 * i + 3.0);
  std::mt19937 rng(61);
  const HomographyFit fit = FitHomography(points1, Map(RandomHomography(rng), points1));
  EXPECT_FALSE(fit.determined);
  EXPECT_NE(fit.message.find("do not determine"), std::string::npos);
  EXPECT_EQ(fit.H.norm(), 0.0);
}

TEST(HomographyTest, TransferErrorIsInfiniteForPointsMappedToInfinity) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H.row(2) << 1.0, 0.0, -5.0;  // the line u = 5 goes to infinity
  const std::vector<double> errors =
      TransferErrors(H, {{5.0, 1.0}, {1.0, 1.0}}, {{0.0, 0.0}, {-0.25, -0.25}});
  EXPECT_EQ(errors[0], std::numeric_limits<double>::infinity());
  EXPECT_NEAR(errors[1], 0.0, 1e-15);
}

TEST(HomographyTest, BadInputThrows) {
  const std::vector<Eigen::Vector2d> three = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_THROW(FitHomography(three, three), InputError);
  std::vector<Eigen::Vector2d> four = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  EXPECT_THROW(FitHomography(four, three), InputError);
  std::vector<Eigen::Vector2d> not_finite = four;
  not_finite[2].x() = std::nan("");
  EXPECT_THROW(FitHomography(four, not_finite), InputError);
}

}  // namespace
}  // namespace eyeloop::projection
