#include "autocalib/bundle_adjustment.h"

#include "core/input_error.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <unsupported/Eigen/MatrixFunctions>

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
using test::PosesNear;
using test::RandomRotation;
using test::Rot;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

constexpr double kFocalPx = 600.0;

Eigen::Vector3d Centre(const Eigen::Isometry3d& cMw) {
  return -cMw.linear().transpose() * cMw.translation();
}

// The pose cMw of a camera at centre w_c looking at w_target, rolled by `roll` rad.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& w_c, const Eigen::Vector3d& w_target, double roll) {
  const Eigen::Vector3d z = (w_target - w_c).normalized();
  const Eigen::Vector3d x = Rot(roll, z) * Eigen::Vector3d::UnitY().cross(z).normalized();
  Eigen::Matrix3d wRc;
  wRc << x, z.cross(x), z;
  return Pose(wRc, w_c).inverse();
}

struct Scene {
  BundleAdjustmentProblem truth;  // true poses and points, noisy observations
  BundleAdjustmentProblem start;  // perturbed poses and points, the same observations
};

struct SceneOptions {
  int cameras = 10;
  int points = 500;
  double noise_px = 0.0;
  double rotation_perturbation = 1.0 * M_PI / 180.0;  // rad, cameras 1..K-1
  double translation_perturbation = 0.01;             // m, cameras 1..K-1
  double point_perturbation = 0.005;                  // m per axis (standard deviation)
  bool keep_scale = true;  // camera 1 keeps its true distance from camera 0 in the start
};

// Camera 0 at the origin of w looking along z; the others within 15 cm of it looking at the
// scene, points at 0.4-1 m depth in a 50 cm wide box, each seen by 3 cameras or more within a
// 100-degree field of view.
Scene MakeScene(std::uint32_t seed, const SceneOptions& options = {}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  Scene scene;
  BundleAdjustmentProblem& truth = scene.truth;
  truth.cMw.push_back(Eigen::Isometry3d::Identity());
  for (int k = 1; k < options.cameras; ++k) {
    const Eigen::Vector3d centre{0.15 * uniform(rng), 0.15 * uniform(rng), 0.05 * uniform(rng)};
    const Eigen::Vector3d target{0.05 * uniform(rng), 0.05 * uniform(rng), 0.7};
    truth.cMw.push_back(LookAt(centre, target, 0.3 * uniform(rng)));
  }
  while (static_cast<int>(truth.w_p.size()) < options.points) {
    const Eigen::Vector3d w_p{0.25 * uniform(rng), 0.25 * uniform(rng), 0.7 + 0.3 * uniform(rng)};
    std::vector<BundleObservation> seen;
    for (int k = 0; k < options.cameras; ++k) {
      const Eigen::Vector3d c_p = truth.cMw[k] * w_p;
      const Eigen::Vector2d xy = c_p.head<2>() / c_p.z();
      if (c_p.z() < 0.1 || xy.cwiseAbs().maxCoeff() > 1.2) continue;
      const Eigen::Vector2d noise{normal(rng), normal(rng)};
      seen.push_back(
          {k, static_cast<int>(truth.w_p.size()), xy + options.noise_px / kFocalPx * noise});
    }
    if (seen.size() < 3) continue;
    truth.w_p.push_back(w_p);
    truth.observations.insert(truth.observations.end(), seen.begin(), seen.end());
  }
  scene.start = truth;
  for (int k = 1; k < options.cameras; ++k) {
    Eigen::Isometry3d& cMw = scene.start.cMw[k];
    const Eigen::Vector3d direction{normal(rng), normal(rng), normal(rng)};
    Eigen::Vector3d centre =
        Centre(cMw) + options.translation_perturbation * direction.normalized();
    if (k == 1 && options.keep_scale) {
      centre *= Centre(truth.cMw[1]).norm() / centre.norm();  // camera 0's centre is the origin
    }
    const Eigen::Matrix3d cRw = RandomRotation(rng, options.rotation_perturbation) * cMw.linear();
    cMw = Pose(cRw, -cRw * centre);
  }
  for (Eigen::Vector3d& w_p : scene.start.w_p) {
    w_p += options.point_perturbation * Eigen::Vector3d{normal(rng), normal(rng), normal(rng)};
  }
  return scene;
}

