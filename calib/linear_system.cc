#include "calib/linear_system.h"

#include "core/rotation.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>

namespace eyeloop::calib {
namespace {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix13d = Eigen::Matrix<double, 13, 13>;
using Vector13d = Eigen::Matrix<double, 13, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
// Small systems of at most 7 unknowns, with fixed capacity so that solving allocates nothing.
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 7, 7>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 7, 1>;
using Basis3 = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3>;

// Offsets of the joint unknowns x = (vec cRe, cte, lambda).
constexpr int kTranslationOffset = 9;
constexpr int kScaleIndex = 12;

// Round-off in 2mI - sum(K + K^T) is about eps * 4m; eigenvalues below this per-motion floor
// count as zero even for exact data. (A 1e-5 rad rotation still adds 1e-10.)
constexpr double kNumericalFloorPerMotion = 1e-12;

// Residual variances are clamped to this before they divide: exact data give zero residuals,
// and the covariance is then of the order of round-off instead of a division by zero.
constexpr double kSmallestVariance = 1e-30;

// R_A (x) R_B, RR-3507's Kronecker product: block (i, j) is A(i, j) * B.
Matrix9d Kronecker(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  Matrix9d k;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) k.block<3, 3>(3 * i, 3 * j) = a(i, j) * b;
  }
  return k;
}

// RR-3507's row-major vec.
Vector9d Vec(const Eigen::Matrix3d& m) {
  Vector9d v;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) v(3 * i + j) = m(i, j);
  }
  return v;
}

// The floors of the eigen-directions (columns of `eigenvectors`): `per_count` times the noise
// count along each.
template <int N>
Eigen::Matrix<double, N, 1> Floors(const Eigen::Matrix<double, N, N>& eigenvectors,
                                   const Eigen::Matrix<double, N, N>& noise_count,
                                   double per_count) {
  Eigen::Matrix<double, N, 1> floors;
  for (int i = 0; i < N; ++i) {
    floors(i) =
        per_count * std::max(0.0, eigenvectors.col(i).dot(noise_count * eigenvectors.col(i)));
  }
  return floors;
}

// The number of eigenvalues (ascending) at or below their floors, counted from the smallest.
template <typename Vector>
int CountBelow(const Vector& ascending_eigenvalues, const Vector& floors) {
  int count = 0;
  while (count < ascending_eigenvalues.size() && ascending_eigenvalues(count) <= floors(count)) {
    ++count;
  }
  return count;
}

// Z = [I3 (x) t_B^T | I3 - R_A | -t_A]: Z x = cRe t_B + (I - R_A) cte - lambda t_A.
Eigen::Matrix<double, 3, 13> TranslationRows(const Motion& motion) {
  Eigen::Matrix<double, 3, 13> rows = Eigen::Matrix<double, 3, 13>::Zero();
  for (int r = 0; r < 3; ++r) rows.block<1, 3>(r, 3 * r) = motion.B.translation().transpose();
  rows.block<3, 3>(0, kTranslationOffset) = Eigen::Matrix3d::Identity() - motion.A.linear();
  rows.col(kScaleIndex) = -motion.A.translation();
  return rows;
}

// Z^T Z for Z = TranslationRows(motion), from its blocks [I3 (x) t_B^T | I - R_A | -t_A]: about
// 80 products instead of the 507 of the dense product (the solve time is mostly this, per
// motion).
Matrix13d TranslationGramOf(const Motion& motion) {
  const Eigen::Vector3d t_B = motion.B.translation();
  const Eigen::Matrix3d M = Eigen::Matrix3d::Identity() - motion.A.linear();
  const Eigen::Vector3d c = -motion.A.translation();
  const Eigen::Matrix3d t_B_outer = t_B * t_B.transpose();
  Matrix13d gram = Matrix13d::Zero();
  for (int r = 0; r < 3; ++r) {
    gram.block<3, 3>(3 * r, 3 * r) = t_B_outer;
    gram.block<3, 3>(3 * r, kTranslationOffset) = t_B * M.row(r);
    gram.block<3, 1>(3 * r, kScaleIndex) = c(r) * t_B;
  }
  gram.block<3, 3>(kTranslationOffset, kTranslationOffset) = M.transpose() * M;
  gram.block<3, 1>(kTranslationOffset, kScaleIndex) = M.transpose() * c;
  gram(kScaleIndex, kScaleIndex) = c.squaredNorm();
  gram.triangularView<Eigen::StrictlyLower>() = gram.transpose();
  return gram;
}

// Z_P^T Z_P for Z_P = ProjectedTranslationRows(motion) = P Z', P = I - u u^T a projector:
// Z'^T Z' - v v^T with v = Z'^T u, Z'^T Z' the first 12 rows and columns of `gram`.
Matrix12d ProjectedTranslationGramOf(const Motion& motion, const Matrix13d& gram) {
  const Eigen::Vector3d t_A = motion.A.translation();
  if (!(t_A.norm() > 0.0)) return gram.topLeftCorner<12, 12>();
  const Eigen::Vector3d u = t_A.normalized();
  Vector12d v;
  for (int r = 0; r < 3; ++r) v.segment<3>(3 * r) = u(r) * motion.B.translation();
  v.tail<3>() = (Eigen::Matrix3d::Identity() - motion.A.linear()).transpose() * u;
  return gram.topLeftCorner<12, 12>() - v * v.transpose();
}

