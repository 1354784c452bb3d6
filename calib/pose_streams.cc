#include "calib/pose_streams.h"

#include "calib/pose_history.h"
#include "core/rotation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace eyeloop::calib {
namespace {

// The most grid points of one correlation: about 2.8 hours of a stream at 5 ms steps.
constexpr double kMaxGridPoints = 2e6;

double Angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return RotationLog(a.transpose() * b).norm();
}

// The stream's angular speed at `t_s`: the rotation between its poses at t -+ baseline / 2, over
// the baseline; none where the stream does not cover that span.
std::optional<double> AngularSpeedAt(const std::vector<TimedPose>& stream, double t_s,
                                     const CoarseTimeOffsetOptions& options) {
  const std::optional<Eigen::Isometry3d> before =
      PoseAt(stream, t_s - 0.5 * options.baseline_s, options.max_gap_s);
  const std::optional<Eigen::Isometry3d> after =
      PoseAt(stream, t_s + 0.5 * options.baseline_s, options.max_gap_s);
  if (!before || !after) return std::nullopt;
  return Angle(before->linear(), after->linear()) / options.baseline_s;
}

}  // namespace

std::optional<Eigen::Isometry3d> PoseAt(const std::vector<TimedPose>& stream, double t_s,
                                        double max_gap_s) {
  if (stream.size() < 2 || !(t_s >= stream.front().t_s) || !(t_s <= stream.back().t_s)) {
    return std::nullopt;
  }
  const auto after = std::lower_bound(stream.begin(), stream.end(), t_s,
                                      [](const TimedPose& p, double t) { return p.t_s < t; });
  if (after->t_s == t_s) return after->pose;
  const auto before = after - 1;
  const double span = after->t_s - before->t_s;
  if (span > max_gap_s) return std::nullopt;
  return InterpolatePose(before->pose, after->pose, (t_s - before->t_s) / span);
}

CoarseTimeOffset CorrelateAngularSpeeds(const std::vector<TimedPose>& robot,
                                        const std::vector<TimedPose>& camera,
                                        const CoarseTimeOffsetOptions& options) {
  CoarseTimeOffset result;
  if (robot.size() < 2 || camera.size() < 2) {
    result.message = "a stream has fewer than two poses";
    return result;
  }
  // Both streams' angular speeds on one grid, once: camera sample i at t_i = t_0 + i * step,
  // the robot's at t_i + center - range + j * step, so that lag k pairs camera i with robot
  // i + k (offset center - range + k * step).
  if (!(options.range_s > 0.0) || !(options.step_s > 0.0) || !(options.baseline_s > 0.0) ||
      !(options.max_gap_s > 0.0)) {
    result.message = "the search's range, step, baseline and gap must be > 0";
    return result;
  }
  const double step_count = std::floor(options.range_s / options.step_s);
  if (!(step_count <= kMaxGridPoints)) {
    result.message = "the offsets searched are too many steps for one correlation";
    return result;
  }
  const int steps = static_cast<int>(step_count);
  const double t0 = camera.front().t_s;
  const double grid = std::floor((camera.back().t_s - t0) / options.step_s) + 1.0;
  if (!(grid <= kMaxGridPoints)) {
    result.message = "the camera's stream spans more than " +
                     std::to_string(static_cast<long>(kMaxGridPoints * options.step_s)) +
                     " s, too long for one correlation";
    return result;
  }
  const int n_camera = static_cast<int>(grid);
  std::vector<std::optional<double>> camera_speed(static_cast<size_t>(n_camera));
  for (int i = 0; i < n_camera; ++i) {
    camera_speed[static_cast<size_t>(i)] = AngularSpeedAt(camera, t0 + i * options.step_s, options);
  }
  const double robot_t0 = t0 + options.center_s - steps * options.step_s;
  std::vector<std::optional<double>> robot_speed(static_cast<size_t>(n_camera + 2 * steps));
  for (size_t j = 0; j < robot_speed.size(); ++j) {
    robot_speed[j] =
        AngularSpeedAt(robot, robot_t0 + static_cast<double>(j) * options.step_s, options);
  }
  std::vector<double> correlations;
  std::vector<double> overlaps;
  for (int k = 0; k <= 2 * steps; ++k) {
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    int n = 0;
    for (int i = 0; i < n_camera; ++i) {
      const std::optional<double>& a_speed = camera_speed[static_cast<size_t>(i)];
      const std::optional<double>& b_speed = robot_speed[static_cast<size_t>(i + k)];
      if (!a_speed || !b_speed) continue;
      const double a = *a_speed, b = *b_speed;
      sa += a, sb += b, saa += a * a, sbb += b * b, sab += a * b;
      ++n;
    }
    double correlation = std::numeric_limits<double>::quiet_NaN();
    if (n >= 20) {
      const double va = saa - sa * sa / n, vb = sbb - sb * sb / n;
      if (va > 0.0 && vb > 0.0) correlation = (sab - sa * sb / n) / std::sqrt(va * vb);
    }
    correlations.push_back(correlation);
    overlaps.push_back(n * options.step_s);
  }
  int best = -1;
  for (int k = 0; k < static_cast<int>(correlations.size()); ++k) {
    if (std::isfinite(correlations[k]) && (best < 0 || correlations[k] > correlations[best])) {
      best = k;
    }
  }
  if (best < 0) {
    result.message =
        "the streams do not overlap in time within the searched offsets, or one of "
        "them does not rotate";
    return result;
  }
  result.found = true;
  result.correlation = correlations[best];
  result.overlap_s = overlaps[best];
  result.offset_s = options.center_s + (best - steps) * options.step_s;
  const int last = static_cast<int>(correlations.size()) - 1;
  result.at_edge = best == 0 || best == last;
  if (!result.at_edge && std::isfinite(correlations[best - 1]) &&
      std::isfinite(correlations[best + 1])) {
    const double a = correlations[best - 1], b = correlations[best], c = correlations[best + 1];
    const double curvature = a - 2.0 * b + c;
    if (curvature < 0.0) result.offset_s += 0.5 * (a - c) / curvature * options.step_s;
  }
  return result;
}

std::vector<size_t> SelectSpreadPoses(const std::vector<Eigen::Isometry3d>& poses, size_t count) {
  std::vector<size_t> chosen;
  if (poses.empty() || count == 0) return chosen;
  std::vector<double> nearest(poses.size(), std::numeric_limits<double>::infinity());
  size_t next = 0;
  while (chosen.size() < std::min(count, poses.size())) {
    const size_t added = next;
    chosen.push_back(added);
    double farthest = -1.0;
    for (size_t i = 0; i < poses.size(); ++i) {
      const double d = Angle(poses[i].linear(), poses[added].linear()) +
                       (poses[i].translation() - poses[added].translation()).norm() / 0.1;
      nearest[i] = std::min(nearest[i], d);
      if (nearest[i] > farthest) {
        farthest = nearest[i];
        next = i;
      }
    }
    if (farthest <= 0.0) break;  // every pose is one already chosen
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace eyeloop::calib
