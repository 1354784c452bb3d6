#include "app/station_residuals_report.h"

#include "core/units.h"

#include <cmath>
#include <iomanip>

namespace eyeloop::app {

void PrintStationResiduals(std::ostream& out,
                           const std::vector<calib::StationResidual>& residuals) {
  if (residuals.empty()) return;
  out << "station residuals against the estimate (target pose measured vs predicted; "
         "Mahalanobis distance d, 6 dof: near 2.3 for a station its noise explains, above 4.7 once "
         "in a thousand):\n";
  const std::ios::fmtflags flags = out.flags();
  const std::streamsize precision = out.precision();
  out << std::fixed;
  for (const calib::StationResidual& residual : residuals) {
    out << "  station " << std::setw(3) << residual.station << ": " << std::setprecision(3)
        << std::setw(7) << residual.rotation_rad / kDegree << " deg " << std::setprecision(2)
        << std::setw(8) << 1e3 * residual.translation_m << " mm  d " << std::setprecision(1)
        << std::setw(5) << residual.mahalanobis;
    if (!residual.inlier) out << "  left out: " << residual.reason;
    out << "\n";
  }
  out.flags(flags);
  out.precision(precision);
}

nlohmann::ordered_json StationResidualsToJson(
    const std::vector<calib::StationResidual>& residuals) {
  nlohmann::ordered_json json = nlohmann::ordered_json::array();
  for (const calib::StationResidual& residual : residuals) {
    nlohmann::ordered_json entry = {
        {"station", residual.station},
        {"inlier", residual.inlier},
        {"rotation_deg", residual.rotation_rad / kDegree},
        {"translation_mm", 1e3 * residual.translation_m},
        {"mahalanobis", std::isfinite(residual.mahalanobis)
                            ? nlohmann::ordered_json(residual.mahalanobis)
                            : nlohmann::ordered_json()}};
    if (!residual.inlier) entry["reason"] = residual.reason;
    json.push_back(entry);
  }
  return json;
}

}  // namespace eyeloop::app