// P Z' with Z' the first 12 columns of Z and P = I - u u^T removing the direction of t_A.
Eigen::Matrix<double, 3, 12> ProjectedTranslationRows(const Motion& motion) {
  const Eigen::Matrix<double, 3, 12> rows = TranslationRows(motion).leftCols<12>();
  const Eigen::Vector3d t_A = motion.A.translation();
  if (!(t_A.norm() > 0.0)) return rows;
  const Eigen::Vector3d u = t_A.normalized();
  return rows - u * (u.transpose() * rows);
}

template <int N>
void Symmetrize(Eigen::Matrix<double, N, N>* m) {
  const Eigen::Matrix<double, N, N> transpose = m->transpose();
  *m = 0.5 * (*m + transpose);
}

// N <- L N L^T and C <- L C L^T with L = I - (1 - sqrt(factor)) N Phi S^+ Phi^T, S = Phi^T N Phi:
// since S^+ S S^+ = S^+, L N L^T = N - (1 - factor) N Phi S^+ Phi^T N. Directions in which S is
// below round-off are directions that N knows nothing about along the new rows: nothing to
// forget there.
template <int N, int R>
void ForgetAlong(const Eigen::Matrix<double, N, R>& phi, double factor,
                 Eigen::Matrix<double, N, N>* information, Eigen::Matrix<double, N, N>* count) {
  const Eigen::Matrix<double, N, R> n_phi = *information * phi;
  Eigen::Matrix<double, R, R> s = phi.transpose() * n_phi;
  Symmetrize(&s);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, R, R>> eigen(s);
  const double largest = eigen.eigenvalues().maxCoeff();
  if (!(largest > 0.0)) return;
  Eigen::Matrix<double, R, 1> inverse = Eigen::Matrix<double, R, 1>::Zero();
  for (int i = 0; i < R; ++i) {
    if (eigen.eigenvalues()(i) > 1e-10 * largest) inverse(i) = 1.0 / eigen.eigenvalues()(i);
  }
  const Eigen::Matrix<double, N, R> n_phi_v = n_phi * eigen.eigenvectors();
  const Eigen::Matrix<double, R, N> phi_v = eigen.eigenvectors().transpose() * phi.transpose();
  Eigen::Matrix<double, N, N> L = Eigen::Matrix<double, N, N>::Identity();
  L.noalias() -= (1.0 - std::sqrt(factor)) * n_phi_v * inverse.asDiagonal() * phi_v;
  Eigen::Matrix<double, N, N> transformed = L * *information * L.transpose();
  Symmetrize(&transformed);
  *information = transformed;
  transformed = L * *count * L.transpose();
  Symmetrize(&transformed);
  *count = transformed;
}

// The inverse of a symmetric positive definite matrix, or false when it is singular to working
// precision. Scaled to a unit diagonal first (Jacobi), so that unknowns of very different
// information (a rotation fixed by (3.13), a translation by the noisier (3.14)) do not look
// singular together.
bool InvertPositiveDefinite(const SmallMatrix& m, SmallMatrix* inverse) {
  const SmallVector diagonal = m.diagonal();
  if (!(diagonal.minCoeff() > 0.0) || !m.allFinite()) return false;
  const SmallVector scale = diagonal.cwiseSqrt().cwiseInverse();
  const SmallMatrix scaled = scale.asDiagonal() * m * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<SmallMatrix> eigen(scaled);
  const double largest = eigen.eigenvalues().maxCoeff();
  if (!(largest > 0.0) || !(eigen.eigenvalues().minCoeff() > 1e-14 * largest)) return false;
  *inverse = scale.asDiagonal() * eigen.eigenvectors() *
             eigen.eigenvalues().cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose() *
             scale.asDiagonal();
  return true;
}

// x^T G x, clamped at zero (a Gram form is non-negative; round-off can make it slightly less).
template <typename Matrix, typename Vector>
double Energy(const Matrix& gram, const Vector& x) {
  return std::max(0.0, x.dot(gram * x));
}

// The number of motions whose noise the residual x^T N x holds: the noise count along x (the
// motion count without forgetting; with directional forgetting the solution's direction, never
// re-excited, keeps far more than motion_weight).
template <int N>
double CountAlong(const Eigen::Matrix<double, N, N>& noise_count,
                  const Eigen::Matrix<double, N, 1>& x) {
  const double norm2 = x.squaredNorm();
  return norm2 > 0.0 ? std::max(1.0, x.dot(noise_count * x) / norm2) : 1.0;
}

struct TranslationSolution {
  int determined_directions = 0;
  Eigen::Vector3d cte = Eigen::Vector3d::Zero();  // cte, perpendicular to the free axis
  Eigen::Vector3d free_axis_c = Eigen::Vector3d::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();
  Eigen::Vector3d floors = Eigen::Vector3d::Zero();
  std::optional<double> scale;
  bool scale_observable = true;
};

