#include "calib/linear_system.h"

#include "calib/kronecker.h"
#include "core/rotation.h"
#include "sim/station_simulator.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>
#include <vector>

namespace eyeloop::calib {
namespace {

using test::MatricesNear;
using test::Pose;
using test::PosesNear;
using test::Rot;

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix13d = Eigen::Matrix<double, 13, 13>;
using Vector13d = Eigen::Matrix<double, 13, 1>;

Vector9d RowMajorVec(const Eigen::Matrix3d& m) {
  Vector9d v;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) v(3 * i + j) = m(i, j);
  }
  return v;
}

Matrix9d KroneckerProduct(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  Matrix9d k;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) k.block<3, 3>(3 * i, 3 * j) = a(i, j) * b;
  }
  return k;
}

// Exact motions A = X B inv(X) for X = cMe, with camera translations divided by `lambda`.
std::vector<Motion> ExactMotions(std::mt19937& rng, const Eigen::Isometry3d& X, int count,
                                 double lambda = 1.0) {
  std::vector<Motion> motions(count);
  for (Motion& motion : motions) {
    motion.B = test::RandomPose(rng, 1.0, 0.3);
    motion.A = X * motion.B * X.inverse();
    motion.A.translation() /= lambda;
  }
  return motions;
}

// Motions whose A and B are unrelated: the sums do not care, and they have full rank.
std::vector<Motion> UnrelatedMotions(std::mt19937& rng, int count) {
  std::vector<Motion> motions(count);
  for (Motion& motion : motions) {
    motion.A = test::RandomPose(rng, 1.0, 0.3);
    motion.B = test::RandomPose(rng, 1.0, 0.3);
  }
  return motions;
}

LinearSystem Accumulate(const std::vector<Motion>& motions) {
  LinearSystem system;
  for (const Motion& motion : motions) AddMotion(motion, &system);
  return system;
}

double Scale(const Eigen::MatrixXd& m) { return std::max(1.0, m.cwiseAbs().maxCoeff()); }

// The sums are the normal matrices of RR-3507's stacked systems (3.13) and (3.12)/(4.3), built
// here row by row, and of (4.4) with the per-motion scales eliminated.
TEST(LinearSystemTest, SumsAreTheNormalMatricesOfTheStackedSystems) {
  std::mt19937 rng(7);
  const std::vector<Motion> motions = UnrelatedMotions(rng, 6);
  const int n = static_cast<int>(motions.size());
  Eigen::MatrixXd rotation_rows(9 * n, 9), translation_rows(3 * n, 13), projected_rows(3 * n, 12);
  for (int k = 0; k < n; ++k) {
    const Motion& motion = motions[k];
    rotation_rows.middleRows(9 * k, 9) =
        Matrix9d::Identity() - KroneckerProduct(motion.A.linear(), motion.B.linear());
    Eigen::Matrix<double, 3, 13> z = Eigen::Matrix<double, 3, 13>::Zero();
    // I3 (x) t_B^T: row r holds t_B^T in columns 3r..3r+2.
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) z(r, 3 * r + c) = motion.B.translation()(c);
    }
    z.block<3, 3>(0, 9) = Eigen::Matrix3d::Identity() - motion.A.linear();
    z.col(12) = -motion.A.translation();
    translation_rows.middleRows(3 * k, 3) = z;
    const Eigen::Vector3d u = motion.A.translation().normalized();
    projected_rows.middleRows(3 * k, 3) =
        (Eigen::Matrix3d::Identity() - u * u.transpose()) * z.leftCols<12>();
  }
  const LinearSystem system = Accumulate(motions);
  const Eigen::MatrixXd M = rotation_rows.transpose() * rotation_rows;
  const Eigen::MatrixXd G = translation_rows.transpose() * translation_rows;
  const Eigen::MatrixXd G_P = projected_rows.transpose() * projected_rows;
  EXPECT_TRUE(MatricesNear(system.rotation_normal, M, 1e-12 * Scale(M)));
  EXPECT_TRUE(MatricesNear(system.translation_gram, G, 1e-12 * Scale(G)));
  EXPECT_TRUE(MatricesNear(system.projected_translation_gram, G_P, 1e-12 * Scale(G_P)));
  EXPECT_TRUE(MatricesNear(system.rotation_noise_count, n * Matrix9d::Identity(), 0.0));
  EXPECT_TRUE(MatricesNear(system.translation_noise_count, n * Matrix13d::Identity(), 0.0));
  EXPECT_EQ(system.motion_weight, n);
  EXPECT_EQ(system.motion_count, n);
  // The rows act as RR-3507 writes them: (I3 (x) t_B^T) vec(R) = R t_B.
  const Eigen::Matrix3d R = Rot(0.4, {1, 2, 3});
  const Eigen::Vector3d t_B = motions[0].B.translation();
  EXPECT_TRUE(MatricesNear(translation_rows.block<3, 9>(0, 0) * RowMajorVec(R), R * t_B, 1e-15));
}

