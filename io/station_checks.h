// The checks every station reader applies to the stations it read: enough of them, and no two
// alike (a calibration can use neither fewer than three stations nor a repeated one).
#pragma once

#include "calib/station.h"

#include <Eigen/Geometry>

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace eyeloop::io {

/// The fewest stations a reader accepts: hand-eye calibration needs two motions with
/// non-parallel rotation axes, hence at least three stations.
inline constexpr int kMinimumStations = 3;

/// Two stations are duplicates when every element of their fMe and cMo 4x4 matrices agrees
/// within this (absolute; metres for translations).
inline constexpr double kDuplicateTolerance = 1e-12;

/// The duplicate pair (earlier, later) with the smallest later index, then the smallest earlier
/// index; none when all stations differ. Near O(N log N).
std::optional<std::pair<size_t, size_t>> FindDuplicateStations(
    const std::vector<calib::Station>& stations);

/// The first duplicate pair of poses (every element within kDuplicateTolerance), as
/// FindDuplicateStations finds duplicate stations.
std::optional<std::pair<size_t, size_t>> FindDuplicatePoses(
    const std::vector<Eigen::Isometry3d>& poses);

}  // namespace eyeloop::io