// (3.14), (4.3) or (4.4) given cRe; only the directions of cte that the motions excite beyond
// `floor`, at most `max_directions` of them, are solved for, the others are left at zero and
// reported.
TranslationSolution SolveTranslation(const LinearSystem& system, const Eigen::Matrix3d& cRe,
                                     ScaleModel scale_model, double floor_per_count, double factor,
                                     int max_directions) {
  const Matrix13d& G = system.translation_gram;
  const Matrix12d& G_P = system.projected_translation_gram;
  const bool per_motion = scale_model == ScaleModel::kPerMotion;
  const bool common = scale_model == ScaleModel::kCommon;
  TranslationSolution solution;
  // For kPerMotion the scale of each motion is eliminated with the projector P_k that removes
  // the direction of t~_A (Schur complement), so the normal matrix stays 3x3.
  const Eigen::Matrix3d normal =
      per_motion ? Eigen::Matrix3d(G_P.block<3, 3>(kTranslationOffset, kTranslationOffset))
                 : Eigen::Matrix3d(G.block<3, 3>(kTranslationOffset, kTranslationOffset));
  const Eigen::Matrix3d noise_count =
      per_motion ? Eigen::Matrix3d(system.projected_translation_noise_count.block<3, 3>(
                       kTranslationOffset, kTranslationOffset))
                 : Eigen::Matrix3d(system.translation_noise_count.block<3, 3>(kTranslationOffset,
                                                                              kTranslationOffset));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(normal);
  solution.eigenvalues = eigen.eigenvalues();
  solution.floors = Floors<3>(eigen.eigenvectors(), noise_count, floor_per_count);
  solution.determined_directions =
      std::min(max_directions, 3 - CountBelow(solution.eigenvalues, solution.floors));
  solution.free_axis_c = eigen.eigenvectors().col(0);
  const int d = solution.determined_directions;
  if (d < 2) {
    solution.scale_observable = false;
    return solution;
  }
  // Parametrise cte = U a over the determined directions; the unknowns (a, [lambda]) enter the
  // joint coordinates through T, the known part (vec cRe, 0, [1]) through `known`.
  const Basis3 U = eigen.eigenvectors().rightCols(d);
  const Vector9d r = Vec(cRe);
  const int unknowns = d + (common ? 1 : 0);
  SmallMatrix normal_reduced;
  SmallVector rhs;
  if (per_motion) {
    Eigen::Matrix<double, 12, Eigen::Dynamic, 0, 12, 3> T =
        Eigen::Matrix<double, 12, Eigen::Dynamic, 0, 12, 3>::Zero(12, d);
    T.middleRows(kTranslationOffset, 3) = U;
    Vector12d known = Vector12d::Zero();
    known.head<9>() = r;
    normal_reduced = T.transpose() * G_P * T;
    rhs = -(T.transpose() * (G_P * known));
  } else {
    Eigen::Matrix<double, 13, Eigen::Dynamic, 0, 13, 4> T =
        Eigen::Matrix<double, 13, Eigen::Dynamic, 0, 13, 4>::Zero(13, unknowns);
    T.block(kTranslationOffset, 0, 3, d) = U;
    if (common) T(kScaleIndex, d) = 1.0;
    Vector13d known = Vector13d::Zero();
    known.head<9>() = r;
    if (!common) known(kScaleIndex) = 1.0;
    normal_reduced = T.transpose() * G * T;
    rhs = -(T.transpose() * (G * known));
  }
  const SmallVector x = normal_reduced.ldlt().solve(rhs);
  solution.cte = U * x.head(d);

  if (scale_model == ScaleModel::kMetric) return solution;
  // The scale is seen only through the robot's translations (RR-3507 4.2): when they are no larger
  // than what the fit leaves unexplained, the scale is unobservable. Both are compared per
  // motion they hold (the same m without forgetting).
  Vector13d robot_part = Vector13d::Zero();
  robot_part.head<9>() = r;
  const double robot_energy = Energy(G, robot_part);
  const double robot_count = CountAlong<13>(system.translation_noise_count, robot_part);
  double residual = 0.0, residual_count = 1.0;
  if (common) {
    Vector13d full;
    full << r, solution.cte, x(d);
    residual = Energy(G, full);
    residual_count = CountAlong<13>(system.translation_noise_count, full);
  } else {
    Vector12d full;
    full << r, solution.cte;
    residual = Energy(G_P, full);
    residual_count = CountAlong<12>(system.projected_translation_noise_count, full);
  }
  solution.scale_observable =
      robot_energy / robot_count > factor * residual / residual_count + kNumericalFloorPerMotion;
  if (solution.scale_observable && common) solution.scale = x(d);
  return solution;
}

