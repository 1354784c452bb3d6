#include "io/station_checks.h"

#include <algorithm>

namespace eyeloop::io {
namespace {

bool StationsEqual(const calib::Station& a, const calib::Station& b) {
  return (a.fMe.matrix() - b.fMe.matrix()).cwiseAbs().maxCoeff() <= kDuplicateTolerance &&
         (a.cMo.matrix() - b.cMo.matrix()).cwiseAbs().maxCoeff() <= kDuplicateTolerance;
}

}  // namespace

// The duplicate pair (earlier, later) with the smallest later index, then the smallest earlier
// index; none if all stations differ. Sorting by one coordinate keeps this near O(N log N).
std::optional<std::pair<size_t, size_t>> FindDuplicateStations(const std::vector<calib::Station>& stations) {
  std::vector<size_t> order(stations.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto key = [&](size_t i) { return stations[i].fMe.translation().x(); };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key(a) < key(b); });
  std::optional<std::pair<size_t, size_t>> best;
  for (size_t a = 0; a < order.size(); ++a) {
    for (size_t b = a + 1; b < order.size() && key(order[b]) - key(order[a]) <= kDuplicateTolerance;
         ++b) {
      if (!StationsEqual(stations[order[a]], stations[order[b]])) continue;
      const std::pair<size_t, size_t> pair(std::min(order[a], order[b]),
                                           std::max(order[a], order[b]));
      if (!best || pair.second < best->second ||
          (pair.second == best->second && pair.first < best->first)) {
        best = pair;
      }
    }
  }
  return best;
}

// The first duplicate pair of robot poses, as FindDuplicate finds duplicate stations.
std::optional<std::pair<size_t, size_t>> FindDuplicatePoses(
    const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<calib::Station> stations(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) stations[i].fMe = poses[i];
  return FindDuplicateStations(stations);
}

}  // namespace eyeloop::io
