#include "calib/outliers.h"

#include "calib/robust_mean.h"

#include <algorithm>

namespace eyeloop::calib {
namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  return values[middle];
}

}  // namespace

StationDeviations DeviationsOfStations(const std::vector<Station>& stations,
                                       const Eigen::Isometry3d& eMc, double scale) {
  std::vector<Eigen::Isometry3d> implied;
  implied.reserve(stations.size());
  for (const Station& station : stations) {
    Eigen::Isometry3d cMo = station.cMo;
    cMo.translation() *= scale;
    implied.push_back(station.fMe * eMc * cMo);
  }
  StationDeviations deviations;
  if (implied.empty()) return deviations;
  RobustMeanOptions median;
  median.estimator = LocationEstimator::kMedian;
  median.rotation = RotationParameterization::kRollPitchYaw;
  const Eigen::Isometry3d centre = MeanTransform(implied, median).aMb;
  for (const Eigen::Isometry3d& fMo : implied) {
    deviations.angles.push_back(
        Eigen::AngleAxisd(centre.linear().transpose() * fMo.linear()).angle());
    deviations.distances.push_back((fMo.translation() - centre.translation()).norm());
  }
  deviations.median_angle = Median(deviations.angles);
  deviations.median_distance = Median(deviations.distances);
  return deviations;
}

std::vector<int> OutlyingStations(const StationDeviations& deviations, double factor) {
  // Floors keep exact data (medians of 1e-16) from calling round-off an outlier.
  const double angle_limit = std::max(factor * deviations.median_angle, 1e-9);
  const double distance_limit = std::max(factor * deviations.median_distance, 1e-9);
  std::vector<int> outliers;
  for (size_t i = 0; i < deviations.angles.size(); ++i) {
    if (deviations.angles[i] > angle_limit || deviations.distances[i] > distance_limit) {
      outliers.push_back(static_cast<int>(i));
    }
  }
  return outliers;
}

}  // namespace eyeloop::calib