// For exact data the truth (vec cRe, cte, lambda) lies in the kernel of every sum.
TEST(LinearSystemTest, TheTruthIsInTheKernels) {
  std::mt19937 rng(8);
  const Eigen::Isometry3d X = test::RandomPose(rng, 2.0, 0.2);
  const double lambda = 2.5;
  const LinearSystem system = Accumulate(ExactMotions(rng, X, 5, lambda));
  const Vector9d r = RowMajorVec(X.linear());
  Vector13d x;
  x << r, X.translation(), lambda;
  EXPECT_LT((system.rotation_normal * r).norm(), 1e-12);
  EXPECT_LT((system.translation_gram * x).norm(), 1e-12);
  EXPECT_LT((system.projected_translation_gram * x.head<12>()).norm(), 1e-12);
  // ... and sum w_A w_B^T = cRe sum w_B w_B^T, since w_A = cRe w_B.
  EXPECT_TRUE(MatricesNear(system.cross_axis_moment, X.linear() * system.robot_axis_moment, 1e-12));
}

TEST(LinearSystemTest, SolveFromTheSumsRecoversEMcForEveryScaleModel) {
  std::mt19937 rng(9);
  const Eigen::Isometry3d X = test::RandomPose(rng, 2.0, 0.2);
  for (ScaleModel model : {ScaleModel::kMetric, ScaleModel::kCommon, ScaleModel::kPerMotion}) {
    const double lambda = model == ScaleModel::kMetric ? 1.0 : 0.4;
    const LinearSystem system = Accumulate(ExactMotions(rng, X, 6, lambda));
    LinearOptions options;
    options.scale = model;
    const LinearSolution solution = SolveLinearSystem(system, 0.0, options);
    ASSERT_EQ(solution.estimate.observability, Observability::kFull) << solution.estimate.message;
    EXPECT_EQ(solution.rotation_source, RotationSource::kKernel);
    EXPECT_EQ(solution.rotation_nullity, 1);
    EXPECT_EQ(solution.translation_directions, 3);
    EXPECT_TRUE(PosesNear(solution.estimate.eMc, X.inverse(), 1e-9, 1e-9));
    if (model == ScaleModel::kCommon) {
      ASSERT_TRUE(solution.estimate.scale.has_value());
      EXPECT_NEAR(*solution.estimate.scale, lambda, 1e-9);
    }
    // Algebraic residuals of exact data vanish (to the round-off of a Gram form).
    EXPECT_LT(solution.estimate.rotation_residual_rms, 1e-6);
    EXPECT_LT(solution.estimate.translation_residual_rms, 1e-6);
  }
}

TEST(LinearSystemTest, ExponentialForgettingWeighsAMotionByBetaToItsAge) {
  std::mt19937 rng(10);
  const std::vector<Motion> old_motions = UnrelatedMotions(rng, 3);
  const std::vector<Motion> new_motions = UnrelatedMotions(rng, 2);
  const double beta = 0.8;
  LinearSystem forgetting;
  for (const Motion& motion : old_motions) {
    ForgetExponentially(beta, &forgetting);
    AddMotion(motion, &forgetting);
  }
  for (const Motion& motion : new_motions) {
    ForgetExponentially(beta, &forgetting);
    AddMotion(motion, &forgetting);
  }
  // Weighted sums: the k-th of 5 motions (0-based) weighs beta^(4 - k).
  std::vector<Motion> all = old_motions;
  all.insert(all.end(), new_motions.begin(), new_motions.end());
  Matrix9d M = Matrix9d::Zero();
  Matrix13d G = Matrix13d::Zero();
  double weight = 0.0;
  for (size_t k = 0; k < all.size(); ++k) {
    const double w = std::pow(beta, static_cast<double>(all.size() - 1 - k));
    const LinearSystem one = Accumulate({all[k]});
    M += w * one.rotation_normal;
    G += w * one.translation_gram;
    weight += w;
  }
  EXPECT_TRUE(MatricesNear(forgetting.rotation_normal, M, 1e-12 * Scale(M)));
  EXPECT_TRUE(MatricesNear(forgetting.translation_gram, G, 1e-12 * Scale(G)));
  EXPECT_NEAR(forgetting.motion_weight, weight, 1e-12);
  EXPECT_TRUE(MatricesNear(forgetting.rotation_noise_count, weight * Matrix9d::Identity(), 1e-12));
  EXPECT_EQ(forgetting.motion_count, 5);
}

