// eyeloop's default calibration: RR-3507's linear method, made robust to wrong stations, then
// refined to the maximum-likelihood estimate with its covariance.
//
//  1. Linear method on all stations (kronecker.h): the observability verdict. Anything short of
//     kFull is answered there, as the linear method found it; nothing is refined that the data
//     do not determine.
//  2. Robust start (with >= 6 stations): linear estimates on random 3-station subsets and on all
//     stations; keep the one whose implied target poses fMe_i eMc cMo_i have the least median
//     spread (least median of squares, valid with up to half the stations wrong); stations far
//     beyond that median are outliers.
//  3. Linear method on the inliers, then maximum-likelihood refinement (refinement.h) with noise
//     levels estimated from the data; stations whose refined residual is still far out (chi-square
//     at 0.999 and 4.5x the median) are dropped and the refinement repeated once.
#pragma once

#include "calib/handeye_estimate.h"
#include "calib/kronecker.h"
#include "calib/refinement.h"
#include "calib/station.h"
#include "calib/subset_estimates.h"

#include <vector>

namespace eyeloop::calib {

struct PipelineOptions {
  ScaleModel scale = ScaleModel::kMetric;
  bool reject_outliers = true;
  /// First, coarse pass: times the median deviation (see outliers.h). Set for gross errors
  /// (pose flips, wrong detections) under anisotropic camera noise (depth noise several times
  /// the lateral one); the Mahalanobis pass after refinement catches the finer ones.
  double outlier_factor = 5.0;
  SubsetOptions subsets;  ///< for the robust start
  bool refine = true;     ///< maximum likelihood (not with ScaleModel::kPerMotion)
  RefinementOptions refinement;
};

/// Calibrates eye-in-hand stations (ToEyeInHandForm for eye-to-hand ones). Never throws on
/// degenerate data: the verdict and message say what is determined.
HandEyeEstimate Calibrate(const std::vector<Station>& stations,
                          const PipelineOptions& options = {});

}  // namespace eyeloop::calib