double MeanCentreError(const std::vector<Eigen::Isometry3d>& cMw,
                       const std::vector<Eigen::Isometry3d>& truth) {
  double sum = 0.0;
  for (size_t k = 1; k < cMw.size(); ++k) sum += (Centre(cMw[k]) - Centre(truth[k])).norm();
  return sum / static_cast<double>(cMw.size() - 1);
}

Eigen::Matrix4d TwistMatrix(const Vector6d& delta) {
  Eigen::Matrix4d twist = Eigen::Matrix4d::Zero();
  twist.topLeftCorner<3, 3>() << 0, -delta(5), delta(4), delta(5), 0, -delta(3), -delta(4),
      delta(3), 0;
  twist.topRightCorner<3, 1>() = delta.head<3>();
  return twist;
}

TEST(BundleAdjustmentTest, PerturbPoseIsTheSe3Exponential) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (double size : {0.0, 1e-9, 1e-5, 1e-3, 0.1, 1.0, 2.5}) {
    Vector6d delta;
    for (int i = 0; i < 6; ++i) delta(i) = size * normal(rng);
    const Eigen::Matrix4d expected = TwistMatrix(delta).exp();
    EXPECT_TRUE(MatricesNear(PerturbPose(delta).matrix(), expected, 1e-14)) << "size " << size;
  }
}

TEST(BundleAdjustmentTest, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d cMw = test::RandomPose(rng, 1.0, 0.3);
    // A point in front of the camera, at 0.4-1 m depth, off the axis.
    const Eigen::Vector3d c_p{0.3 * uniform(rng), 0.3 * uniform(rng), 0.7 + 0.3 * uniform(rng)};
    const Eigen::Vector3d w_p = cMw.inverse() * c_p;
    const Eigen::Vector2d xy{0.1 * uniform(rng), 0.1 * uniform(rng)};
    Eigen::Matrix<double, 2, 6> d_pose;
    Eigen::Matrix<double, 2, 3> d_point;
    const Eigen::Vector2d r = ReprojectionResidual(cMw, w_p, xy, kFocalPx, &d_pose, &d_point);
    EXPECT_TRUE(MatricesNear(r, ReprojectionResidual(cMw, w_p, xy, kFocalPx), 0.0));

    // Central differences: error h^2 * third derivative ~ 1e-12 * 600 / depth^3.
    constexpr double h = 1e-6;
    Eigen::Matrix<double, 2, 6> numeric_pose;
    for (int i = 0; i < 6; ++i) {
      Vector6d step = Vector6d::Zero();
      step(i) = h;
      numeric_pose.col(i) = (ReprojectionResidual(PerturbPose(step) * cMw, w_p, xy, kFocalPx) -
                             ReprojectionResidual(PerturbPose(-step) * cMw, w_p, xy, kFocalPx)) /
                            (2 * h);
    }
    Eigen::Matrix<double, 2, 3> numeric_point;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d step = h * Eigen::Vector3d::Unit(i);
      numeric_point.col(i) = (ReprojectionResidual(cMw, w_p + step, xy, kFocalPx) -
                              ReprojectionResidual(cMw, w_p - step, xy, kFocalPx)) /
                             (2 * h);
    }
    EXPECT_TRUE(MatricesNear(d_pose, numeric_pose, 1e-6 * kFocalPx)) << "trial " << trial;
    EXPECT_TRUE(MatricesNear(d_point, numeric_point, 1e-6 * kFocalPx)) << "trial " << trial;
  }
}

TEST(BundleAdjustmentTest, ExactDataConvergesToTheTruth) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    const Scene scene = MakeScene(seed);
    const BundleAdjustmentResult result = BundleAdjust(scene.start);
    ASSERT_TRUE(result.IsSolutionUsable()) << result.message;
    EXPECT_TRUE(result.converged) << result.message;
    EXPECT_GT(result.initial_rms_px, 5.0);
    EXPECT_LT(result.final_rms_px, 1e-9) << result.message;
    EXPECT_TRUE(result.excluded_observations.empty());
    EXPECT_EQ(result.refined_points, static_cast<int>(scene.truth.w_p.size()));
    for (size_t k = 0; k < scene.truth.cMw.size(); ++k) {
      EXPECT_TRUE(PosesNear(result.cMw[k], scene.truth.cMw[k], 1e-9, 1e-9))
          << "seed " << seed << " camera " << k;
    }
    double point_error = 0.0;
    for (size_t j = 0; j < scene.truth.w_p.size(); ++j) {
      point_error = std::max(point_error, (result.w_p[j] - scene.truth.w_p[j]).norm());
    }
    EXPECT_LT(point_error, 1e-9) << "seed " << seed;
    ASSERT_EQ(result.residuals_px.size(), scene.start.observations.size());
    EXPECT_LT(*std::max_element(result.residuals_px.begin(), result.residuals_px.end()), 1e-8);
  }
}

