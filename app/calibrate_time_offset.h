// `eyeloop calibrate --lcm-log FILE --estimate-time-offset RANGE_S`: the camera-to-robot time
// offset estimated from the stations of a log, the hand-eye transform solved again at it, and
// what the summary and the JSON say of it.
#pragma once

#include "calib/handeye_estimate.h"
#include "calib/station.h"
#include "calib/time_offset.h"
#include "core/progress.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <vector>

namespace eyeloop::app {

/// The time offset as asked (--time-offset) and as found (--estimate-time-offset).
struct TimeOffsetReport {
  double applied_s = 0.0;  ///< --time-offset
  std::optional<calib::TimeOffsetEstimate> estimate;
  /// applied_s + the estimate when determined.
  std::optional<double> total_s() const {
    if (!estimate || !estimate->offset_s) return std::nullopt;
    return applied_s + *estimate->offset_s;
  }
};

/// One hand-eye solve of the command's method on some stations.
using HandEyeSolver =
    std::function<calib::HandEyeEstimate(const std::vector<calib::Station>& stations)>;

/// The stations and estimate to report, and what was found of the offset.
struct TimeOffsetResolution {
  TimeOffsetReport report;
  std::vector<calib::Station> stations;
  calib::HandEyeEstimate estimate;
};

/// Estimates the time offset within +-range_s of the applied one and, when the data determine it,
/// solves again there. `stations_at(d)` gives the stations with their robot poses taken at
/// (image time + applied offset + d); `stations` and `estimate` are those at d = 0. Only the
/// estimate's inliers (all stations when it names none) are re-timed for the search, which starts
/// from its eMc. When the estimate's translation is not usable, nothing is searched: the report
/// says why (the verdict), and the stations and estimate are returned unchanged, as they are when
/// the offset is not determined; otherwise they are stations_at(offset) and solve(them).
TimeOffsetResolution ResolveAtEstimatedTimeOffset(const calib::StationsAtOffset& stations_at,
                                                  std::vector<calib::Station> stations,
                                                  calib::HandEyeEstimate estimate,
                                                  const HandEyeSolver& solve, double applied_s,
                                                  double range_s, bool eye_to_hand,
                                                  const ProgressCallback& progress = {});

/// The "time_offset" object of the JSON's "log" section: applied_s and estimated always; when
/// estimated, determined, offset_s (the total, null when undetermined), sigma_s, search_range_s,
/// cost_decrease and message; then the sign convention.
nlohmann::ordered_json TimeOffsetToJson(const TimeOffsetReport& report);

}  // namespace eyeloop::app
