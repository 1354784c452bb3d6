#include "calib/station_residuals.h"

#include "calib/refinement.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace eyeloop::calib {

std::vector<StationResidual> StationResiduals(const std::vector<Station>& stations,
                                              const HandEyeEstimate& estimate) {
  std::vector<StationResidual> residuals;
  if (!estimate.IsTranslationUsable() || !estimate.has_fMo || !estimate.noise_covariance) {
    return residuals;
  }
  const double scale = estimate.scale.value_or(1.0);
  RobotNoise robot_noise;
  robot_noise.rotation_rad = estimate.robot_rotation_noise.value_or(0.0);
  robot_noise.translation_m = estimate.robot_translation_noise.value_or(0.0);
  for (size_t i = 0; i < stations.size(); ++i) {
    const Eigen::Matrix<double, 6, 1> r =
        PoseResidual(stations[i], estimate.eMc, estimate.fMo, scale);
    const Eigen::Matrix<double, 6, 6> S = ResidualCovariance(
        stations[i], estimate.eMc, estimate.fMo, scale, *estimate.noise_covariance, robot_noise);
    StationResidual residual;
    residual.station = static_cast<int>(i);
    residual.translation_m = r.head<3>().norm();
    residual.rotation_rad = r.tail<3>().norm();
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(S);
    residual.mahalanobis = ldlt.info() == Eigen::Success && ldlt.isPositive()
                               ? std::sqrt(std::max(0.0, r.dot(ldlt.solve(r))))
                               : std::nan("");
    const auto outlier =
        std::find(estimate.outliers.begin(), estimate.outliers.end(), residual.station);
    if (outlier != estimate.outliers.end()) {
      residual.inlier = false;
      const size_t k = static_cast<size_t>(outlier - estimate.outliers.begin());
      if (k < estimate.outlier_reasons.size()) residual.reason = estimate.outlier_reasons[k];
    }
    residuals.push_back(residual);
  }
  return residuals;
}

}  // namespace eyeloop::calib