TEST(BundleAdjustmentTest, NoisyDataReachesTheNoiseFloor) {
  SceneOptions options;
  options.noise_px = 0.5;
  for (std::uint32_t seed : {4u, 5u, 6u}) {
    const Scene scene = MakeScene(seed, options);
    const BundleAdjustmentResult result = BundleAdjust(scene.start);
    ASSERT_TRUE(result.IsSolutionUsable()) << result.message;
    EXPECT_TRUE(result.converged) << result.message;
    EXPECT_LT(result.iterations, 30) << result.message;
    // Per-coordinate RMS: 0.5 px times sqrt(1 - unknowns / measurements), ~0.92 here.
    EXPECT_GT(result.final_rms_px, 0.40) << result.message;
    EXPECT_LT(result.final_rms_px, 0.50) << result.message;
    EXPECT_NEAR(result.noise_sigma_px, 0.5, 0.05);
    const double initial_error = MeanCentreError(scene.start.cMw, scene.truth.cMw);
    const double final_error = MeanCentreError(result.cMw, scene.truth.cMw);
    EXPECT_LT(final_error, 0.1 * initial_error)
        << "seed " << seed << ": " << initial_error << " -> " << final_error << " m";
    EXPECT_LT(final_error, 0.001) << "seed " << seed;
    for (size_t k = 1; k < scene.truth.cMw.size(); ++k) {
      EXPECT_TRUE(PosesNear(result.cMw[k], scene.truth.cMw[k], 0.1 * M_PI / 180.0, 0.002))
          << "seed " << seed << " camera " << k;
    }
  }
}

TEST(BundleAdjustmentTest, TheGaugeIsKept) {
  SceneOptions options;
  options.noise_px = 0.5;
  options.keep_scale = false;
  const Scene scene = MakeScene(8, options);
  const double initial_distance = (Centre(scene.start.cMw[1]) - Centre(scene.start.cMw[0])).norm();
  ASSERT_GT(std::abs(initial_distance - Centre(scene.truth.cMw[1]).norm()), 1e-3);
  const BundleAdjustmentResult result = BundleAdjust(scene.start);
  ASSERT_TRUE(result.converged) << result.message;
  EXPECT_TRUE(result.cMw[0].matrix() == scene.start.cMw[0].matrix());
  EXPECT_NEAR((Centre(result.cMw[1]) - Centre(result.cMw[0])).norm(), initial_distance,
              1e-14 * initial_distance);

  // Another scale camera holds its own distance instead.
  BundleAdjustmentOptions other_scale;
  other_scale.scale_camera = 4;
  const BundleAdjustmentResult rescaled = BundleAdjust(scene.start, other_scale);
  ASSERT_TRUE(rescaled.converged) << rescaled.message;
  const double distance_4 = (Centre(scene.start.cMw[4]) - Centre(scene.start.cMw[0])).norm();
  EXPECT_NEAR((Centre(rescaled.cMw[4]) - Centre(rescaled.cMw[0])).norm(), distance_4,
              1e-14 * distance_4);
  EXPECT_NEAR(rescaled.final_rms_px, result.final_rms_px, 1e-6);  // same fit, another scale

  // A second fixed camera fixes the scale itself: both cameras keep their poses exactly.
  BundleAdjustmentOptions two_fixed;
  two_fixed.fixed_cameras = {3};
  Scene fixed_scene = MakeScene(8, options);
  fixed_scene.start.cMw[3] = fixed_scene.truth.cMw[3];
  const BundleAdjustmentResult fixed = BundleAdjust(fixed_scene.start, two_fixed);
  ASSERT_TRUE(fixed.converged) << fixed.message;
  EXPECT_TRUE(fixed.cMw[0].matrix() == fixed_scene.start.cMw[0].matrix());
  EXPECT_TRUE(fixed.cMw[3].matrix() == fixed_scene.start.cMw[3].matrix());
  EXPECT_LT(MeanCentreError(fixed.cMw, fixed_scene.truth.cMw), 0.001);
}

