#include "calib/kronecker.h"

#include "calib/rotation.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cassert>
#include <cmath>

namespace eyeloop::calib {
namespace {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;
// The translation systems have at most 4 unknowns (t_X and a common scale): fixed-capacity
// matrices keep the per-motion loop free of heap allocations.
using TranslationRows = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 4>;
using TranslationNormal = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;
using TranslationVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>;

// Round-off in 2mI - sum(K + K^T) is about eps * 4m; eigenvalues below this per-motion floor
// count as zero even for exact data. (A 1e-5 rad rotation still adds 1e-10.)
constexpr double kNumericalFloorPerMotion = 1e-12;

// R_A (x) R_B, the seed's Kronecker product: block (i, j) is A(i, j) * B.
Matrix9d Kronecker(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  Matrix9d k;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) k.block<3, 3>(3 * i, 3 * j) = a(i, j) * b;
  }
  return k;
}

// vec^-1 of the seed's row-major vec.
Eigen::Matrix3d Unvec(const Vector9d& v) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v.data());
}

// The number of eigenvalues (ascending) at or below `floor`.
template <typename Vector>
int CountBelow(const Vector& ascending_eigenvalues, double floor) {
  int count = 0;
  while (count < ascending_eigenvalues.size() && ascending_eigenvalues(count) <= floor) ++count;
  return count;
}

struct Accumulated {
  Matrix9d rotation_normal = Matrix9d::Zero();  // sum (I - K)^T (I - K)
  int motion_count = 0;
  double robot_translation_max = 0.0;
};

Accumulated Accumulate(const std::vector<Motion>& motions) {
  Accumulated sums;
  Matrix9d kronecker_sum = Matrix9d::Zero();
  for (const Motion& motion : motions) {
    const Matrix9d k = Kronecker(motion.A.linear(), motion.B.linear());
    kronecker_sum += k + k.transpose();
    sums.robot_translation_max =
        std::max(sums.robot_translation_max, motion.B.translation().norm());
  }
  sums.motion_count = static_cast<int>(motions.size());
  sums.rotation_normal = 2.0 * sums.motion_count * Matrix9d::Identity() - kronecker_sum;
  return sums;
}

// Camera translation of a motion as given (metric, or up to the unknown scale).
Eigen::Vector3d CameraTranslation(const Motion& motion) { return motion.A.translation(); }

struct TranslationSolution {
  int determined_directions = 0;
  Eigen::Vector3d t_X = Eigen::Vector3d::Zero();  // cte, perpendicular to the free axis
  Eigen::Vector3d free_axis_c = Eigen::Vector3d::Zero();
  std::optional<double> scale;
  std::vector<double> scales;
  bool scale_observable = true;
};

