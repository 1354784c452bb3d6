// `eyeloop calibrate DIR`'s report of what `eyeloop poses` saw in each station's image: the
// points its pose used and their reprojection RMS (io/target_detections.h), station by station,
// with the stations the calibration left out as outliers named by their images.
#pragma once

#include "io/target_detections.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace eyeloop::app {

/// A pose folder's detections, in its stations' order.
struct StationDetections {
  std::string path;           ///< the detections file
  std::vector<long> indices;  ///< each station's pose-file index
  /// Each station's line of the file; nullopt where it has none (a pose file from another run).
  std::vector<std::optional<io::TargetDetection>> detections;
};

/// The detections file of `folder` (io::kTargetDetectionsFile) for the stations of pose-file
/// `indices`, or nullopt when the folder has none.
/// @throws InputError as io::ReadTargetDetections.
std::optional<StationDetections> ReadStationDetections(const std::string& folder,
                                                       const std::vector<long>& indices);

/// Lines for the summary: how many stations have a detection, the points per pose (fewest,
/// median, most), the reprojection RMS (median, largest and its station), every station left
/// out as an outlier (`outliers`, 0-based) with its image, and the stations without a line.
void PrintStationDetections(std::ostream& out, const StationDetections& detections,
                            const std::vector<int>& outliers);

/// The report's "detections": {"file", "stations": [{"station" (0-based), "index", "image",
/// "points", "rejected_points", "reprojection_rms_px", "outlier"}, ...]}, a station without a
/// line having only "station", "index" and "outlier".
nlohmann::ordered_json StationDetectionsToJson(const StationDetections& detections,
                                               const std::vector<int>& outliers);

}  // namespace eyeloop::app
