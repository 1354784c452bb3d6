// The human-readable summary of a hand-eye estimate that eyeloop's commands print.
#pragma once

#include "app/estimate_json.h"
#include "calib/handeye_estimate.h"

#include <ostream>

namespace eyeloop::app {

/// Writes the verdict in words, the pose (translation in m, quaternion w x y z, theta-u in deg),
/// the uncertainty (1-sigma, mm and deg), scale, outliers and residuals.
void PrintSummary(std::ostream& out, const calib::HandEyeEstimate& estimate,
                  const EstimateJsonContext& context);

}  // namespace eyeloop::app
