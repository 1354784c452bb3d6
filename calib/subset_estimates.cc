#include "calib/subset_estimates.h"

#include <algorithm>
#include <numeric>
#include <random>
#include <set>

namespace eyeloop::calib {

std::vector<SubsetEstimate> EstimateOnRandomSubsets(const std::vector<Station>& stations,
                                                    const SubsetOptions& options) {
  const int n = static_cast<int>(stations.size());
  const int k = std::clamp(options.subset_size, 3, std::max(3, n));
  std::vector<SubsetEstimate> estimates;
  if (n < 3) return estimates;
  std::mt19937 rng(options.seed);
  std::vector<int> indices(n);
  std::iota(indices.begin(), indices.end(), 0);
  std::set<std::vector<int>> drawn;
  // Distinct subsets only; give up drawing after a few repeats (small N has few subsets).
  for (int attempt = 0;
       attempt < 4 * options.subset_count && static_cast<int>(drawn.size()) < options.subset_count;
       ++attempt) {
    std::vector<int> subset;
    std::sample(indices.begin(), indices.end(), std::back_inserter(subset), k, rng);
    if (!drawn.insert(subset).second) continue;
    std::vector<Station> chosen;
    for (int index : subset) chosen.push_back(stations[index]);
    const HandEyeEstimate estimate = SolveLinear(chosen, options.linear);
    if (estimate.observability == Observability::kFull) estimates.push_back({estimate.eMc, subset});
  }
  return estimates;
}

HandEyeEstimate SubsetMean(const std::vector<Station>& stations, const SubsetOptions& options,
                           const RobustMeanOptions& mean_options) {
  HandEyeEstimate result;
  result.method = "subset-mean";
  const std::vector<SubsetEstimate> estimates = EstimateOnRandomSubsets(stations, options);
  if (estimates.empty()) {
    result.message = "no random subset of stations determines eMc";
    return result;
  }
  std::vector<Eigen::Isometry3d> samples;
  for (const SubsetEstimate& estimate : estimates) samples.push_back(estimate.eMc);
  const MeanTransformResult mean = MeanTransform(samples, mean_options);
  result.eMc = mean.aMb;
  result.observability = Observability::kFull;
  if (!mean.converged) result.message = "the M-estimator did not converge on every component";
  for (int i = 0; i < static_cast<int>(stations.size()); ++i) result.inliers.push_back(i);
  result.motion_count = static_cast<int>(estimates.size());
  return result;
}

}  // namespace eyeloop::calib