// Kulhavy's directional forgetting: what the new rows Phi measure loses the share 1 - beta
// (Phi^T N' Phi = beta Phi^T N Phi), every direction v with Phi^T N v = 0 keeps its information
// (N' v = N v), and N' stays positive semi-definite.
TEST(LinearSystemTest, DirectionalForgettingForgetsOnlyWhatTheNewRowsMeasure) {
  std::mt19937 rng(11);
  const LinearSystem before = Accumulate(UnrelatedMotions(rng, 8));
  const Motion motion = UnrelatedMotions(rng, 1)[0];
  const double beta = 0.7;
  LinearSystem after = before;
  ForgetDirectionally(motion, beta, &after);

  // The translation Gram: Phi = Z^T (13x3).
  Eigen::Matrix<double, 3, 13> z = Eigen::Matrix<double, 3, 13>::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) z(r, 3 * r + c) = motion.B.translation()(c);
  }
  z.block<3, 3>(0, 9) = Eigen::Matrix3d::Identity() - motion.A.linear();
  z.col(12) = -motion.A.translation();
  const Matrix13d& N = before.translation_gram;
  const Matrix13d& N_after = after.translation_gram;
  const Eigen::Matrix3d measured = z * N * z.transpose();
  EXPECT_TRUE(MatricesNear(z * N_after * z.transpose(), beta * measured, 1e-10 * Scale(measured)));
  // v = N^-1 y with y in the kernel of Z: Z N v = Z y = 0.
  const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 13>> svd(z, Eigen::ComputeFullV);
  for (int k = 3; k < 13; ++k) {
    const Vector13d v = N.ldlt().solve(Vector13d(svd.matrixV().col(k)));
    EXPECT_TRUE(MatricesNear(N_after * v, N * v, 1e-9 * (N * v).norm())) << "direction " << k;
  }
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix13d>(N_after).eigenvalues().minCoeff(),
            -1e-12 * Scale(N));

  // The rotation normal matrix: Phi = (I - K)^T, rank 6.
  const Matrix9d rows =
      Matrix9d::Identity() - KroneckerProduct(motion.A.linear(), motion.B.linear());
  const Matrix9d rotation_measured = rows * before.rotation_normal * rows.transpose();
  EXPECT_TRUE(MatricesNear(rows * after.rotation_normal * rows.transpose(),
                           beta * rotation_measured, 1e-10 * Scale(rotation_measured)));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix9d>(after.rotation_normal).eigenvalues().minCoeff(),
            -1e-12 * Scale(before.rotation_normal));
  EXPECT_NEAR(after.motion_weight, beta * before.motion_weight, 1e-12);

  // beta = 1 forgets nothing.
  LinearSystem unchanged = before;
  ForgetDirectionally(motion, 1.0, &unchanged);
  EXPECT_TRUE(MatricesNear(unchanged.translation_gram, N, 1e-12 * Scale(N)));
  EXPECT_TRUE(MatricesNear(unchanged.rotation_noise_count, before.rotation_noise_count, 1e-12));
}

