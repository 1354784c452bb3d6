#include "sim/feature_simulator.h"

#include "core/input_error.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>

namespace eyeloop::sim {

std::vector<Eigen::Vector3d> LayeredScenePoints(int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-0.5, 0.5), y(-0.4, 0.4);
  std::uniform_int_distribution<int> layer(0, 4);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double px = x(rng);
    const double py = y(rng);
    const int depth_layer = layer(rng);
    points.emplace_back(px, py, -0.2 + 0.1 * depth_layer + jitter(rng));
  }
  return points;
}

std::vector<Eigen::Vector3d> PlanarScenePoints(int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-0.5, 0.5), y(-0.4, 0.4);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double px = x(rng);
    points.emplace_back(px, y(rng), 0.0);
  }
  return points;
}

std::vector<Eigen::Vector3d> ClusteredScenePoints(int cluster_count, int points_per_cluster,
                                                  double cluster_radius_m, std::uint32_t seed) {
  if (cluster_count < 1 || points_per_cluster < 1 || !(cluster_radius_m > 0.0)) {
    throw InputError(
        "clustered scene: cluster_count >= 1, points_per_cluster >= 1 and cluster_radius_m > 0 "
        "are required");
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-0.45, 0.45), y(-0.35, 0.35), unit(0.0, 1.0);
  std::uniform_int_distribution<int> layer(0, 4);
  std::vector<Eigen::Vector3d> points;
  for (int cluster = 0; cluster < cluster_count; ++cluster) {
    const Eigen::Vector3d centre{x(rng), y(rng),
                                 -0.2 + 0.1 * layer(rng)};  // braces: drawn left to right
    for (int k = 0; k < points_per_cluster; ++k) {
      // Uniform in the disc: the radius goes as the square root of a uniform draw.
      const double radius = cluster_radius_m * std::sqrt(unit(rng));
      const double angle = 2.0 * M_PI * unit(rng);
      points.push_back(centre +
                       Eigen::Vector3d(radius * std::cos(angle), radius * std::sin(angle), 0.0));
    }
  }
  return points;
}

RepetitiveScene GridScenePoints(int columns, int rows, double period_m) {
  if (columns < 2 || rows < 2 || !(period_m > 0.0)) {
    throw InputError("grid scene: columns >= 2, rows >= 2 and period_m > 0 are required");
  }
  RepetitiveScene scene;
  const int count = columns * rows;
  scene.look_alikes.assign(4, std::vector<int>(count, -1));
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      const int j = row * columns + column;
      scene.points.emplace_back((column - 0.5 * (columns - 1)) * period_m,
                                (row - 0.5 * (rows - 1)) * period_m, 0.0);
      if (column + 1 < columns) scene.look_alikes[0][j] = j + 1;
      if (column > 0) scene.look_alikes[1][j] = j - 1;
      if (row + 1 < rows) scene.look_alikes[2][j] = j + columns;
      if (row > 0) scene.look_alikes[3][j] = j - columns;
    }
  }
  return scene;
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
  if (!(options.look_alike_match_fraction >= 0.0 && options.look_alike_match_fraction <= 1.0)) {
    throw InputError("feature simulation: look_alike_match_fraction must be in [0, 1]");
  }
  const int point_count = static_cast<int>(w_points.size());
  for (size_t d = 0; d < options.look_alikes.size(); ++d) {
    const std::vector<int>& look_alike = options.look_alikes[d];
    if (static_cast<int>(look_alike.size()) != point_count ||
        std::any_of(look_alike.begin(), look_alike.end(),
                    [&](int j) { return j < -1 || j >= point_count; })) {
      throw InputError("feature simulation: look_alikes[" + std::to_string(d) +
                       "] must map each of the " + std::to_string(point_count) +
                       " scene points to -1 or a point's index");
    }
  }
  const std::set<int> broken(options.broken_pairs.begin(), options.broken_pairs.end());
  if (!broken.empty() &&
      (*broken.begin() < 0 || *broken.rbegin() + 2 > static_cast<int>(cMw.size()))) {
    throw InputError("feature simulation: broken_pairs must be pair indices, 0.." +
                     std::to_string(static_cast<int>(cMw.size()) - 2));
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
      const double x_noise = noise(rng);
      keypoints.emplace_back(c_p.x() / c_p.z() + x_noise, c_p.y() / c_p.z() + noise(rng));
    }
    sequence.normalized.push_back(std::move(keypoints));
    sequence.image_names.push_back("image " + std::to_string(i));
  }
  for (size_t i = 0; i + 1 < cMw.size(); ++i) {
    std::vector<vision::FeatureMatch> matches;
    if (broken.count(static_cast<int>(i)) > 0) {
      sequence.matches.emplace_back();
      continue;
    }
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const std::vector<int>* look_alike = nullptr;
    if (!options.look_alikes.empty()) {
      std::uniform_int_distribution<int> shift(0, static_cast<int>(options.look_alikes.size()) - 1);
      look_alike = &options.look_alikes[shift(rng)];
    }
    for (const auto& [point, keypoint] : keypoint_of_point[i]) {
      const auto other = keypoint_of_point[i + 1].find(point);
      if (other == keypoint_of_point[i + 1].end()) continue;
      int second = other->second;
      if (look_alike != nullptr && (*look_alike)[point] >= 0) {
        const auto slipped = keypoint_of_point[i + 1].find((*look_alike)[point]);
        if (slipped != keypoint_of_point[i + 1].end() &&
            unit(rng) < options.look_alike_match_fraction) {
          second = slipped->second;
        }
      }
      matches.emplace_back(keypoint, second);
    }
    const int second_count = static_cast<int>(sequence.normalized[i + 1].size());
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
