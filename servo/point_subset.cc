#include "servo/point_subset.h"

#include <algorithm>

namespace eyeloop::servo {

std::vector<int> SpanningPoints(const std::vector<Eigen::Vector3d>& model_points_o) {
  const int count = static_cast<int>(model_points_o.size());
  std::vector<int> chosen;
  if (count <= 4) {
    for (int k = 0; k < count; ++k) chosen.push_back(k);
    return chosen;
  }
  const auto extreme = [&](double sx, double sy) {
    int best = 0;
    for (int k = 1; k < count; ++k) {
      const Eigen::Vector3d& p = model_points_o[static_cast<size_t>(k)];
      const Eigen::Vector3d& b = model_points_o[static_cast<size_t>(best)];
      if (sx * p.x() + sy * p.y() > sx * b.x() + sy * b.y()) best = k;
    }
    return best;
  };
  chosen = {extreme(1, 1), extreme(-1, -1), extreme(1, -1), extreme(-1, 1)};
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  return chosen;
}

}  // namespace eyeloop::servo