// Pure translations (rows I3 (x) t_B^T of 3.7): cRe t_B = scale * t~_A, solved by orthogonal
// Procrustes on H = sum t~_A t_B^T (a block of G). Returns false when the translations span
// fewer than two directions.
bool SolvePureTranslations(const LinearSystem& system, Eigen::Matrix3d* cRe) {
  const Matrix13d& G = system.translation_gram;
  Eigen::Matrix3d H;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) H(i, j) = -G(3 * i + j, kScaleIndex);
  }
  const double robot_square_sum = G.topLeftCorner<3, 3>().trace();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  S(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  *cRe = svd.matrixU() * S * svd.matrixV().transpose();
  // Judge the second direction against what the fit leaves unexplained.
  const double camera_square_sum = G(kScaleIndex, kScaleIndex);
  const double scale =
      camera_square_sum > 0.0 ? svd.singularValues().sum() / camera_square_sum : 0.0;
  Vector13d x = Vector13d::Zero();
  x.head<9>() = Vec(*cRe);
  x(kScaleIndex) = scale;
  // The noise of H: the residual per motion (over the motions it holds) times the robot's
  // translations.
  const double residual = Energy(G, x);
  const double noise_in_H = std::sqrt(
      residual / (3.0 * CountAlong<13>(system.translation_noise_count, x)) * robot_square_sum);
  const double sigma = svd.singularValues()(1) * scale;  // in robot units
  return svd.singularValues()(0) > 0.0 &&
         sigma > 3.0 * noise_in_H + 1e-12 * svd.singularValues()(0) * scale;
}

// The principal direction of a moment sum w w^T, or zero when it has none.
Eigen::Vector3d PrincipalAxis(const Eigen::Matrix3d& moment) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(moment);
  if (!(eigen.eigenvalues()(2) > 0.0)) return Eigen::Vector3d::Zero();
  return eigen.eigenvectors().col(2);
}

// One rotation axis (Table 3.1, the "cte(alpha)" cells): every R_A = Rot(n_A, theta_k) and
// R_B = Rot(n_B, theta_k), so the rotations solving (3.13) are cRe = Q Rot(n_B, phi) with Q any
// rotation taking n_B to n_A. The axes are the principal directions of sum w w^T (no sign to
// choose per motion), oriented so that n_A^T (sum w_A w_B^T) n_B > 0, as w_A = cRe w_B makes it.
// Since cRe = cos phi Q (I - n n^T) + sin phi Q [n]x + Q n n^T (n = n_B), the translation rows of
// (3.12), cRe t_B + (I - R_A) cte = lambda t~_A, are linear in (cos phi, sin phi, cte, lambda)
// and are the rows Z T for a fixed T; cte along n_A is free. Solved as the null vector of the
// homogeneous system (so planar robot translations, which carry no n_A component, work), then
// normalised to cos^2 + sin^2 = 1. Returns false when the translations do not fix phi.
bool SolveSingleAxisRotation(const LinearSystem& system, ScaleModel scale_model, double factor,
                             Eigen::Matrix3d* cRe) {
  const Eigen::Vector3d n_B = PrincipalAxis(system.robot_axis_moment);
  Eigen::Vector3d n_A = PrincipalAxis(system.camera_axis_moment);
  if (n_B.squaredNorm() == 0.0 || n_A.squaredNorm() == 0.0) return false;
  if (n_A.dot(system.cross_axis_moment * n_B) < 0.0) n_A = -n_A;
  const Eigen::Matrix3d Q = Eigen::Quaterniond::FromTwoVectors(n_B, n_A).toRotationMatrix();

  // Basis of the plane perpendicular to n_A for cte.
  const Eigen::JacobiSVD<Eigen::Matrix3d> plane(n_A * n_A.transpose(), Eigen::ComputeFullU);
  const Eigen::Matrix<double, 3, 2> U = plane.matrixU().rightCols<2>();

  const Eigen::Matrix3d along = n_B * n_B.transpose();
  const Vector9d v_cos = Vec(Q * (Eigen::Matrix3d::Identity() - along));
  const Vector9d v_sin = Vec(Q * Skew(n_B));
  const Vector9d v_axis = Vec(Q * along);

  // Unknowns: cos phi, sin phi, cte in the plane (2), [lambda,] w (the known-term coefficient).
  const bool common = scale_model == ScaleModel::kCommon;
  const int unknowns = common ? 6 : 5;
  SmallMatrix gram;
  // The noise count along a direction y of the unknowns, T y in the joint coordinates.
  std::function<double(const SmallVector&)> count_along;
  if (scale_model == ScaleModel::kPerMotion) {
    Eigen::Matrix<double, 12, 5> T = Eigen::Matrix<double, 12, 5>::Zero();
    T.block<9, 1>(0, 0) = v_cos;
    T.block<9, 1>(0, 1) = v_sin;
    T.block<3, 2>(kTranslationOffset, 2) = U;
    T.block<9, 1>(0, 4) = v_axis;
    gram = T.transpose() * system.projected_translation_gram * T;
    count_along = [&system, T](const SmallVector& y) {
      return CountAlong<12>(system.projected_translation_noise_count, Vector12d(T * y));
    };
  } else {
    Eigen::Matrix<double, 13, Eigen::Dynamic, 0, 13, 6> T =
        Eigen::Matrix<double, 13, Eigen::Dynamic, 0, 13, 6>::Zero(13, unknowns);
    T.block<9, 1>(0, 0) = v_cos;
    T.block<9, 1>(0, 1) = v_sin;
    T.block<3, 2>(kTranslationOffset, 2) = U;
    if (common) {
      T(kScaleIndex, 4) = 1.0;  // -lambda t~_A
      T.block<9, 1>(0, 5) = v_axis;
    } else {
      T.block<9, 1>(0, 4) = v_axis;  // the known term Q n n^T t_B - t~_A
      T(kScaleIndex, 4) = 1.0;
    }
    gram = T.transpose() * system.translation_gram * T;
    count_along = [&system, T](const SmallVector& y) {
      return CountAlong<13>(system.translation_noise_count, Vector13d(T * y));
    };
  }
  // Scale the columns to unit RMS so that the eigenvalue test compares like with like.
  const double m = system.motion_weight;
  SmallVector column_scale(unknowns);
  for (int j = 0; j < unknowns; ++j) {
    column_scale(j) = gram(j, j) > 0.0 ? std::sqrt(m / gram(j, j)) : 1.0;
  }
  const SmallMatrix scaled = column_scale.asDiagonal() * gram * column_scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<SmallMatrix> eigen(scaled);
  // Per motion held in each direction (m for both without forgetting).
  const double smallest = std::max(0.0, eigen.eigenvalues()(0)) /
                          count_along(column_scale.asDiagonal() * eigen.eigenvectors().col(0));
  const double second =
      eigen.eigenvalues()(1) / count_along(column_scale.asDiagonal() * eigen.eigenvectors().col(1));
  if (!(second > factor * smallest && second > kNumericalFloorPerMotion)) return false;
  const SmallVector x = column_scale.asDiagonal() * eigen.eigenvectors().col(0);
  const double w = x(unknowns - 1);
  if (std::hypot(x(0), x(1)) == 0.0 || w == 0.0) return false;
  // The known term enters with coefficient +1, which fixes the sign of the null vector.
  const double phi = std::atan2(x(1) / w, x(0) / w);
  *cRe = Q * Eigen::AngleAxisd(phi, n_B).toRotationMatrix();
  return true;
}

