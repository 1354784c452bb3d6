// Each station's residual against the calibration (calib/station_residuals.h), for calibrate's
// console and JSON: rotation in degrees, translation in millimetres, the Mahalanobis distance,
// and why an outlier was left out.
#pragma once

#include "calib/station_residuals.h"

#include <nlohmann/json.hpp>

#include <ostream>
#include <vector>

namespace eyeloop::app {

/// One line per station (0-based, as "outlier stations" are named), outliers marked with their
/// reason; nothing when `residuals` is empty.
void PrintStationResiduals(std::ostream& out, const std::vector<calib::StationResidual>& residuals);

/// [{"station", "inlier", "rotation_deg", "translation_mm", "mahalanobis", "reason"}], the
/// reason only for an outlier.
nlohmann::ordered_json StationResidualsToJson(const std::vector<calib::StationResidual>& residuals);

}  // namespace eyeloop::app
