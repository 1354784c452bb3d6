#include "autocalib/triangulation.h"

#include "core/input_error.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace eyeloop::autocalib {
namespace {

using test::MatricesNear;
using test::Pose;
using test::Rot;

constexpr double kFocalPx = 600.0;

// The pose cMw of a camera at centre w_c (in w) looking at w_target, rolled by `roll` rad about
// its optical axis.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& w_c, const Eigen::Vector3d& w_target, double roll) {
  const Eigen::Vector3d z = (w_target - w_c).normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z);
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x = Rot(roll, z) * x.normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d wRc;
  wRc << x, y, z;
  return Pose(wRc, w_c).inverse();
}

Eigen::Vector2d Project(const Eigen::Isometry3d& cMw, const Eigen::Vector3d& w_p) {
  const Eigen::Vector3d c_p = cMw * w_p;
  return c_p.head<2>() / c_p.z();
}

// Views of w_p from `count` random centres within `spread` m of the origin, all looking at it.
std::vector<Eigen::Isometry3d> RandomViews(std::mt19937& rng, const Eigen::Vector3d& w_p, int count,
                                           double spread) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<Eigen::Isometry3d> views;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d centre{spread * uniform(rng), spread * uniform(rng),
                                 0.3 * spread * uniform(rng)};
    // Aim near, not at, the point, so that it is off the optical axis.
    const Eigen::Vector3d target = w_p + Eigen::Vector3d{0.1 * uniform(rng), 0.1 * uniform(rng), 0};
    views.push_back(LookAt(centre, target, 0.5 * uniform(rng)));
  }
  return views;
}

TEST(TriangulationTest, ExactObservationsGiveThePoint) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d w_p{0.2 * uniform(rng), 0.2 * uniform(rng), 0.7 + 0.3 * uniform(rng)};
    const int count = 2 + trial % 5;
    const std::vector<Eigen::Isometry3d> cMw = RandomViews(rng, w_p, count, 0.15);
    std::vector<Eigen::Vector2d> observations;
    for (const Eigen::Isometry3d& pose : cMw) observations.push_back(Project(pose, w_p));

    TriangulationOptions options;
    options.min_parallax_rad = 0.0;  // random views may be close together
    const TriangulatedPoint point = TriangulatePoint(cMw, observations, options);
    ASSERT_TRUE(point.IsUsable()) << "trial " << trial << ": " << point.message;
    EXPECT_TRUE(point.message.empty());
    EXPECT_TRUE(MatricesNear(point.w_p, w_p, 1e-9)) << "trial " << trial;
    EXPECT_TRUE(point.in_front_of_all_cameras);
    EXPECT_LT(point.rms_reprojection_error, 1e-12);
    EXPECT_DOUBLE_EQ(point.max_parallax_rad, MaxParallaxAngle(cMw, observations));
  }
}

TEST(TriangulationTest, ParallaxIsTheLargestAngleBetweenTheRays) {
  // Cameras at (-d, 0, 0), (0, 0, 0), (d, 0, 0) looking along z at (0, 0, 1): the outer rays
  // meet at 2 atan(d).
  const Eigen::Vector3d w_p(0.0, 0.0, 1.0);
  for (double d : {0.001, 0.05, 0.3}) {
    std::vector<Eigen::Isometry3d> cMw;
    std::vector<Eigen::Vector2d> observations;
    for (double x : {-d, 0.0, d}) {
      cMw.push_back(Pose(Rot(0.2 * x, {0.3, 1, 0}), {0, 0, 0}) *
                    Pose(Eigen::Matrix3d::Identity(), {-x, 0, 0}));
      observations.push_back(Project(cMw.back(), w_p));
    }
    const TriangulatedPoint point = TriangulatePoint(cMw, observations);
    EXPECT_NEAR(point.max_parallax_rad, 2.0 * std::atan(d), 1e-14) << "d = " << d;
    EXPECT_TRUE(MatricesNear(point.w_p, w_p, 1e-10)) << "d = " << d;
  }
}

