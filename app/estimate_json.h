// The JSON form of a hand-eye estimate, as `eyeloop calibrate --json` writes it.
#pragma once

#include "calib/handeye_estimate.h"

#include <nlohmann/json.hpp>

namespace eyeloop::app {

struct EstimateJsonContext {
  bool eye_to_hand = false;  ///< name the poses fMc / eMo instead of eMc / fMo
  bool scale_requested = false;
  int station_count = 0;
};

/// {"eMc": {"translation": [x, y, z] | null, "quaternion_wxyz": [w, x, y, z] | null},
///  "observability": ..., "free_translation_axis": [...] (up to a line only), "scale" /
///  "scales", "inliers", "outliers", "covariance": 6x6 | null, "residuals": {...}, "method"}.
/// An undetermined component is null, never a number that looks known.
/// {"translation": [x, y, z], "quaternion_wxyz": [w, x, y, z]} of a pose aMb (metres).
nlohmann::ordered_json PoseToJson(const Eigen::Isometry3d& aMb);

nlohmann::ordered_json EstimateToJson(const calib::HandEyeEstimate& estimate,
                                      const EstimateJsonContext& context);

}  // namespace eyeloop::app