// The residual energies of the two systems at the solution, and their motion counts.
struct Residuals {
  double rotation_energy = 0.0, rotation_count = 1.0;
  double translation_energy = 0.0, translation_count = 1.0;
};

Residuals ResidualsAt(const LinearSystem& system, const Eigen::Matrix3d& cRe,
                      const Eigen::Vector3d& cte, double lambda, bool per_motion_scales) {
  Residuals residuals;
  const Vector9d r = Vec(cRe);
  residuals.rotation_energy = Energy(system.rotation_normal, r);
  residuals.rotation_count = CountAlong<9>(system.rotation_noise_count, r);
  if (per_motion_scales) {
    Vector12d x;
    x << r, cte;
    residuals.translation_energy = Energy(system.projected_translation_gram, x);
    residuals.translation_count = CountAlong<12>(system.projected_translation_noise_count, x);
  } else {
    Vector13d x;
    x << r, cte, lambda;
    residuals.translation_energy = Energy(system.translation_gram, x);
    residuals.translation_count = CountAlong<13>(system.translation_noise_count, x);
  }
  return residuals;
}

// The algebraic residuals (see LinearSolution::estimate).
void FillAlgebraicResiduals(const Residuals& residuals, HandEyeEstimate* estimate) {
  const double rotation_mean = residuals.rotation_energy / residuals.rotation_count;
  estimate->rotation_residual_rms = 2.0 * std::asin(std::min(1.0, std::sqrt(rotation_mean / 8.0)));
  estimate->translation_residual_rms =
      std::sqrt(residuals.translation_energy / residuals.translation_count);
}

// d vec(exp([theta]x) R) / d theta at 0: column k is vec([e_k]x R).
Eigen::Matrix<double, 9, 3> RotationJacobian(const Eigen::Matrix3d& R) {
  Eigen::Matrix<double, 9, 3> J;
  for (int k = 0; k < 3; ++k) J.col(k) = Vec(Skew(Eigen::Vector3d::Unit(k)) * R);
  return J;
}

// AddMotion without the noise counts and the motion tallies.
void AddMotionSums(const Motion& motion, LinearSystem* system) {
  const Matrix9d k = Kronecker(motion.A.linear(), motion.B.linear());
  // (I - K)^T (I - K) = 2I - K - K^T, K being orthogonal.
  system->rotation_normal += 2.0 * Matrix9d::Identity() - k - k.transpose();
  const Matrix13d gram = TranslationGramOf(motion);
  system->translation_gram += gram;
  system->projected_translation_gram += ProjectedTranslationGramOf(motion, gram);
  const Eigen::Vector3d w_A = RotationLog(motion.A.linear());
  const Eigen::Vector3d w_B = RotationLog(motion.B.linear());
  system->camera_axis_moment += w_A * w_A.transpose();
  system->robot_axis_moment += w_B * w_B.transpose();
  system->cross_axis_moment += w_A * w_B.transpose();
}