// (3.14), (4.3) or (4.4) given R_X; only the directions of t_X that the motions excite beyond
// `floor` are solved for, the others are left at zero and reported.
TranslationSolution SolveTranslation(const std::vector<Motion>& motions, const Eigen::Matrix3d& R_X,
                                     ScaleModel scale_model, double floor, double factor) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  TranslationSolution solution;
  // For kPerMotion the scale of each motion is eliminated with the projector P_k that removes
  // the direction of t~_A (Schur complement), so the normal matrix stays 3x3.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  for (const Motion& motion : motions) {
    const Eigen::Matrix3d D = I - motion.A.linear();
    Eigen::Matrix3d P = I;
    if (scale_model == ScaleModel::kPerMotion && CameraTranslation(motion).norm() > 0.0) {
      const Eigen::Vector3d u = CameraTranslation(motion).normalized();
      P -= u * u.transpose();
    }
    normal += D.transpose() * P * D;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(normal);
  solution.determined_directions = 3 - CountBelow(eigen.eigenvalues(), floor);
  solution.free_axis_c = eigen.eigenvectors().col(0);
  const int d = solution.determined_directions;
  if (d < 2) {
    solution.scale_observable = false;
    return solution;
  }
  // Parametrise t_X = U a over the determined directions.
  const Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3> U = eigen.eigenvectors().rightCols(d);
  const bool common = scale_model == ScaleModel::kCommon;
  const int unknowns = d + (common ? 1 : 0);
  TranslationNormal G = TranslationNormal::Zero(unknowns, unknowns);
  TranslationVector g = TranslationVector::Zero(unknowns);
  double robot_energy = 0.0;
  for (const Motion& motion : motions) {
    const Eigen::Matrix3d D = I - motion.A.linear();
    const Eigen::Vector3d robot_term = R_X * motion.B.translation();
    robot_energy += robot_term.squaredNorm();
    TranslationRows row(3, unknowns);
    row.leftCols(d) = D * U;
    Eigen::Vector3d rhs = -robot_term;
    if (common) {
      row.col(d) = -CameraTranslation(motion);
    } else if (scale_model == ScaleModel::kMetric) {
      rhs += CameraTranslation(motion);
    } else if (CameraTranslation(motion).norm() > 0.0) {
      const Eigen::Vector3d u = CameraTranslation(motion).normalized();
      const Eigen::Matrix3d P = I - u * u.transpose();
      row = P * row;
      rhs = P * rhs;
    }
    G += row.transpose() * row;
    g += row.transpose() * rhs;
  }
  const TranslationVector x = G.ldlt().solve(g);
  solution.t_X = U * x.head(d);

  if (scale_model == ScaleModel::kMetric) return solution;
  // The scale is seen only through the robot's translations (seed 4.2): when they are no larger
  // than what the fit leaves unexplained, the scale is unobservable.
  double residual = 0.0;
  std::vector<double> scales;
  for (const Motion& motion : motions) {
    const Eigen::Vector3d explained =
        (I - motion.A.linear()) * solution.t_X + R_X * motion.B.translation();
    const Eigen::Vector3d t_tilde = CameraTranslation(motion);
    if (common) {
      residual += (explained - x(d) * t_tilde).squaredNorm();
    } else {
      const double lambda =
          t_tilde.squaredNorm() > 0.0 ? t_tilde.dot(explained) / t_tilde.squaredNorm() : 0.0;
      scales.push_back(lambda);
      residual += (explained - lambda * t_tilde).squaredNorm();
    }
  }
  solution.scale_observable =
      robot_energy > factor * residual + kNumericalFloorPerMotion * motions.size();
  if (solution.scale_observable) {
    if (common) {
      solution.scale = x(d);
    } else {
      solution.scales = scales;
    }
  }
  return solution;
}

// Pure translations (rows I3 (x) t_B^T of 3.7): R_X t_B = scale * t~_A, solved by orthogonal
// Procrustes. Returns false when the translations span fewer than two directions.
bool SolvePureTranslations(const std::vector<Motion>& motions, Eigen::Matrix3d* R_X) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  double robot_square_sum = 0.0;
  for (const Motion& motion : motions) {
    H += CameraTranslation(motion) * motion.B.translation().transpose();
    robot_square_sum += motion.B.translation().squaredNorm();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  S(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  *R_X = svd.matrixU() * S * svd.matrixV().transpose();
  // Judge the second direction against what the fit leaves unexplained.
  double residual = 0.0, camera_square_sum = 0.0;
  for (const Motion& motion : motions) camera_square_sum += CameraTranslation(motion).squaredNorm();
  const double scale =
      camera_square_sum > 0.0 ? svd.singularValues().sum() / camera_square_sum : 0.0;
  for (const Motion& motion : motions) {
    residual += (*R_X * motion.B.translation() - scale * CameraTranslation(motion)).squaredNorm();
  }
  const double noise_in_H =
      std::sqrt(residual / 3.0) * std::sqrt(robot_square_sum / std::max<size_t>(1, motions.size()));
  const double sigma = svd.singularValues()(1) * scale;  // in robot units
  return svd.singularValues()(0) > 0.0 &&
         sigma > 3.0 * noise_in_H + 1e-12 * svd.singularValues()(0) * scale;
}

// A unit axis common to the rotations, oriented like the largest one's, from their rotation
// vectors (the principal direction of sum w w^T).
Eigen::Vector3d CommonAxis(const std::vector<Eigen::Vector3d>& rotation_vectors,
                           const std::vector<double>& signs) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < rotation_vectors.size(); ++k) sum += signs[k] * rotation_vectors[k];
  return sum.normalized();
}

