// `eyeloop calibrate --lcm-log FILE`: the stations of a recorded mission (the tag detected in
// each image, the robot pose interpolated at its time), the time-offset re-solve, and the log's
// summary and JSON. Apart from calibrate_command.cc because it loads ViSP's AprilTag detection
// and OpenCV's codecs, which the light `eyeloop` executable does not (docs/benchmarks/startup.md).
#pragma once

#include "core/progress.h"

#include "calib/handeye_estimate.h"
#include "calib/station.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace eyeloop::app {

/// The options of an LCM log input, as typed (registered by calibrate_command.cc).
struct LogOptionText {
  std::string path;
  std::string camera_name, intrinsics;
  bool sim_camera = false;
  std::string tag_size, tag_id;
  std::string time_offset = "0";
  std::string estimate_time_offset;  ///< the search range, s; empty: not asked
};

/// One solve of the chosen method on eye-in-hand or eye-to-hand stations as read.
using StationSolver = std::function<calib::HandEyeEstimate(const std::vector<calib::Station>&)>;

/// What a log gave: the stations solved (at the estimated offset when asked and found), the
/// estimate, and the log's summary lines and the JSON's "log" section.
struct LogCalibration {
  std::vector<calib::Station> stations;
  calib::HandEyeEstimate estimate;
  std::string summary;
  nlohmann::ordered_json json;
};

/// Checks the log options, reads the log, solves with `solve`, and with --estimate-time-offset
/// solves again at the offset found. `out` gets the log's summary when the log has too few
/// stations (then InputError).
/// @throws InputError on bad options, an unreadable log, or fewer than io::kMinimumStations.
LogCalibration CalibrateFromLog(const LogOptionText& text, bool eye_to_hand,
                                const StationSolver& solve, std::ostream& out,
                                const ProgressCallback& progress = {});

}  // namespace eyeloop::app
