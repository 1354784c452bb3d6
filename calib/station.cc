#include "calib/station.h"

#include "core/internal_error.h"
#include "core/pose.h"

#include <algorithm>
#include <string>

namespace eyeloop::calib {

void ValidateStations(const std::vector<Station>& stations) {
  for (size_t i = 0; i < stations.size(); ++i) {
    const std::string where = "station " + std::to_string(i) + " (0-based): ";
    ValidatePose(stations[i].fMe, where + "fMe");
    ValidatePose(stations[i].cMo, where + "cMo");
  }
}

void ValidateMotions(const std::vector<Motion>& motions) {
  for (size_t k = 0; k < motions.size(); ++k) {
    const std::string where = "motion " + std::to_string(k) + " (0-based): ";
    ValidatePose(motions[k].A, where + "A");
    ValidatePose(motions[k].B, where + "B");
  }
}

Motion MotionBetween(const std::vector<Station>& stations, int from, int to) {
  EYELOOP_DEMAND(from >= 0 && to >= 0 && from < static_cast<int>(stations.size()) &&
         to < static_cast<int>(stations.size()));
  Motion motion;
  motion.A = stations[from].cMo * stations[to].cMo.inverse();
  motion.B = stations[from].fMe.inverse() * stations[to].fMe;
  motion.from = from;
  motion.to = to;
  return motion;
}

std::vector<Motion> MotionsFromStations(const std::vector<Station>& stations,
                                        PairSelection selection) {
  const int n = static_cast<int>(stations.size());
  std::vector<Motion> motions;
  if (n < 2) return motions;
  motions.reserve(2 * static_cast<size_t>(n));
  for (int i = 0; i + 1 < n; ++i) motions.push_back(MotionBetween(stations, i, i + 1));
  if (selection == PairSelection::kConsecutiveAndLong) {
    const int h = std::max(2, n / 2);
    for (int i = 0; i + h < n; ++i) motions.push_back(MotionBetween(stations, i, i + h));
  }
  return motions;
}

std::vector<Station> ToEyeInHandForm(const std::vector<Station>& eye_to_hand_stations) {
  std::vector<Station> out = eye_to_hand_stations;
  for (Station& station : out) station.fMe = station.fMe.inverse();
  return out;
}

}  // namespace eyeloop::calib
