// Each station's residual against a maximum-likelihood estimate: how far the target pose it
// measured (cMo) is from the one the estimate predicts, (fMe * eMc)^-1 * fMo, as the refinement
// defines it (calib/refinement.h: camera frame, r_t then r_R), in words a user reads: the
// rotation angle, the translation distance and the Mahalanobis distance under the station's own
// residual covariance (the camera noise the stations show, and the robot's).
#pragma once

#include "calib/handeye_estimate.h"
#include "calib/station.h"

#include <string>
#include <vector>

namespace eyeloop::calib {

struct StationResidual {
  int station = 0;             ///< 0-based, input order
  bool inlier = true;          ///< used by the estimate
  double rotation_rad = 0.0;   ///< |r_R|
  double translation_m = 0.0;  ///< |r_t|
  double mahalanobis = 0.0;    ///< sqrt(r^T S^-1 r), 6 degrees of freedom
  std::string reason;          ///< an outlier's: why the estimate left it out
};

/// The residual of every station, inliers and outliers, in input order; empty when the estimate
/// has no maximum-likelihood solution (not fully determined, no fMo or no noise covariance).
/// `stations` are the estimate's own (eye-in-hand form, as the pipeline solved them).
std::vector<StationResidual> StationResiduals(const std::vector<Station>& stations,
                                              const HandEyeEstimate& estimate);

}  // namespace eyeloop::calib