// 5 % of the observations moved by 10-50 px: the Huber loss keeps the cameras near where they
// are without outliers, where least squares is pulled away; the residuals point at the outliers,
// and rejecting them gives the clean fit.
TEST(BundleAdjustmentTest, HuberLossHandlesGrossOutliers) {
  SceneOptions options;
  options.noise_px = 0.5;
  for (std::uint32_t seed : {10u, 11u}) {
    const Scene scene = MakeScene(seed, options);
    const BundleAdjustmentResult clean = BundleAdjust(scene.start);
    ASSERT_TRUE(clean.converged) << clean.message;
    const double clean_error = MeanCentreError(clean.cMw, scene.truth.cMw);

    BundleAdjustmentProblem corrupted = scene.start;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<char> is_outlier(corrupted.observations.size(), 0);
    for (size_t i = 0; i < corrupted.observations.size(); ++i) {
      if (unit(rng) >= 0.05) continue;
      is_outlier[i] = 1;
      const double angle = 2 * M_PI * unit(rng);
      const double size = (10.0 + 40.0 * unit(rng)) / kFocalPx;
      corrupted.observations[i].xy += size * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    const int outliers = static_cast<int>(std::count(is_outlier.begin(), is_outlier.end(), 1));
    ASSERT_GT(outliers, 100);

    const BundleAdjustmentResult robust = BundleAdjust(corrupted);
    ASSERT_TRUE(robust.IsSolutionUsable()) << robust.message;
    EXPECT_TRUE(robust.converged) << robust.message;
    BundleAdjustmentOptions least_squares;
    least_squares.huber_threshold_px = std::numeric_limits<double>::infinity();
    const BundleAdjustmentResult plain = BundleAdjust(corrupted, least_squares);
    const double robust_error = MeanCentreError(robust.cMw, scene.truth.cMw);
    const double plain_error = MeanCentreError(plain.cMw, scene.truth.cMw);
    EXPECT_LT(robust_error, 1.5 * clean_error + 1e-4)
        << "seed " << seed << ": clean " << clean_error << " m, robust " << robust_error;
    EXPECT_LT(robust_error, 0.5 * plain_error)
        << "seed " << seed << ": least squares " << plain_error << " m, robust " << robust_error;

    int outliers_flagged = 0, inliers_flagged = 0;
    for (size_t i = 0; i < is_outlier.size(); ++i) {
      const bool flagged = robust.residuals_px[i] > 3.0;
      if (is_outlier[i] && flagged) ++outliers_flagged;
      if (!is_outlier[i] && flagged) ++inliers_flagged;
    }
    EXPECT_GE(outliers_flagged, outliers * 95 / 100);
    EXPECT_LE(inliers_flagged, 5);

    const BundleAdjustmentResult rejected = BundleAdjustRejectingOutliers(corrupted, 3.0);
    ASSERT_TRUE(rejected.converged) << rejected.message;
    EXPECT_GE(static_cast<int>(rejected.excluded_observations.size()), outliers * 95 / 100);
    EXPECT_LE(static_cast<int>(rejected.excluded_observations.size()), outliers + 10);
    EXPECT_GT(rejected.initial_rms_px, 5.0);
    EXPECT_LT(rejected.final_rms_px, 0.5) << rejected.message;
    EXPECT_LT(MeanCentreError(rejected.cMw, scene.truth.cMw), 1.2 * clean_error + 1e-4);
  }
}

// The covariance predicts the scatter of the estimates: the normalised squared pose error
// averages its 6 degrees of freedom over independent noise draws.
TEST(BundleAdjustmentTest, CameraCovariancePredictsTheErrors) {
  SceneOptions options;
  options.noise_px = 0.5;
  const Scene base = MakeScene(20, options);
  const Scene exact = MakeScene(20, SceneOptions{});  // same geometry without noise
  BundleAdjustmentOptions adjustment;
  adjustment.compute_covariance = true;
  std::mt19937 rng(21);
  std::normal_distribution<double> normal(0.0, 0.5 / kFocalPx);
  double nees_sum = 0.0;
  int nees_count = 0;
  constexpr int kTrials = 30;
  for (int trial = 0; trial < kTrials; ++trial) {
    BundleAdjustmentProblem problem = base.start;
    for (size_t i = 0; i < problem.observations.size(); ++i) {
      problem.observations[i].xy =
          exact.truth.observations[i].xy + Eigen::Vector2d{normal(rng), normal(rng)};
    }
    const BundleAdjustmentResult result = BundleAdjust(problem, adjustment);
    ASSERT_TRUE(result.converged) << result.message;
    ASSERT_TRUE(result.HasCovariance()) << result.message;
    const int cameras = static_cast<int>(problem.cMw.size());
    ASSERT_EQ(result.camera_covariance.rows(), 6 * cameras);
    if (trial == 0) {
      EXPECT_TRUE(MatricesNear(result.CameraCovariance(0), Matrix6d::Zero(), 0.0));
      EXPECT_TRUE(
          MatricesNear(result.camera_covariance, result.camera_covariance.transpose().eval(), 0.0));
      // Positive semi-definite: camera 0's zero block aside, the free cameras' part factors
      // with non-negative pivots.
      const int free = 6 * (cameras - 1);
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(
          result.camera_covariance.bottomRightCorner(free, free));
      EXPECT_GT(ldlt.vectorD().minCoeff(), -1e-18);
      // The scale camera cannot move along its baseline from camera 0: rank 5, and its centre's
      // variance along the baseline is zero.
      const Eigen::JacobiSVD<Matrix6d> scale_block(result.CameraCovariance(1));
      EXPECT_LT(scale_block.singularValues()(5), 1e-12 * scale_block.singularValues()(0));
      const Eigen::Vector3d baseline = (Centre(result.cMw[1]) - Centre(result.cMw[0])).normalized();
      const Eigen::Vector3d a = result.cMw[1].linear() * baseline;
      EXPECT_LT(a.dot(result.CameraCovariance(1).topLeftCorner<3, 3>() * a),
                1e-12 * result.CameraCovariance(1).trace());
    }
    for (int k = 2; k < cameras; ++k) {
      // Error in the covariance's perturbation: truth = Exp(delta) * estimate.
      const Eigen::Isometry3d difference = base.truth.cMw[k] * result.cMw[k].inverse();
      const Eigen::AngleAxisd rotation(difference.linear());
      Vector6d delta;
      delta << difference.translation(), rotation.angle() * rotation.axis();
      nees_sum += delta.dot(result.CameraCovariance(k).ldlt().solve(delta));
      ++nees_count;
    }
  }
  const double mean_nees = nees_sum / nees_count;
  // 240 samples of a chi-square with 6 degrees of freedom, the 8 cameras of a trial correlated
  // through the shared points: 6.5 here, 6.08 over 200 trials.
  EXPECT_GT(mean_nees, 5.0);
  EXPECT_LT(mean_nees, 7.0);
}

TEST(BundleAdjustmentTest, PoorlySeenPointsAndCamerasAreReported) {
  Scene scene = MakeScene(30, SceneOptions{4, 100});
  BundleAdjustmentProblem problem = scene.start;
  // A point seen by one camera only, and a point in front of cameras 0 and 1 but behind camera
  // 2 (found on a grid: the cameras converge on the scene, so it lies off to one side).
  problem.w_p.push_back({0.0, 0.0, 0.8});
  problem.observations.push_back({2, static_cast<int>(problem.w_p.size()) - 1, {0.0, 0.0}});
  Eigen::Vector3d behind_point = Eigen::Vector3d::Zero();
  bool found = false;
  for (int ix = -30; ix <= 30 && !found; ++ix) {
    for (int iy = -30; iy <= 30 && !found; ++iy) {
      for (int iz = -30; iz <= 30 && !found; ++iz) {
        const Eigen::Vector3d candidate(0.1 * ix, 0.1 * iy, 0.1 * iz);
        found = (problem.cMw[0] * candidate).z() > 0.1 && (problem.cMw[1] * candidate).z() > 0.1 &&
                (problem.cMw[2] * candidate).z() < -0.1;
        if (found) behind_point = candidate;
      }
    }
  }
  ASSERT_TRUE(found);
  problem.w_p.push_back(behind_point);
  const int behind = static_cast<int>(problem.w_p.size()) - 1;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d c_p = scene.truth.cMw[k] * behind_point;
    problem.observations.push_back({k, behind, c_p.head<2>() / c_p.z()});
  }
  const int first_extra = static_cast<int>(scene.start.observations.size());
  const BundleAdjustmentResult result = BundleAdjust(problem);
  ASSERT_TRUE(result.converged) << result.message;
  EXPECT_EQ(result.refined_points, 100 + 1);  // the point behind camera 2 is still seen twice
  ASSERT_EQ(result.excluded_observations.size(), 2u) << result.message;
  EXPECT_EQ(result.excluded_observations[0], first_extra);
  EXPECT_EQ(result.excluded_observations[1], first_extra + 3);
  EXPECT_TRUE(std::isinf(result.residuals_px[first_extra + 3]));
  EXPECT_NE(result.message.find("1 observations excluded: point behind the camera"),
            std::string::npos)
      << result.message;
  EXPECT_NE(result.message.find("1 observations excluded: point seen from one camera only"),
            std::string::npos)
      << result.message;

  // A free camera seeing fewer than 3 points: nothing is estimated.
  BundleAdjustmentProblem blind = scene.start;
  blind.cMw.push_back(blind.cMw[3]);
  blind.observations.push_back({4, 0, {0.0, 0.0}});
  const BundleAdjustmentResult unusable = BundleAdjust(blind);
  EXPECT_FALSE(unusable.IsSolutionUsable());
  EXPECT_FALSE(unusable.converged);
  EXPECT_NE(unusable.message.find("camera 4 has 1 usable observations"), std::string::npos)
      << unusable.message;
}