// `count` motions of weight 1: each adds I to every noise count.
void AddCounts(std::int64_t count, LinearSystem* system) {
  const double weight = static_cast<double>(count);
  system->rotation_noise_count.diagonal().array() += weight;
  system->translation_noise_count.diagonal().array() += weight;
  system->projected_translation_noise_count.diagonal().array() += weight;
  system->motion_weight += weight;
  system->motion_count += count;
}

}  // namespace

void AddMotion(const Motion& motion, LinearSystem* system) {
  AddMotionSums(motion, system);
  AddCounts(1, system);
}

void AddMotions(const std::vector<Motion>& motions, LinearSystem* system) {
  for (const Motion& motion : motions) AddMotionSums(motion, system);
  AddCounts(static_cast<std::int64_t>(motions.size()), system);
}

void ForgetExponentially(double factor, LinearSystem* system) {
  system->rotation_normal *= factor;
  system->translation_gram *= factor;
  system->projected_translation_gram *= factor;
  system->camera_axis_moment *= factor;
  system->robot_axis_moment *= factor;
  system->cross_axis_moment *= factor;
  system->rotation_noise_count *= factor;
  system->translation_noise_count *= factor;
  system->projected_translation_noise_count *= factor;
  system->motion_weight *= factor;
}

void ForgetDirectionally(const Motion& motion, double factor, LinearSystem* system) {
  const Matrix9d rotation_rows =
      Matrix9d::Identity() - Kronecker(motion.A.linear(), motion.B.linear());
  ForgetAlong<9, 9>(rotation_rows.transpose(), factor, &system->rotation_normal,
                    &system->rotation_noise_count);
  ForgetAlong<13, 3>(TranslationRows(motion).transpose(), factor, &system->translation_gram,
                     &system->translation_noise_count);
  ForgetAlong<12, 3>(ProjectedTranslationRows(motion).transpose(), factor,
                     &system->projected_translation_gram,
                     &system->projected_translation_noise_count);
  system->camera_axis_moment *= factor;
  system->robot_axis_moment *= factor;
  system->cross_axis_moment *= factor;
  system->motion_weight *= factor;
}