// The noise counts follow the information: a long stream of rotations about one axis keeps
// about 1 / (1 - beta) motions' worth in the directions it excites, and all of its motions in
// the kernel of its own rotation rows, which it never forgets.
TEST(LinearSystemTest, DirectionalNoiseCountsFollowWhatIsForgotten) {
  std::mt19937 rng(12);
  const Eigen::Isometry3d X = test::RandomPose(rng, 2.0, 0.2);
  LinearSystem system = Accumulate(ExactMotions(rng, X, 10));
  const double beta = 0.9;
  const int stream = 300;
  std::uniform_real_distribution<double> angle(0.2, 0.6);
  Matrix9d last_rows;
  for (int k = 0; k < stream; ++k) {
    Motion motion;
    motion.B = Pose(Rot(angle(rng), {0, 0, 1}), Eigen::Vector3d(0.1, -0.05, 0.0));
    motion.A = X * motion.B * X.inverse();
    ForgetDirectionally(motion, beta, &system);
    AddMotion(motion, &system);
    last_rows = Matrix9d::Identity() - KroneckerProduct(motion.A.linear(), motion.B.linear());
  }
  const int total = 10 + stream;
  const Eigen::JacobiSVD<Matrix9d> svd(last_rows, Eigen::ComputeFullV);
  // Excited: the row space of (I - K) (6 directions). Unexcited: its kernel (3 directions).
  for (int k = 0; k < 9; ++k) {
    const Vector9d v = svd.matrixV().col(k);
    const double count = v.dot(system.rotation_noise_count * v);
    if (k < 6) {
      EXPECT_LT(count, 3.0 / (1.0 - beta)) << "excited direction " << k;
      EXPECT_GT(count, 0.5 / (1.0 - beta)) << "excited direction " << k;
    } else {
      // (The oblique congruence moves a little of the excited directions' count here.)
      EXPECT_GT(count, 0.9 * total) << "kernel direction " << k;
      EXPECT_LT(count, 1.05 * total) << "kernel direction " << k;
    }
  }
}

// The error of eMc in the convention of HandEyeEstimate::covariance: (t - t_est, dtheta) with
// R = exp([dtheta]x) R_est, end-effector frame.
Eigen::Matrix<double, 6, 1> ErrorOf(const Eigen::Isometry3d& estimate,
                                    const Eigen::Isometry3d& truth) {
  Eigen::Matrix<double, 6, 1> error;
  error << truth.translation() - estimate.translation(),
      RotationLog(truth.linear() * estimate.linear().transpose());
  return error;
}

struct Trial {
  Eigen::Matrix<double, 6, 1> error;
  LinearUncertainty uncertainty;
};

Trial RunTrial(std::uint32_t seed, int station_count,
               PairSelection selection = PairSelection::kConsecutive) {
  sim::StationSimulationOptions options;
  options.station_count = station_count;
  options.seed = seed;
  const sim::SimulatedStations simulated = sim::SimulateStations(options);
  const std::vector<Motion> motions = MotionsFromStations(simulated.stations, selection);
  const LinearSystem system = Accumulate(motions);
  const LinearOptions linear;
  const LinearSolution solution =
      SolveLinearSystem(system, RotationNoiseFromInvariants(motions), linear);
  EXPECT_EQ(solution.estimate.observability, Observability::kFull) << "seed " << seed;
  return {ErrorOf(solution.estimate.eMc, simulated.eMc),
          UncertaintyOfLinearSolution(system, solution, linear)};
}

// The covariance is first order with independent rows, not exact (see LinearUncertainty): over
// 40 simulated calibrations (20 stations chained as keyframes are, 19 motions, 0.5 mm / 1 mrad
// camera noise) the mean squared Mahalanobis distance of the actual error, 6 for an exact
// covariance, was measured at 9.0, and the RMS errors at 1.29 (rotation) and 1.16 (translation)
// times the predicted RMS sigma (11.0, 1.38 and 1.32 with PairSelection::kConsecutiveAndLong,
// whose stations take part in four motions each): consecutive motions share a station, which
// the independent-row model does not know.
TEST(LinearSystemTest, UncertaintyPredictsTheActualErrors) {
  const int trials = 40;
  double mahalanobis = 0.0, rotation_error = 0.0, translation_error = 0.0;
  double rotation_predicted = 0.0, translation_predicted = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const Trial result = RunTrial(100 + trial, 20);
    const Eigen::Matrix<double, 6, 6>& covariance = result.uncertainty.covariance;
    ASSERT_TRUE(covariance.allFinite());
    mahalanobis += result.error.dot(covariance.ldlt().solve(result.error));
    rotation_error += result.error.tail<3>().squaredNorm();
    translation_error += result.error.head<3>().squaredNorm();
    rotation_predicted += covariance.bottomRightCorner<3, 3>().trace();
    translation_predicted += covariance.topLeftCorner<3, 3>().trace();
    EXPECT_LE(std::sqrt(covariance.bottomRightCorner<3, 3>().trace() / 3.0),
              result.uncertainty.rotation_sigma_rad * (1.0 + 1e-12));
  }
  mahalanobis /= trials;
  const double rotation_ratio = std::sqrt(rotation_error / rotation_predicted);
  const double translation_ratio = std::sqrt(translation_error / translation_predicted);
  RecordProperty("mean_mahalanobis_squared", std::to_string(mahalanobis));
  RecordProperty("rotation_error_over_sigma", std::to_string(rotation_ratio));
  RecordProperty("translation_error_over_sigma", std::to_string(translation_ratio));
  EXPECT_GT(mahalanobis, 6.0 / 3.0);
  EXPECT_LT(mahalanobis, 6.0 * 3.0);
  EXPECT_GT(rotation_ratio, 0.6);
  EXPECT_LT(rotation_ratio, 1.8);
  EXPECT_GT(translation_ratio, 0.6);
  EXPECT_LT(translation_ratio, 1.8);
}