// One rotation axis (Table 3.1, the "t_X(alpha)" cells): every R_A = Rot(n_A, theta_k) and
// R_B = Rot(n_B, theta_k), so the rotations solving (3.13) are R_X = Q Rot(n_B, phi) with Q any
// rotation taking n_B to n_A. The translation rows of (3.12),
//   R_X t_B + (I - R_A) t_X = lambda t~_A,
// are linear in (cos phi, sin phi, t_X, lambda); t_X along n_A is free. Solved as the null vector
// of the homogeneous system (so planar robot translations, which carry no n_A component, work),
// then normalised to cos^2 + sin^2 = 1. Returns false when the translations do not fix phi.
bool SolveSingleAxisRotation(const std::vector<Motion>& motions, ScaleModel scale_model,
                             double factor, Eigen::Matrix3d* R_X) {
  // Axes oriented consistently: a motion's camera and robot axes share the sign of its angle.
  size_t largest = 0;
  std::vector<Eigen::Vector3d> camera_vectors, robot_vectors;
  for (size_t k = 0; k < motions.size(); ++k) {
    camera_vectors.push_back(RotationLog(motions[k].A.linear()));
    robot_vectors.push_back(RotationLog(motions[k].B.linear()));
    if (robot_vectors[k].norm() > robot_vectors[largest].norm()) largest = k;
  }
  const Eigen::Vector3d reference_B = robot_vectors[largest];
  const Eigen::Vector3d reference_A = camera_vectors[largest];
  if (reference_B.norm() == 0.0 || reference_A.norm() == 0.0) return false;
  std::vector<double> signs_A, signs_B;
  for (size_t k = 0; k < motions.size(); ++k) {
    signs_A.push_back(camera_vectors[k].dot(reference_A) < 0.0 ? -1.0 : 1.0);
    signs_B.push_back(robot_vectors[k].dot(reference_B) < 0.0 ? -1.0 : 1.0);
  }
  const Eigen::Vector3d n_A = CommonAxis(camera_vectors, signs_A);
  const Eigen::Vector3d n_B = CommonAxis(robot_vectors, signs_B);
  const Eigen::Matrix3d Q = Eigen::Quaterniond::FromTwoVectors(n_B, n_A).toRotationMatrix();

  // Basis of the plane perpendicular to n_A for t_X.
  const Eigen::JacobiSVD<Eigen::Matrix3d> plane(n_A * n_A.transpose(), Eigen::ComputeFullU);
  const Eigen::Matrix<double, 3, 2> U = plane.matrixU().rightCols<2>();

  // Unknowns: cos phi, sin phi, t_X in the plane (2), [lambda,] w (the known-term coefficient).
  const bool common = scale_model == ScaleModel::kCommon;
  const int unknowns = common ? 6 : 5;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  std::vector<Eigen::MatrixXd> blocks;
  for (const Motion& motion : motions) {
    const Eigen::Vector3d t_B = motion.B.translation();
    const Eigen::Vector3d t_tilde = CameraTranslation(motion);
    Eigen::MatrixXd row(3, unknowns);
    row.col(0) = Q * (t_B - n_B * n_B.dot(t_B));
    row.col(1) = Q * n_B.cross(t_B);
    row.middleCols(2, 2) = (I - motion.A.linear()) * U;
    const Eigen::Vector3d along_axis = Q * n_B * n_B.dot(t_B);
    if (common) {
      row.col(4) = -t_tilde;
      row.col(5) = along_axis;
    } else if (scale_model == ScaleModel::kMetric) {
      row.col(4) = along_axis - t_tilde;
    } else {
      row.col(4) = along_axis;
      if (t_tilde.norm() > 0.0) {
        const Eigen::Vector3d u = t_tilde.normalized();
        row = (I - u * u.transpose()) * row;
      }
    }
    blocks.push_back(row);
  }
  // Scale the columns to unit RMS so that the eigenvalue test compares like with like.
  Eigen::VectorXd column_scale = Eigen::VectorXd::Zero(unknowns);
  for (const Eigen::MatrixXd& row : blocks) column_scale += row.colwise().squaredNorm().transpose();
  for (int j = 0; j < unknowns; ++j) {
    column_scale(j) = column_scale(j) > 0.0 ? std::sqrt(motions.size() / column_scale(j)) : 1.0;
  }
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(unknowns, unknowns);
  for (const Eigen::MatrixXd& row : blocks) {
    const Eigen::MatrixXd scaled = row * column_scale.asDiagonal();
    G += scaled.transpose() * scaled;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(G);
  const double smallest = std::max(0.0, eigen.eigenvalues()(0));
  const double second = eigen.eigenvalues()(1);
  if (!(second > factor * smallest && second > kNumericalFloorPerMotion * motions.size())) {
    return false;
  }
  const Eigen::VectorXd x = column_scale.asDiagonal() * eigen.eigenvectors().col(0);
  const double w = x(unknowns - 1);
  if (std::hypot(x(0), x(1)) == 0.0 || w == 0.0) return false;
  // The known term enters with coefficient +1, which fixes the sign of the null vector.
  const double phi = std::atan2(x(1) / w, x(0) / w);
  *R_X = Q * Eigen::AngleAxisd(phi, n_B).toRotationMatrix();
  return true;
}

void FillResiduals(const std::vector<Motion>& motions, const Eigen::Matrix3d& R_X,
                   const TranslationSolution& translation, ScaleModel scale_model,
                   HandEyeEstimate* estimate) {
  double rotation_sum = 0.0, translation_sum = 0.0;
  for (size_t k = 0; k < motions.size(); ++k) {
    const Motion& motion = motions[k];
    rotation_sum +=
        std::pow(RotationAngle((motion.A.linear() * R_X).transpose() * R_X * motion.B.linear()), 2);
    double lambda = 1.0;
    if (scale_model == ScaleModel::kCommon && translation.scale) lambda = *translation.scale;
    if (scale_model == ScaleModel::kPerMotion && k < translation.scales.size()) {
      lambda = translation.scales[k];
    }
    translation_sum += ((Eigen::Matrix3d::Identity() - motion.A.linear()) * translation.t_X +
                        R_X * motion.B.translation() - lambda * CameraTranslation(motion))
                           .squaredNorm();
  }
  const double n = std::max<size_t>(1, motions.size());
  estimate->rotation_residual_rms = std::sqrt(rotation_sum / n);
  estimate->translation_residual_rms = std::sqrt(translation_sum / n);
}

}  // namespace

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  S(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * S * svd.matrixV().transpose();
}

