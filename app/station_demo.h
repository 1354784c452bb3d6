// The demo's first part: eMc calibrated from simulated stations by eyeloop's pipeline, and
// compared with the truth and with OpenCV's and ViSP's methods on the same stations.
#pragma once

#include "calib/handeye_estimate.h"
#include "sim/station_simulator.h"

#include <nlohmann/json.hpp>

#include <ostream>
#include <string>

namespace eyeloop::app {

struct StationDemoResult {
  sim::SimulatedStations simulated;  ///< the stations and the truth (eMc, wrong stations)
  calib::HandEyeEstimate estimate;   ///< eyeloop's pipeline on them
  nlohmann::ordered_json json;       ///< estimate, truth, comparison with the peers
};

/// Simulates the stations, calibrates, prints the comparison on `out` as step `step` of the
/// demo; writes the stations as an interchange CSV when `csv_path` is not empty.
StationDemoResult RunStationDemo(const sim::StationSimulationOptions& simulation,
                                 const std::string& csv_path, const std::string& step,
                                 std::ostream& out);

}  // namespace eyeloop::app
