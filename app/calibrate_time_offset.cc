#include "app/calibrate_time_offset.h"

#include "calib/observability.h"

#include <string>
#include <utility>

namespace eyeloop::app {

TimeOffsetResolution ResolveAtEstimatedTimeOffset(const calib::StationsAtOffset& stations_at,
                                                  std::vector<calib::Station> stations,
                                                  calib::HandEyeEstimate estimate,
                                                  const HandEyeSolver& solve, double applied_s,
                                                  double range_s, bool eye_to_hand,
                                                  const ProgressCallback& progress) {
  TimeOffsetResolution resolution;
  resolution.report.applied_s = applied_s;
  if (!estimate.IsTranslationUsable()) {
    calib::TimeOffsetEstimate undetermined;
    undetermined.range_s = range_s;
    undetermined.message =
        "time offset not determined: it needs the hand-eye transform fully determined at the "
        "applied offset, and the verdict there is " +
        calib::ToString(estimate.observability);
    resolution.report.estimate = undetermined;
  } else {
    // The inliers at the applied offset, their robot poses re-interpolated at each offset.
    std::vector<int> inliers = estimate.inliers;
    if (inliers.empty()) {  // the method does not say
      for (int i = 0; i < static_cast<int>(stations.size()); ++i) inliers.push_back(i);
    }
    const calib::StationsAtOffset inliers_at = [&](double offset_s) {
      const std::vector<calib::Station> all = stations_at(offset_s);
      std::vector<calib::Station> selected;
      for (const int i : inliers) selected.push_back(all[i]);
      return selected;
    };
    calib::TimeOffsetOptions options;
    options.progress = progress;
    options.range_s = range_s;
    options.eye_to_hand = eye_to_hand;
    resolution.report.estimate = calib::EstimateTimeOffset(inliers_at, estimate.eMc, options);
    if (resolution.report.estimate->determined) {
      stations = stations_at(*resolution.report.estimate->offset_s);
      estimate = solve(stations);
    }
  }
  resolution.stations = std::move(stations);
  resolution.estimate = std::move(estimate);
  return resolution;
}

nlohmann::ordered_json TimeOffsetToJson(const TimeOffsetReport& report) {
  nlohmann::ordered_json time_offset = {{"applied_s", report.applied_s},
                                        {"estimated", report.estimate.has_value()}};
  if (report.estimate) {
    const calib::TimeOffsetEstimate& estimate = *report.estimate;
    const std::optional<double> total = report.total_s();
    time_offset["determined"] = estimate.determined;
    time_offset["offset_s"] = total ? nlohmann::ordered_json(*total) : nlohmann::ordered_json();
    time_offset["sigma_s"] =
        estimate.sigma_s ? nlohmann::ordered_json(*estimate.sigma_s) : nlohmann::ordered_json();
    time_offset["search_range_s"] = estimate.range_s;
    time_offset["cost_decrease"] = estimate.cost_decrease;
    time_offset["message"] = estimate.message;
  }
  time_offset["sign"] =
      "the robot pose of an image stamped t is the one at t + offset (robot clock)";
  return time_offset;
}

}  // namespace eyeloop::app
