#include "autocalib/posterior_variance.h"

#include "core/rotation.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace eyeloop::autocalib {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kChiSquare6Median = 5.348;

}  // namespace

std::optional<PosteriorVariance> HandEyePosteriorVariance(
    const std::vector<Eigen::Isometry3d>& fMe,
    const std::vector<std::optional<Eigen::Isometry3d>>& cMw,
    const SceneReconstruction::CameraCovariance& cameras, const std::vector<int>& inliers,
    const Eigen::Isometry3d& eMc, double lambda, const PosteriorVarianceOptions& options) {
  const std::set<int> kept(inliers.begin(), inliers.end());
  const Eigen::Isometry3d X = eMc.inverse();
  Matrix6d D = Matrix6d::Identity();
  D.block<3, 3>(0, 0) *= lambda;
  Vector6d floor;
  floor << Eigen::Vector3d::Constant(options.floor_translation_m * options.floor_translation_m),
      Eigen::Vector3d::Constant(options.floor_rotation_rad * options.floor_rotation_rad);
  std::vector<double> normalized;
  const int blocks = static_cast<int>(cameras.images.size());
  for (int a = 0; a < blocks; ++a) {
    for (int b = a + 1; b < blocks; ++b) {
      const int i = cameras.images[a], j = cameras.images[b];
      if (!kept.count(i) || !kept.count(j) || !cMw[i] || !cMw[j]) continue;
      Eigen::Isometry3d A = *cMw[i] * cMw[j]->inverse();
      A.translation() *= lambda;
      const Eigen::Isometry3d B = fMe[i].inverse() * fMe[j];
      const Eigen::Isometry3d E = A * X * B.inverse() * X.inverse();
      Vector6d residual;
      residual << E.translation(), RotationLog(E.linear());
      Eigen::Matrix<double, 6, 12> J;
      J.leftCols<6>() = D;
      J.rightCols<6>() = -Adjoint(A) * D;
      Eigen::Matrix<double, 12, 12> C;
      C.block<6, 6>(0, 0) = cameras.covariance.block<6, 6>(6 * a, 6 * a);
      C.block<6, 6>(0, 6) = cameras.covariance.block<6, 6>(6 * a, 6 * b);
      C.block<6, 6>(6, 0) = cameras.covariance.block<6, 6>(6 * b, 6 * a);
      C.block<6, 6>(6, 6) = cameras.covariance.block<6, 6>(6 * b, 6 * b);
      Matrix6d S = J * C * J.transpose();
      S.diagonal() += floor;
      const Eigen::LDLT<Matrix6d> ldlt(S);
      if (ldlt.info() != Eigen::Success) continue;
      const double q = residual.dot(ldlt.solve(residual));
      if (std::isfinite(q)) normalized.push_back(q);
    }
  }
  if (normalized.size() < 2) return std::nullopt;
  const size_t middle = normalized.size() / 2;
  std::nth_element(normalized.begin(), normalized.begin() + middle, normalized.end());
  PosteriorVariance result;
  result.factor = normalized[middle] / kChiSquare6Median;
  result.motions = static_cast<int>(normalized.size());
  return result;
}

}  // namespace eyeloop::autocalib