TEST(TriangulationTest, LowParallaxIsFlagged) {
  // 1 mm baseline at 1 m: 0.06 degrees of parallax.
  const Eigen::Vector3d w_p(0.05, -0.02, 1.0);
  const std::vector<Eigen::Isometry3d> cMw = {Eigen::Isometry3d::Identity(),
                                              Pose(Rot(2 * kDegree, {0, 1, 0}), {-0.001, 0, 0})};
  const std::vector<Eigen::Vector2d> observations = {Project(cMw[0], w_p), Project(cMw[1], w_p)};
  const TriangulatedPoint point = TriangulatePoint(cMw, observations);
  EXPECT_EQ(point.status, TriangulationStatus::kLowParallax);
  EXPECT_FALSE(point.IsUsable());
  EXPECT_NE(point.message.find("parallax"), std::string::npos) << point.message;
  EXPECT_LT(point.max_parallax_rad, 0.1 * kDegree);
  // The point itself is still exact (noise-free data), and the caller may lower the bar.
  EXPECT_TRUE(MatricesNear(point.w_p, w_p, 1e-8));
  TriangulationOptions lenient;
  lenient.min_parallax_rad = 0.01 * kDegree;
  EXPECT_TRUE(TriangulatePoint(cMw, observations, lenient).IsUsable());
}

TEST(TriangulationTest, ParallelRaysAreNotUsable) {
  // A point at infinity: every camera sees the same world direction.
  const Eigen::Vector3d direction = Eigen::Vector3d(0.1, 0.2, 1.0).normalized();
  std::vector<Eigen::Isometry3d> cMw;
  std::vector<Eigen::Vector2d> observations;
  for (int i = 0; i < 3; ++i) {
    cMw.push_back(Pose(Rot(0.1 * i, {1, 0, 0}), {0.1 * i, -0.05 * i, 0.02 * i}));
    const Eigen::Vector3d c_direction = cMw.back().linear() * direction;
    observations.push_back(c_direction.head<2>() / c_direction.z());
  }
  const TriangulatedPoint point = TriangulatePoint(cMw, observations);
  EXPECT_FALSE(point.IsUsable());
  EXPECT_TRUE(point.status == TriangulationStatus::kDegenerate ||
              point.status == TriangulationStatus::kLowParallax)
      << point.message;
  EXPECT_LT(point.max_parallax_rad, 1e-9);
}

TEST(TriangulationTest, APointBehindACameraIsFlagged) {
  // Camera 1 looks away from the point; its projection is still defined (x = X / Z, Z < 0).
  const Eigen::Vector3d w_p(0.0, 0.1, 0.8);
  const std::vector<Eigen::Isometry3d> cMw = {Eigen::Isometry3d::Identity(),
                                              Pose(Rot(M_PI, {0, 1, 0}), {0.2, 0, 0.1}),
                                              Pose(Rot(-10 * kDegree, {0, 1, 0}), {-0.15, 0, 0})};
  ASSERT_LT((cMw[1] * w_p).z(), 0.0);
  std::vector<Eigen::Vector2d> observations;
  for (const Eigen::Isometry3d& pose : cMw) observations.push_back(Project(pose, w_p));
  const TriangulatedPoint point = TriangulatePoint(cMw, observations);
  EXPECT_EQ(point.status, TriangulationStatus::kBehindCamera) << point.message;
  EXPECT_FALSE(point.in_front_of_all_cameras);
  EXPECT_NE(point.message.find("view 1"), std::string::npos) << point.message;
}

TEST(TriangulationTest, InconsistentObservationsAreFlagged) {
  const Eigen::Vector3d w_p(0.0, 0.0, 0.8);
  const std::vector<Eigen::Isometry3d> cMw = {Eigen::Isometry3d::Identity(),
                                              Pose(Rot(-8 * kDegree, {0, 1, 0}), {-0.1, 0, 0}),
                                              Pose(Rot(8 * kDegree, {0, 1, 0}), {0.1, 0, 0})};
  std::vector<Eigen::Vector2d> observations;
  for (const Eigen::Isometry3d& pose : cMw) observations.push_back(Project(pose, w_p));
  observations[2].y() += 30.0 / kFocalPx;  // 30 px off the epipolar line
  const TriangulatedPoint point = TriangulatePoint(cMw, observations);
  EXPECT_EQ(point.status, TriangulationStatus::kLargeError) << point.message;
  EXPECT_GT(point.rms_reprojection_error, 5.0 / kFocalPx);
}