Eigen::Matrix3d RotationFromKernelVector(const Eigen::Matrix<double, 9, 1>& v) {
  const Eigen::Matrix3d V = Unvec(v);
  const double det = V.determinant();
  assert(det != 0.0);
  const double sign = det < 0.0 ? -1.0 : 1.0;
  return NearestRotation(sign / std::cbrt(std::abs(det)) * V);
}

std::vector<double> RotationInvariantResiduals(const std::vector<Motion>& motions) {
  std::vector<double> differences;
  differences.reserve(motions.size());
  for (const Motion& motion : motions) {
    differences.push_back(RotationAngle(motion.A.linear()) - RotationAngle(motion.B.linear()));
  }
  return differences;
}

double RotationNoiseFromInvariants(const std::vector<Motion>& motions) {
  if (motions.empty()) return 0.0;
  // Robust to wrong motions: the median squared difference over the median of a chi-square of
  // one degree of freedom (0.455) estimates sigma^2 of Gaussian differences.
  std::vector<double> squares;
  for (const double difference : RotationInvariantResiduals(motions)) {
    squares.push_back(difference * difference);
  }
  // The lower median: with two motions, the smaller difference (the larger would let one noisy
  // motion inflate the floor until nothing counts as determined).
  const size_t middle = (squares.size() - 1) / 2;
  std::nth_element(squares.begin(), squares.begin() + middle, squares.end());
  return std::sqrt(squares[middle] / 0.455);
}