LinearSolution SolveLinearSystem(const LinearSystem& system, double rotation_noise_rad,
                                 const LinearOptions& options) {
  LinearSolution solution;
  HandEyeEstimate& estimate = solution.estimate;
  estimate.method = "linear";
  estimate.motion_count = static_cast<int>(system.motion_count);
  if (system.motion_count == 0) {
    estimate.message = "no motion: at least two stations are needed";
    return solution;
  }
  const double sigma = rotation_noise_rad;
  // A noisy motion adds about 2 sigma^2 to the eigenvalue of a kernel direction of (3.13) and
  // of (3.14) (||I - exp([delta])||_F^2 / 3 for a unit vec(cRe) / sqrt(3)); a direction holds
  // v^T C v motions' worth of it.
  const double floor_per_count =
      options.determinacy_factor * (2.0 * sigma * sigma + kNumericalFloorPerMotion);

  const Eigen::SelfAdjointEigenSolver<Matrix9d> rotation_eigen(system.rotation_normal);
  solution.rotation_eigenvalues = rotation_eigen.eigenvalues();
  solution.rotation_floors =
      Floors<9>(rotation_eigen.eigenvectors(), system.rotation_noise_count, floor_per_count);
  // Data less consistent than their own invariants suggest still have a best-fitting kernel. A
  // robot that turned about one axis leaves (3.13) a kernel of at least two dimensions and the
  // translation along the axis free (Table 3.1), however its cameras' noise spreads their axes:
  // its second axis must stand above that noise too, or the noise would pick the kernel vector
  // (and with it the rotation about the axis) and the translation along the axis. The robot's
  // axis moment holds every motion only without forgetting (directional forgetting keeps in
  // the sums what a stream about one axis cannot replace, but not in that moment).
  const bool unforgotten = system.motion_weight == static_cast<double>(system.motion_count);
  const bool robot_turns_about_one_axis =
      unforgotten &&
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(system.robot_axis_moment).eigenvalues()(1) <=
          system.motion_weight * floor_per_count / 2.0;
  const int rotation_nullity =
      std::max(robot_turns_about_one_axis ? 2 : 1,
               CountBelow(solution.rotation_eigenvalues, solution.rotation_floors));
  solution.rotation_nullity = rotation_nullity;

  Eigen::Matrix3d cRe;
  RotationSource source = RotationSource::kNone;
  if (rotation_nullity == 1) {
    cRe = RotationFromKernelVector(rotation_eigen.eigenvectors().col(0));
    source = RotationSource::kKernel;
  } else if (rotation_nullity == 9) {
    if (!SolvePureTranslations(system, &cRe)) {
      estimate.message =
          "no motion rotates, and the translations span fewer than two independent directions: "
          "the rotation is not determined (Table 3.1 needs independent translations)";
      return solution;
    }
    source = RotationSource::kTranslations;
  } else {
    if (!SolveSingleAxisRotation(system, options.scale, options.determinacy_factor, &cRe)) {
      estimate.message =
          "every motion rotates about one axis and the translations do not fix the rotation "
          "about it: the hand-eye rotation is not determined";
      return solution;
    }
    source = RotationSource::kSingleAxis;
  }
  solution.rotation_source = source;
  solution.cRe = cRe;

  const Matrix13d& G = system.translation_gram;
  TranslationSolution translation;
  if (source == RotationSource::kTranslations) {
    translation.determined_directions = 0;
    if (options.scale == ScaleModel::kCommon) {
      // sum t~_A . cRe t_B over sum |t~_A|^2.
      const double numerator = -Vec(cRe).dot(G.block<9, 1>(0, kScaleIndex));
      translation.scale = numerator / G(kScaleIndex, kScaleIndex);
    }
  } else {
    translation = SolveTranslation(system, cRe, options.scale, floor_per_count,
                                   options.determinacy_factor, robot_turns_about_one_axis ? 2 : 3);
  }
  solution.translation_eigenvalues = translation.eigenvalues;
  solution.translation_floors = translation.floors;
  solution.translation_directions = translation.determined_directions;
  solution.cte = translation.cte;
  solution.lambda = translation.scale.value_or(1.0);

  // Report eMc = inv(X), X = cMe = (cRe, cte).
  estimate.eMc.linear() = cRe.transpose();
  estimate.eMc.translation() = -cRe.transpose() * translation.cte;
  estimate.decoupled = G.topLeftCorner<3, 3>().trace() == 0.0;  // every t_B = 0
  estimate.scale = translation.scale;
  estimate.scale_observable = options.scale == ScaleModel::kMetric || translation.scale_observable;
  FillAlgebraicResiduals(
      ResidualsAt(system, cRe, translation.cte, solution.lambda,
                  options.scale == ScaleModel::kPerMotion && translation.scale_observable),
      &estimate);

  if (translation.determined_directions == 3) {
    estimate.observability = Observability::kFull;
  } else if (translation.determined_directions == 2) {
    estimate.observability = Observability::kTranslationUpToLine;
    estimate.free_translation_axis = cRe.transpose() * translation.free_axis_c;
    estimate.message =
        "every motion rotates about the same axis: the translation is known only up to a line "
        "along it (RR-3507 Table 3.1)";
  } else {
    estimate.observability = Observability::kRotationOnly;
    estimate.eMc.translation().setZero();
    estimate.message = source == RotationSource::kTranslations
                           ? "pure translations: only the rotation is determined (RR-3507 3.2.2)"
                           : "the rotations are too small against the noise to determine the "
                             "translation: only the rotation is determined";
  }
  if (!estimate.scale_observable && options.scale != ScaleModel::kMetric) {
    estimate.scale.reset();
    if (estimate.observability != Observability::kRotationOnly) {
      // Without the scale, cte is known only up to that same factor (RR-3507 4.2).
      estimate.observability = Observability::kRotationOnly;
      estimate.eMc.translation().setZero();
      estimate.free_translation_axis.reset();
    }
    estimate.message =
        "the robot only rotates, so the scale of the camera translations is unobservable "
        "(RR-3507 4.2): the rotation is determined, the translation and the scale are not";
  }
  return solution;
}

double LargestSigma(const Eigen::Matrix3d& covariance) {
  return std::sqrt(std::max(
      0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvalues().maxCoeff()));
}

