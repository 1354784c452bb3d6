#include "calib/kronecker.h"

#include "calib/linear_system.h"
#include "core/rotation.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace eyeloop::calib {
namespace {

// vec^-1 of RR-3507's row-major vec.
Eigen::Matrix3d Unvec(const Eigen::Matrix<double, 9, 1>& v) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v.data());
}

// The residuals of AX = XB over the motions, from the motions themselves: the RMS rotation
// angle of (A X)^-1 X B (rad) and the RMS translation residual (m); lambda_k the scale of motion
// k (the common one, or the per-motion ones, or 1).
void FillResiduals(const std::vector<Motion>& motions, const Eigen::Matrix3d& cRe,
                   const Eigen::Vector3d& cte, double common_scale,
                   const std::vector<double>& scales, HandEyeEstimate* estimate) {
  double rotation_sum = 0.0, translation_sum = 0.0;
  for (size_t k = 0; k < motions.size(); ++k) {
    const Motion& motion = motions[k];
    rotation_sum +=
        std::pow(RotationAngle((motion.A.linear() * cRe).transpose() * cRe * motion.B.linear()), 2);
    const double lambda = k < scales.size() ? scales[k] : common_scale;
    translation_sum += ((Eigen::Matrix3d::Identity() - motion.A.linear()) * cte +
                        cRe * motion.B.translation() - lambda * motion.A.translation())
                           .squaredNorm();
  }
  const double n = std::max<size_t>(1, motions.size());
  estimate->rotation_residual_rms = std::sqrt(rotation_sum / n);
  estimate->translation_residual_rms = std::sqrt(translation_sum / n);
}

HandEyeEstimate NotDetermined(Observability observability, const std::string& message,
                              size_t motion_count) {
  HandEyeEstimate estimate;
  estimate.method = "linear";
  estimate.observability = observability;
  estimate.message = message;
  estimate.motion_count = static_cast<int>(motion_count);
  return estimate;
}

}  // namespace

std::string ToString(ScaleModel scale) {
  switch (scale) {
    case ScaleModel::kMetric:
      return "metric";
    case ScaleModel::kCommon:
      return "common";
    case ScaleModel::kPerMotion:
      return "per_motion";
  }
  return "metric";
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  S(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * S * svd.matrixV().transpose();
}

Eigen::Matrix3d RotationFromKernelVector(const Eigen::Matrix<double, 9, 1>& v) {
  const Eigen::Matrix3d V = Unvec(v);
  const double det = V.determinant();
  // A singular V (degenerate or non-finite data) has no scale to remove; its nearest rotation is
  // still defined, and the verdict judges the data.
  if (det == 0.0) return NearestRotation(V);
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

double RotationNoiseFromInvariantResiduals(std::vector<double> differences) {
  if (differences.empty()) return 0.0;
  // Robust to wrong motions: the median squared difference over the median of a chi-square of
  // one degree of freedom (0.455) estimates sigma^2 of Gaussian differences.
  for (double& difference : differences) difference *= difference;
  // The lower median: with two motions, the smaller difference (the larger would let one noisy
  // motion inflate the floor until nothing counts as determined).
  const size_t middle = (differences.size() - 1) / 2;
  std::nth_element(differences.begin(), differences.begin() + middle, differences.end());
  return std::sqrt(differences[middle] / 0.455);
}

double RotationNoiseFromInvariants(const std::vector<Motion>& motions) {
  return RotationNoiseFromInvariantResiduals(RotationInvariantResiduals(motions));
}

namespace {

// SolveLinear on motions already checked: those of validated stations are rigid by
// construction, and checking them again would also refuse a motion between two stations each
// within the translation bound but together beyond it.
HandEyeEstimate SolveCheckedMotions(const std::vector<Motion>& motions,
                                    const LinearOptions& options) {
  if (const auto violation = RotationInvariantViolation(motions, options.rigidity)) {
    return NotDetermined(Observability::kInconsistent, *violation, motions.size());
  }
  // Accumulate the constant-size sums, solve from them (linear_system.h): the online updater
  // runs the same solve on the same sums.
  LinearSystem system;
  AddMotions(motions, &system);
  const LinearSolution solution =
      SolveLinearSystem(system, RotationNoiseFromInvariants(motions), options);
  HandEyeEstimate estimate = solution.estimate;
  if (solution.rotation_source == RotationSource::kNone) return estimate;

  // What the sums cannot give: one scale per motion (4.4), and the residuals as angles.
  std::vector<double> scales;
  if (options.scale == ScaleModel::kPerMotion && estimate.scale_observable) {
    for (const Motion& motion : motions) {
      const Eigen::Vector3d t_tilde = motion.A.translation();
      const Eigen::Vector3d explained =
          (Eigen::Matrix3d::Identity() - motion.A.linear()) * solution.cte +
          solution.cRe * motion.B.translation();
      scales.push_back(t_tilde.squaredNorm() > 0.0 ? t_tilde.dot(explained) / t_tilde.squaredNorm()
                                                   : 0.0);
    }
    estimate.scales = scales;
  }
  FillResiduals(motions, solution.cRe, solution.cte, solution.lambda, scales, &estimate);
  if (const auto violation = RotationResidualViolation(motions, solution.cRe, options.rigidity)) {
    return NotDetermined(Observability::kInconsistent, *violation, motions.size());
  }
  if (!estimate.eMc.matrix().allFinite()) {
    return NotDetermined(Observability::kUnobservable,
                         "numerical failure: the linear solve gave a non-finite transform",
                         motions.size());
  }
  return estimate;
}

}  // namespace

HandEyeEstimate SolveLinear(const std::vector<Motion>& motions, const LinearOptions& options) {
  ValidateMotions(motions);
  return SolveCheckedMotions(motions, options);
}

HandEyeEstimate SolveLinear(const std::vector<Station>& stations, const LinearOptions& options) {
  ValidateStations(stations);
  const PairSelection selection = options.scale == ScaleModel::kPerMotion
                                      ? PairSelection::kConsecutive
                                      : PairSelection::kConsecutiveAndLong;
  HandEyeEstimate estimate =
      SolveCheckedMotions(MotionsFromStations(stations, selection), options);
  for (int i = 0; i < static_cast<int>(stations.size()); ++i) estimate.inliers.push_back(i);
  return estimate;
}

void FillMotionResiduals(const std::vector<Station>& stations, const Eigen::Isometry3d& eMc,
                         double scale, HandEyeEstimate* estimate) {
  std::vector<Station> scaled = stations;
  for (Station& station : scaled) station.cMo.translation() *= scale;
  const std::vector<Motion> motions =
      MotionsFromStations(scaled, PairSelection::kConsecutiveAndLong);
  const Eigen::Isometry3d X = eMc.inverse();
  double rotation = 0.0, translation = 0.0;
  for (const Motion& motion : motions) {
    const Eigen::Isometry3d AX = motion.A * X, XB = X * motion.B;
    rotation += std::pow(Eigen::AngleAxisd(AX.linear().transpose() * XB.linear()).angle(), 2);
    translation += (AX.translation() - XB.translation()).squaredNorm();
  }
  const double n = std::max<size_t>(1, motions.size());
  estimate->rotation_residual_rms = std::sqrt(rotation / n);
  estimate->translation_residual_rms = std::sqrt(translation / n);
  estimate->motion_count = static_cast<int>(motions.size());
}


}  // namespace eyeloop::calib