HandEyeEstimate SolveLinear(const std::vector<Motion>& motions, const LinearOptions& options) {
  HandEyeEstimate estimate;
  estimate.method = "linear";
  estimate.motion_count = static_cast<int>(motions.size());
  if (motions.empty()) {
    estimate.message = "no motion: at least two stations are needed";
    return estimate;
  }
  const Accumulated sums = Accumulate(motions);
  const double sigma = RotationNoiseFromInvariants(motions);
  // A noisy motion adds about 2 sigma^2 to the eigenvalue of a kernel direction of (3.13) and
  // of (3.14) (||I - exp([delta])||_F^2 / 3 for a unit vec(R_X) / sqrt(3)).
  const double noise_floor = sums.motion_count * (2.0 * sigma * sigma + kNumericalFloorPerMotion);
  const double floor = options.determinacy_factor * noise_floor;

  const Eigen::SelfAdjointEigenSolver<Matrix9d> rotation_eigen(sums.rotation_normal);
  // Data less consistent than their own invariants suggest still have a best-fitting kernel.
  const int rotation_nullity = std::max(1, CountBelow(rotation_eigen.eigenvalues(), floor));

  Eigen::Matrix3d R_X;
  bool rotation_known = false;
  bool rotation_from_translations_only = false;
  if (rotation_nullity == 1) {
    R_X = RotationFromKernelVector(rotation_eigen.eigenvectors().col(0));
    rotation_known = true;
  } else if (rotation_nullity == 9) {
    rotation_known = SolvePureTranslations(motions, &R_X);
    rotation_from_translations_only = true;
    if (!rotation_known) {
      estimate.message =
          "no motion rotates, and the translations span fewer than two independent directions: "
          "the rotation is not determined (Table 3.1 needs independent translations)";
      return estimate;
    }
  } else {
    rotation_known =
        SolveSingleAxisRotation(motions, options.scale, options.determinacy_factor, &R_X);
    if (!rotation_known) {
      estimate.message =
          "every motion rotates about one axis and the translations do not fix the rotation "
          "about it: the hand-eye rotation is not determined";
      return estimate;
    }
  }

  TranslationSolution translation;
  if (rotation_from_translations_only) {
    translation.determined_directions = 0;
    if (options.scale != ScaleModel::kMetric) {
      double numerator = 0.0, denominator = 0.0;
      for (const Motion& motion : motions) {
        const double projection = CameraTranslation(motion).dot(R_X * motion.B.translation());
        numerator += projection;
        denominator += CameraTranslation(motion).squaredNorm();
        if (options.scale == ScaleModel::kPerMotion) {
          translation.scales.push_back(projection /
                                       std::max(1e-300, CameraTranslation(motion).squaredNorm()));
        }
      }
      if (options.scale == ScaleModel::kCommon) translation.scale = numerator / denominator;
    }
  } else {
    translation = SolveTranslation(motions, R_X, options.scale, floor, options.determinacy_factor);
  }

  // Report eMc = inv(X), X = cMe = (R_X, t_X).
  estimate.eMc.linear() = R_X.transpose();
  estimate.eMc.translation() = -R_X.transpose() * translation.t_X;
  estimate.decoupled = sums.robot_translation_max == 0.0;
  estimate.scale = translation.scale;
  estimate.scales = translation.scales;
  estimate.scale_observable = options.scale == ScaleModel::kMetric || translation.scale_observable;
  FillResiduals(motions, R_X, translation, options.scale, &estimate);

  if (translation.determined_directions == 3) {
    estimate.observability = Observability::kFull;
  } else if (translation.determined_directions == 2) {
    estimate.observability = Observability::kTranslationUpToLine;
    estimate.free_translation_axis = R_X.transpose() * translation.free_axis_c;
    estimate.message =
        "every motion rotates about the same axis: the translation is known only up to a line "
        "along it (seed Table 3.1)";
  } else {
    estimate.observability = Observability::kRotationOnly;
    estimate.eMc.translation().setZero();
    estimate.message = rotation_from_translations_only
                           ? "pure translations: only the rotation is determined (seed 3.2.2)"
                           : "the rotations are too small against the noise to determine the "
                             "translation: only the rotation is determined";
  }
  if (!estimate.scale_observable && options.scale != ScaleModel::kMetric) {
    estimate.scale.reset();
    estimate.scales.clear();
    if (estimate.observability != Observability::kRotationOnly) {
      // Without the scale, t_X is known only up to that same factor (seed 4.2).
      estimate.observability = Observability::kRotationOnly;
      estimate.eMc.translation().setZero();
      estimate.free_translation_axis.reset();
    }
    estimate.message =
        "the robot only rotates, so the scale of the camera translations is unobservable "
        "(seed 4.2): the rotation is determined, the translation and the scale are not";
  }
  return estimate;
}

HandEyeEstimate SolveLinear(const std::vector<Station>& stations, const LinearOptions& options) {
  const PairSelection selection = options.scale == ScaleModel::kPerMotion
                                      ? PairSelection::kConsecutive
                                      : PairSelection::kConsecutiveAndLong;
  HandEyeEstimate estimate = SolveLinear(MotionsFromStations(stations, selection), options);
  for (int i = 0; i < static_cast<int>(stations.size()); ++i) estimate.inliers.push_back(i);
  return estimate;
}

}  // namespace eyeloop::calib
