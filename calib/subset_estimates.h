// Estimates of eMc from random subsets of the stations (Andreff et al., RR-3507, 3.3: "En
// effectuant n tirages aléatoires de k images parmi la séquence disponible, on peut calculer n
// estimations de la transformation pince-caméra"), and their robust mean.
#pragma once

#include "calib/handeye_estimate.h"
#include "calib/kronecker.h"
#include "calib/robust_mean.h"
#include "calib/station.h"

#include <cstdint>
#include <vector>

namespace eyeloop::calib {

struct SubsetOptions {
  int subset_size = 3;     ///< k stations per subset (>= 3)
  int subset_count = 30;   ///< n subsets (fewer when there are fewer distinct subsets)
  std::uint32_t seed = 1;  ///< the draws are reproducible
  LinearOptions linear;
};

struct SubsetEstimate {
  Eigen::Isometry3d eMc;
  std::vector<int> stations;  ///< the subset, sorted
};

/// Linear estimates (SolveLinear) on random subsets, keeping those whose verdict is kFull.
/// Each subset's stations stay in input order, so its motions are those of the full set's pairs.
std::vector<SubsetEstimate> EstimateOnRandomSubsets(const std::vector<Station>& stations,
                                                    const SubsetOptions& options);

/// RR-3507's robust "mean" transform: the subset estimates averaged by MeanTransform.
/// kUnobservable with a message when no subset determined eMc.
HandEyeEstimate SubsetMean(const std::vector<Station>& stations, const SubsetOptions& options,
                           const RobustMeanOptions& mean_options);

}  // namespace eyeloop::calib