TEST(BundleAdjustmentTest, BadInputThrowsNamingTheProblem) {
  const Scene scene = MakeScene(40, SceneOptions{3, 20});
  const BundleAdjustmentProblem& good = scene.start;
  BundleAdjustmentProblem problem = good;
  problem.cMw.resize(1);
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { BundleAdjust(problem); },
                                                        "at least 2 cameras, got 1"));
  problem = good;
  problem.observations[7].camera = 3;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { BundleAdjust(problem); }, "observation 7: camera index 3 out of range [0, 3)"));
  problem = good;
  problem.observations[2].point = -1;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { BundleAdjust(problem); }, "observation 2: point index -1 out of range [0, 20)"));
  problem = good;
  problem.observations[5].xy.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { BundleAdjust(problem); }, "observation 5: coordinates are not finite"));
  problem = good;
  problem.w_p[4].x() = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { BundleAdjust(problem); },
                                                        "point 4: coordinates"));
  problem = good;
  problem.cMw[1].translation().z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { BundleAdjust(problem); },
                                                        "camera 1: pose cMw has non-finite"));
  problem = good;
  problem.cMw[2].linear() *= 1.01;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { BundleAdjust(problem); },
                                                        "camera 2: rotation"));

  BundleAdjustmentOptions options;
  options.scale_camera = 3;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { BundleAdjust(good, options); },
                                                        "scale_camera 3 out of range"));
  options.scale_camera = 0;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { BundleAdjust(good, options); },
                                                        "scale_camera 0 out of range"));
  problem = good;
  problem.cMw[1].translation() = problem.cMw[1].linear() * -Centre(problem.cMw[0]);
  EXPECT_TRUE(
      eyeloop::test::ThrowsInputErrorMentioning([&] { BundleAdjust(problem); }, "share a centre"));
  options = {};
  options.fixed_cameras = {5};
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { BundleAdjust(good, options); },
                                                        "fixed camera 5 out of range"));
  options = {};
  options.focal_px = 0.0;
  EXPECT_TRUE(
      eyeloop::test::ThrowsInputErrorMentioning([&] { BundleAdjust(good, options); }, "focal_px"));
  options = {};
  options.huber_threshold_px = -1.0;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { BundleAdjust(good, options); },
                                                        "huber_threshold_px"));
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { BundleAdjustRejectingOutliers(good, 0.0); }, "max_residual_px must be positive"));
}

}  // namespace
}  // namespace eyeloop::autocalib