TEST(LinearSystemTest, UncertaintyShrinksWithMoreMotions) {
  const Trial few = RunTrial(3, 6);
  const Trial many = RunTrial(3, 60);
  EXPECT_LT(many.uncertainty.rotation_sigma_rad, 0.5 * few.uncertainty.rotation_sigma_rad);
  EXPECT_LT(many.uncertainty.translation_sigma_m, 0.5 * few.uncertainty.translation_sigma_m);
}

// What is not determined has no bound: the free axis of a single-axis set, the translation of
// pure translations.
TEST(LinearSystemTest, UncertaintyOfDegenerateSolutions) {
  std::mt19937 rng(13);
  const Eigen::Isometry3d X = test::RandomPose(rng, 2.0, 0.2);
  std::vector<Motion> translations(3), one_axis(4);
  const Eigen::Vector3d steps[] = {{0.1, 0, 0}, {0, 0.1, 0.02}, {0.05, 0.05, 0.1}};
  for (int k = 0; k < 3; ++k) {
    translations[k].B = Pose(Eigen::Matrix3d::Identity(), steps[k]);
    translations[k].A = X * translations[k].B * X.inverse();
  }
  for (int k = 0; k < 4; ++k) {
    one_axis[k].B = Pose(Rot(0.3 + 0.2 * k, {0, 0, 1}), Eigen::Vector3d(0.05 * k, 0.1, 0.0));
    one_axis[k].A = X * one_axis[k].B * X.inverse();
  }
  const LinearOptions linear;
  {
    const LinearSystem system = Accumulate(translations);
    const LinearSolution solution = SolveLinearSystem(system, 0.0, linear);
    ASSERT_EQ(solution.estimate.observability, Observability::kRotationOnly);
    EXPECT_EQ(solution.rotation_source, RotationSource::kTranslations);
    const LinearUncertainty uncertainty = UncertaintyOfLinearSolution(system, solution, linear);
    EXPECT_LT(uncertainty.rotation_sigma_rad, 1e-6);
    EXPECT_TRUE(std::isinf(uncertainty.translation_sigma_m));
    EXPECT_TRUE(uncertainty.covariance.topRows<3>().isZero(0.0));
  }
  {
    const LinearSystem system = Accumulate(one_axis);
    const LinearSolution solution = SolveLinearSystem(system, 0.0, linear);
    ASSERT_EQ(solution.estimate.observability, Observability::kTranslationUpToLine);
    EXPECT_EQ(solution.rotation_source, RotationSource::kSingleAxis);
    const LinearUncertainty uncertainty = UncertaintyOfLinearSolution(system, solution, linear);
    EXPECT_LT(uncertainty.rotation_sigma_rad, 1e-6);
    EXPECT_LT(uncertainty.translation_sigma_m, 1e-6);
    // Nothing along the free axis.
    const Eigen::Vector3d n = *solution.estimate.free_translation_axis;
    EXPECT_LT(std::abs(n.dot(uncertainty.covariance.topLeftCorner<3, 3>() * n)), 1e-24);
  }
  // Nothing solved, nothing bounded.
  const LinearSolution nothing = SolveLinearSystem(LinearSystem(), 0.0, linear);
  EXPECT_EQ(nothing.estimate.observability, Observability::kUnobservable);
  EXPECT_TRUE(
      std::isinf(UncertaintyOfLinearSolution(LinearSystem(), nothing, linear).rotation_sigma_rad));
}

}  // namespace
}  // namespace eyeloop::calib
