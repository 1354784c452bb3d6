// `eyeloop calibrate --robot-stream A.csv --camera-stream B.csv`: calibration from two
// unsynchronized streams of time-stamped poses (io/pose_stream_csv.h), robot fMe(t) and camera
// cMo(t), with an unknown constant offset between their clocks and different rates. The offset
// is found coarsely by correlating the streams' angular speeds (calib/pose_streams.h), then by
// the maximum-likelihood profile of --lcm-log's estimate (calib/time_offset.h); each station
// pairs a camera sample with the robot pose interpolated on SE(3) at its time plus the offset;
// the stations are chosen where the poses are spread, not all of the thousands of samples.
#pragma once

#include "app/calibrate_log.h"
#include "app/calibrate_time_offset.h"

#include <nlohmann/json.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace eyeloop::app {

struct StreamOptionText {
  std::string robot_path, camera_path;
  std::string stations = "60";  ///< how many stations to choose
};

struct StreamCalibration {
  std::vector<calib::Station> stations;
  calib::HandEyeEstimate estimate;
  std::string summary;
  nlohmann::ordered_json json;  ///< the JSON's "streams" section
};

/// Reads both streams, finds the offset within `applied_s` +- `range_s` (coarse, then fine),
/// chooses the stations and solves with `solve` at the offset found.
/// @throws InputError (exit 2) for an unreadable stream, streams that do not overlap in time,
///   a coarse search whose best offset is at the edge of its range ("widen
///   --estimate-time-offset"), or fewer than io::kMinimumStations stations.
StreamCalibration CalibrateFromStreams(const StreamOptionText& text, double applied_s,
                                       double range_s, bool eye_to_hand, const StationSolver& solve,
                                       const ProgressCallback& progress = {});

}  // namespace eyeloop::app
