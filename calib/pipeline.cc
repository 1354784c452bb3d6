#include "calib/pipeline.h"

#include "calib/outliers.h"
#include "core/units.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>
#include <string>

namespace eyeloop::calib {
namespace {

constexpr int kMinimumStationsForOutliers = 6;
// Chi-square with 6 degrees of freedom at 0.999.
constexpr double kChiSquare6At999 = 22.458;

std::vector<Station> Select(const std::vector<Station>& stations, const std::vector<int>& indices) {
  std::vector<Station> selected;
  for (int index : indices) selected.push_back(stations[index]);
  return selected;
}

LinearOptions LinearFor(const PipelineOptions& options) {
  LinearOptions linear = options.subsets.linear;
  linear.scale = options.scale;
  return linear;
}

// True when every motion satisfies the rigidity invariant angle(R_A) = angle(R_B) within
// `factor` robust standard deviations: no wrong station distorts the rotations.
bool MotionsLookRigid(const std::vector<Station>& stations, double factor) {
  const std::vector<Motion> motions =
      MotionsFromStations(stations, PairSelection::kConsecutiveAndLong);
  const double sigma = RotationNoiseFromInvariants(motions);
  for (const double difference : RotationInvariantResiduals(motions)) {
    if (std::abs(difference) > factor * sigma + 1e-9) return false;
  }
  return true;
}

// Least-median start: the candidate eMc whose implied target poses spread least. The random
// subsets are drawn only when the all-station estimate leaves a doubt: a station far out, or a
// motion that breaks the rigidity invariant.
struct FoundOutliers {
  std::vector<int> stations;
  std::vector<std::string> reasons;  ///< parallel to stations
};

// The outlying stations of `deviations`, each with why.
FoundOutliers Outlying(const StationDeviations& deviations, double factor) {
  FoundOutliers found;
  found.stations = OutlyingStations(deviations, factor);
  for (int k : found.stations) {
    const size_t i = static_cast<size_t>(k);
    std::ostringstream reason;
    reason << std::fixed << std::setprecision(2) << "the target pose it implies is "
           << deviations.angles[i] / kDegree << " deg and " << 1e3 * deviations.distances[i]
           << " mm from the stations' median one, more than " << factor
           << " times their median deviation (" << deviations.median_angle / kDegree << " deg, "
           << 1e3 * deviations.median_distance << " mm): a wrong detection or a flipped pose";
    found.reasons.push_back(reason.str());
  }
  return found;
}

FoundOutliers FindOutliers(const std::vector<Station>& stations, const HandEyeEstimate& linear,
                           const PipelineOptions& options) {
  const double scale = linear.scale.value_or(1.0);
  const bool linear_full = linear.observability == Observability::kFull;
  std::optional<StationDeviations> linear_deviations;
  if (linear_full) {
    linear_deviations = DeviationsOfStations(stations, linear.eMc, scale);
    if (MotionsLookRigid(stations, 2.0 * options.outlier_factor) &&
        OutlyingStations(*linear_deviations, options.outlier_factor).empty()) {
      return {};
    }
  }
  SubsetOptions subsets = options.subsets;
  subsets.linear = LinearFor(options);
  std::vector<Eigen::Isometry3d> candidates;
  for (const SubsetEstimate& estimate : EstimateOnRandomSubsets(stations, subsets)) {
    candidates.push_back(estimate.eMc);
  }
  if (!linear_full && candidates.empty()) return {};
  // Angles and distances are compared in units of the first candidate's medians (the
  // all-station estimate's when it is determined).
  StationDeviations best =
      linear_full ? *linear_deviations : DeviationsOfStations(stations, candidates.front(), scale);
  const double angle_unit = std::max(best.median_angle, 1e-12);
  const double distance_unit = std::max(best.median_distance, 1e-12);
  double best_score = best.median_angle / angle_unit + best.median_distance / distance_unit;
  for (size_t k = linear_full ? 0 : 1; k < candidates.size(); ++k) {
    StationDeviations deviations = DeviationsOfStations(stations, candidates[k], scale);
    const double score =
        deviations.median_angle / angle_unit + deviations.median_distance / distance_unit;
    if (score < best_score) {
      best_score = score;
      best = std::move(deviations);
    }
  }
  return Outlying(best, options.outlier_factor);
}

std::vector<int> Complement(int count, const std::vector<int>& excluded) {
  std::vector<int> kept;
  for (int i = 0; i < count; ++i) {
    if (!std::binary_search(excluded.begin(), excluded.end(), i)) kept.push_back(i);
  }
  return kept;
}

// Stations whose refined residual is far out, as indices into `inliers`, each with why.
FoundOutliers FarResiduals(const RefinementResult& refined) {
  const std::vector<double>& distances = refined.squared_mahalanobis;
  std::vector<double> sorted = distances;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double limit = std::max(kChiSquare6At999, 4.5 * sorted[sorted.size() / 2]);
  FoundOutliers far;
  for (size_t i = 0; i < distances.size(); ++i) {
    if (distances[i] <= limit) continue;
    far.stations.push_back(static_cast<int>(i));
    std::ostringstream reason;
    reason << std::fixed << std::setprecision(1)
           << "its residual under the maximum-likelihood fit is at Mahalanobis distance "
           << std::sqrt(distances[i]) << " (6 degrees of freedom), beyond the limit "
           << std::sqrt(limit) << " (the chi-square 99.9 % bound, or 4.5 times the median)";
    far.reasons.push_back(reason.str());
  }
  return far;
}

}  // namespace

HandEyeEstimate Calibrate(const std::vector<Station>& stations, const PipelineOptions& options) {
  const int n = static_cast<int>(stations.size());
  const LinearOptions linear_options = LinearFor(options);
  HandEyeEstimate linear = SolveLinear(stations, linear_options);
  linear.method = "eyeloop";

  // Wrong stations can hide or fake what the motions determine: the verdict comes from the
  // inliers when there are enough stations to tell them apart.
  std::vector<int> outliers;
  std::map<int, std::string> reasons;  // by station
  if (options.reject_outliers && n >= kMinimumStationsForOutliers &&
      options.scale != ScaleModel::kPerMotion) {
    const FoundOutliers found = FindOutliers(stations, linear, options);
    if (n - static_cast<int>(found.stations.size()) >= 3) {
      outliers = found.stations;
      for (size_t k = 0; k < outliers.size(); ++k) reasons[outliers[k]] = found.reasons[k];
    }
  }
  std::vector<int> inliers = Complement(n, outliers);
  HandEyeEstimate estimate =
      outliers.empty() ? linear : SolveLinear(Select(stations, inliers), linear_options);
  estimate.method = "eyeloop";
  const auto keep_sets = [&] {
    estimate.inliers = inliers;
    estimate.outliers = outliers;
    estimate.outlier_reasons.clear();
    for (int station : outliers) estimate.outlier_reasons.push_back(reasons.at(station));
  };
  keep_sets();
  if (estimate.observability != Observability::kFull) return estimate;

  const bool refine = options.refine && options.scale != ScaleModel::kPerMotion;
  if (refine) {
    RefinementOptions refinement = options.refinement;
    refinement.estimate_scale = options.scale == ScaleModel::kCommon;
    RefinementResult refined = RefineMaximumLikelihood(Select(stations, inliers), estimate.eMc,
                                                       estimate.scale.value_or(1.0), refinement);
    if (refined.converged && options.reject_outliers && inliers.size() > 6) {
      const FoundOutliers far = FarResiduals(refined);
      if (!far.stations.empty() && inliers.size() - far.stations.size() >= 3) {
        for (size_t k = 0; k < far.stations.size(); ++k) {
          const int station = inliers[static_cast<size_t>(far.stations[k])];
          outliers.push_back(station);
          reasons[station] = far.reasons[k];
        }
        std::sort(outliers.begin(), outliers.end());
        inliers = Complement(n, outliers);
        refined = RefineMaximumLikelihood(Select(stations, inliers), refined.eMc, refined.scale,
                                          refinement);
      }
    }
    if (refined.converged) {
      estimate.eMc = refined.eMc;
      estimate.fMo = refined.fMo;
      estimate.has_fMo = true;
      estimate.covariance = refined.eMc_covariance;
      estimate.noise_covariance = refined.noise_covariance;
      estimate.robot_rotation_noise = refined.robot_noise.rotation_rad;
      estimate.robot_translation_noise = refined.robot_noise.translation_m;
      if (options.scale == ScaleModel::kCommon) estimate.scale = refined.scale;
      double rotation = 0.0, translation = 0.0;
      for (const auto& r : refined.residuals) {
        translation += r.head<3>().squaredNorm();
        rotation += r.tail<3>().squaredNorm();
      }
      estimate.station_rotation_rms = std::sqrt(rotation / refined.residuals.size());
      estimate.station_translation_rms = std::sqrt(translation / refined.residuals.size());
    } else {
      estimate.message =
          "refinement failed (" + refined.message + "); the linear estimate is given";
    }
  }
  keep_sets();
  FillMotionResiduals(Select(stations, inliers), estimate.eMc, estimate.scale.value_or(1.0),
                      &estimate);
  return estimate;
}

}  // namespace eyeloop::calib