LinearUncertainty UncertaintyOfLinearSolution(const LinearSystem& system,
                                              const LinearSolution& solution,
                                              const LinearOptions& options) {
  LinearUncertainty uncertainty;
  const HandEyeEstimate& estimate = solution.estimate;
  if (solution.rotation_source == RotationSource::kNone || !estimate.IsRotationUsable()) {
    return uncertainty;
  }
  const Eigen::Matrix3d& cRe = solution.cRe;
  const Eigen::Vector3d& cte = solution.cte;
  // The rotation unknowns in the eigenbasis V of (3.13)'s information, theta = V theta': for a
  // single axis one of them is the rotation about that axis, which only (3.14) fixes, and the
  // unit-diagonal scaling can then tell it from the two that (3.13) fixes.
  const Eigen::Matrix<double, 9, 3> J_theta = RotationJacobian(cRe);
  const Eigen::Matrix3d V = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
                                J_theta.transpose() * system.rotation_normal * J_theta)
                                .eigenvectors();
  const Eigen::Matrix<double, 9, 3> J = J_theta * V;

  // The translation unknowns that were determined: cte = U a, and the common scale.
  int d = 0;
  Basis3 U(3, 0);
  if (estimate.observability == Observability::kFull) {
    d = 3;
    U = Eigen::Matrix3d::Identity();
  } else if (estimate.observability == Observability::kTranslationUpToLine) {
    d = 2;
    const Eigen::Vector3d free_c = cRe * estimate.free_translation_axis.value();
    const Eigen::JacobiSVD<Eigen::Matrix3d> plane(free_c * free_c.transpose(), Eigen::ComputeFullU);
    U = plane.matrixU().rightCols<2>();
  }
  const bool per_motion = options.scale == ScaleModel::kPerMotion;
  const bool common = options.scale == ScaleModel::kCommon && estimate.scale.has_value();
  const int p = d + (common ? 1 : 0);
  const int n = 3 + p;  // (theta, a, [lambda])

  // Information of the translation rows in (theta, a, [lambda]): A = T^T G T.
  SmallMatrix A;
  if (per_motion) {
    Eigen::Matrix<double, 12, Eigen::Dynamic, 0, 12, 6> T =
        Eigen::Matrix<double, 12, Eigen::Dynamic, 0, 12, 6>::Zero(12, n);
    T.block<9, 3>(0, 0) = J;
    T.block(kTranslationOffset, 3, 3, d) = U;
    A = T.transpose() * system.projected_translation_gram * T;
  } else {
    Eigen::Matrix<double, 13, Eigen::Dynamic, 0, 13, 7> T =
        Eigen::Matrix<double, 13, Eigen::Dynamic, 0, 13, 7>::Zero(13, n);
    T.block<9, 3>(0, 0) = J;
    T.block(kTranslationOffset, 3, 3, d) = U;
    if (common) T(kScaleIndex, 3 + d) = 1.0;
    A = T.transpose() * system.translation_gram * T;
  }
  // Row variances from the residuals, over the motions whose noise they hold. A motion's
  // residual of (3.13), vec(cRe - R_A cRe R_B^T) ~ vec([eps]x cRe), lies in the 3-dimensional
  // tangent space at cRe (whatever the rank 6 of its 9 rows); of (3.14), in 3 dimensions (2
  // once its own scale is eliminated).
  const Residuals residuals = ResidualsAt(system, cRe, cte, solution.lambda, per_motion);
  const double translation_rows_per_motion = per_motion ? 2.0 : 3.0;
  const double translation_variance =
      std::max(kSmallestVariance,
               residuals.translation_energy /
                   std::max(1.0, translation_rows_per_motion * residuals.translation_count - p));
  const double rotation_variance =
      std::max(kSmallestVariance,
               residuals.rotation_energy / std::max(1.0, 3.0 * residuals.rotation_count - 3.0));
  uncertainty.rotation_row_sigma = std::sqrt(rotation_variance);
  uncertainty.translation_row_sigma = std::sqrt(translation_variance);
  const Eigen::Matrix3d rotation_information =
      J.transpose() * system.rotation_normal * J / rotation_variance;

  // Covariance of (theta', a, [lambda]), theta = V theta' the left perturbation of cRe (camera
  // frame).
  SmallMatrix covariance = SmallMatrix::Zero(n, n);
  if (solution.rotation_source == RotationSource::kKernel) {
    // Two steps: cRe from (3.13) alone, then (a, lambda) given cRe.
    SmallMatrix theta_covariance;
    if (!InvertPositiveDefinite(rotation_information, &theta_covariance)) return uncertainty;
    covariance.topLeftCorner<3, 3>() = theta_covariance;
    if (p > 0) {
      SmallMatrix A_pp_inverse;
      if (!InvertPositiveDefinite(A.bottomRightCorner(p, p), &A_pp_inverse)) return uncertainty;
      const SmallMatrix gain = A_pp_inverse * A.bottomLeftCorner(p, 3);  // p x 3
      covariance.bottomRightCorner(p, p) =
          translation_variance * A_pp_inverse + gain * theta_covariance * gain.transpose();
      covariance.bottomLeftCorner(p, 3) = -gain * theta_covariance;
      covariance.topRightCorner(3, p) = covariance.bottomLeftCorner(p, 3).transpose();
    }
  } else {
    // Solved jointly: the rotation about the axis (or all of it, for pure translations) comes
    // from the translation rows.
    SmallMatrix information = A / translation_variance;
    if (solution.rotation_source == RotationSource::kSingleAxis) {
      information.topLeftCorner<3, 3>() += rotation_information;
    }
    if (!InvertPositiveDefinite(information, &covariance)) return uncertainty;
  }

  // To eMc = inv(X) in the end-effector frame: t_e = -cRe^T cte, so
  // dt_e = -cRe^T U da - cRe^T [cte]x dtheta and dtheta_e = -cRe^T dtheta.
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 7> to_e =
      Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 7>::Zero(6, n);
  to_e.block<3, 3>(0, 0) = -cRe.transpose() * Skew(cte) * V;
  to_e.block(0, 3, 3, d) = -cRe.transpose() * U;
  to_e.block<3, 3>(3, 0) = -cRe.transpose() * V;
  Matrix6d covariance_e = to_e * covariance * to_e.transpose();
  Symmetrize(&covariance_e);
  if (d == 0) {
    covariance_e.topRows<3>().setZero();
    covariance_e.leftCols<3>().setZero();
  }
  uncertainty.covariance = covariance_e;
  uncertainty.rotation_sigma_rad = LargestSigma(covariance_e.bottomRightCorner<3, 3>());
  if (d > 0) uncertainty.translation_sigma_m = LargestSigma(covariance_e.topLeftCorner<3, 3>());
  if (common) uncertainty.scale_sigma = std::sqrt(std::max(0.0, covariance(n - 1, n - 1)));
  return uncertainty;
}

}  // namespace eyeloop::calib