// Noisy observations: Gauss-Newton lowers the reprojection error of the linear solution, the RMS
// error is at the noise level and the point error at what the geometry allows.
TEST(TriangulationTest, NoisyObservationsAreRefinedToTheNoiseFloor) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  constexpr double kSigma = 0.5 / kFocalPx;
  std::normal_distribution<double> noise(0.0, kSigma);
  std::vector<double> errors, rms, improvement;
  int usable = 0;
  constexpr int kTrials = 400;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::Vector3d w_p{0.2 * uniform(rng), 0.2 * uniform(rng), 0.7 + 0.2 * uniform(rng)};
    const std::vector<Eigen::Isometry3d> cMw = RandomViews(rng, w_p, 5, 0.15);
    std::vector<Eigen::Vector2d> observations;
    for (const Eigen::Isometry3d& pose : cMw) {
      observations.push_back(Project(pose, w_p) + Eigen::Vector2d{noise(rng), noise(rng)});
    }
    const TriangulatedPoint point = TriangulatePoint(cMw, observations);
    TriangulationOptions linear_only;
    linear_only.max_iterations = 0;
    const TriangulatedPoint linear = TriangulatePoint(cMw, observations, linear_only);
    if (point.IsUsable()) ++usable;
    EXPECT_LE(point.rms_reprojection_error, linear.rms_reprojection_error + 1e-15);
    errors.push_back((point.w_p - w_p).norm());
    rms.push_back(point.rms_reprojection_error);
    improvement.push_back(linear.rms_reprojection_error - point.rms_reprojection_error);
  }
  EXPECT_GE(usable, kTrials * 9 / 10);
  std::sort(errors.begin(), errors.end());
  // Depth error ~ Z^2 sigma / baseline = 0.49 * 8.3e-4 / 0.15 ~ 3 mm for two views; five do
  // better.
  EXPECT_LT(errors[kTrials / 2], 0.003);
  EXPECT_LT(errors[kTrials * 95 / 100], 0.01);
  // Residuals of 10 coordinates minus 3 unknowns: E[rms^2] = sigma^2 * 7 / 10.
  double mean_square = 0.0;
  for (double r : rms) mean_square += r * r / kTrials;
  EXPECT_NEAR(std::sqrt(mean_square) / kSigma, std::sqrt(0.7), 0.04);
}

TEST(TriangulationTest, BadInputThrowsNamingTheProblem) {
  const std::vector<Eigen::Isometry3d> two = {Eigen::Isometry3d::Identity(),
                                              Pose(Eigen::Matrix3d::Identity(), {-0.1, 0, 0})};
  const std::vector<Eigen::Vector2d> observations = {{0.0, 0.0}, {0.1, 0.0}};
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { TriangulatePoint({two[0]}, {observations[0]}); }, "at least 2 views"));
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { TriangulatePoint(two, {observations[0]}); }, "2 poses but 1 observations"));
  std::vector<Eigen::Vector2d> not_finite = observations;
  not_finite[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { TriangulatePoint(two, not_finite); },
                                                        "view 1: observation is not finite"));
  std::vector<Eigen::Isometry3d> bad_pose = two;
  bad_pose[0].translation().y() = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(
      eyeloop::test::ThrowsInputErrorMentioning([&] { TriangulatePoint(bad_pose, observations); },
                                                "view 0: pose cMw has non-finite entries"));
  bad_pose = two;
  bad_pose[1].linear() *= 2.0;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { TriangulatePoint(bad_pose, observations); }, "view 1: rotation"));
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { MaxParallaxAngle(two, {observations[0]}); }, "2 poses but 1 observations"));
}

}  // namespace
}  // namespace eyeloop::autocalib
