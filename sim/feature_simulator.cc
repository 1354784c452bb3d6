#include "sim/feature_simulator.h"

#include "core/input_error.h"

#include <algorithm>
#include <map>
#include <random>

namespace eyeloop::sim {

std::vector<Eigen::Vector3d> LayeredScenePoints(int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-0.5, 0.5), y(-0.4, 0.4);
  std::uniform_int_distribution<int> layer(0, 4);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    points.emplace_back(x(rng), y(rng), -0.2 + 0.1 * layer(rng) + jitter(rng));
  }
  return points;
}

std::vector<Eigen::Vector3d> PlanarScenePoints(int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-0.5, 0.5), y(-0.4, 0.4);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) points.emplace_back(x(rng), y(rng), 0.0);
  return points;
}

vision::FeatureSequence SimulateFeatureSequence(const std::vector<Eigen::Isometry3d>& cMw,
                                                   const std::vector<Eigen::Vector3d>& w_points,
                                                   const FeatureSimulationOptions& options) {
  if (!(options.focal_px > 0.0) || !(options.noise_px >= 0.0) ||
      !(options.wrong_match_fraction >= 0.0 && options.wrong_match_fraction <= 1.0)) {
    throw InputError(
        "feature simulation: focal_px > 0, noise_px >= 0 and "
        "wrong_match_fraction in [0, 1] are required");
  }
  std::mt19937 rng(options.seed);
  // std::normal_distribution needs a positive sigma; no noise is drawn without one.
  std::normal_distribution<double> normal(0.0, 1.0);
  const double sigma = options.noise_px / options.focal_px;
  const auto noise = [&](std::mt19937& generator) {
    return sigma > 0.0 ? sigma * normal(generator) : 0.0;
  };
  vision::FeatureSequence sequence;
  std::vector<std::map<int, int>> keypoint_of_point(cMw.size());  // [image]: point -> keypoint
  for (size_t i = 0; i < cMw.size(); ++i) {
    std::vector<int> seen;
    for (int j = 0; j < static_cast<int>(w_points.size()); ++j) {
      const Eigen::Vector3d c_p = cMw[i] * w_points[j];
      if (c_p.z() <= 0.0) continue;
      const double u = options.u0 + options.focal_px * c_p.x() / c_p.z();
      const double v = options.v0 + options.focal_px * c_p.y() / c_p.z();
      if (u < 0.0 || v < 0.0 || u > options.width - 1.0 || v > options.height - 1.0) continue;
      seen.push_back(j);
    }
    std::shuffle(seen.begin(), seen.end(), rng);
    std::vector<Eigen::Vector2d> keypoints;
    for (int j : seen) {
      const Eigen::Vector3d c_p = cMw[i] * w_points[j];
      keypoint_of_point[i][j] = static_cast<int>(keypoints.size());
      keypoints.emplace_back(c_p.x() / c_p.z() + noise(rng), c_p.y() / c_p.z() + noise(rng));
    }
    sequence.normalized.push_back(std::move(keypoints));
    sequence.image_names.push_back("image " + std::to_string(i));
  }
  for (size_t i = 0; i + 1 < cMw.size(); ++i) {
    std::vector<vision::FeatureMatch> matches;
    for (const auto& [point, keypoint] : keypoint_of_point[i]) {
      const auto other = keypoint_of_point[i + 1].find(point);
      if (other != keypoint_of_point[i + 1].end()) matches.emplace_back(keypoint, other->second);
    }
    const int second_count = static_cast<int>(sequence.normalized[i + 1].size());
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::uniform_int_distribution<int> any(0, std::max(0, second_count - 1));
    for (vision::FeatureMatch& match : matches) {
      if (unit(rng) < options.wrong_match_fraction) match.second = any(rng);
    }
    std::sort(matches.begin(), matches.end());
    sequence.matches.push_back(std::move(matches));
  }
  return sequence;
}

}  // namespace eyeloop::sim
