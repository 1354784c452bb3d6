#include "servo/pose_history.h"

#include "calib/rotation.h"

#include <algorithm>
#include <cassert>

namespace eyeloop::servo {
namespace {

// V(w) of SE(3)'s exponential: t = V(w) v for the twist (v, w) of unit time.
Eigen::Matrix3d LeftJacobian(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  const Eigen::Matrix3d W = calib::Skew(w);
  if (angle < 1e-8) return Eigen::Matrix3d::Identity() + 0.5 * W;
  const double a = (1.0 - std::cos(angle)) / (angle * angle);
  const double b = (angle - std::sin(angle)) / (angle * angle * angle);
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

}  // namespace

Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                                  double s) {
  const Eigen::Isometry3d delta = a.inverse() * b;
  const Eigen::Vector3d w = calib::RotationLog(delta.linear());
  const Eigen::Vector3d v = LeftJacobian(w).inverse() * delta.translation();
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.linear() = calib::RotationExp(s * w);
  step.translation() = LeftJacobian(s * w) * (s * v);
  return a * step;
}

PoseHistory::PoseHistory(std::size_t capacity) : capacity_(std::max<std::size_t>(2, capacity)) {}

void PoseHistory::Add(std::int64_t utime, const Eigen::Isometry3d& fMe) {
  if (!samples_.empty()) {
    if (utime == samples_.back().utime) return;
    if (utime < samples_.back().utime) samples_.clear();
  }
  samples_.push_back({utime, fMe});
  if (samples_.size() > capacity_) samples_.pop_front();
}

std::optional<Eigen::Isometry3d> PoseHistory::At(std::int64_t utime,
                                                 std::int64_t max_extrapolation_us) const {
  if (samples_.size() < 2 || utime < samples_.front().utime) return std::nullopt;
  const Sample& newest = samples_.back();
  if (utime >= newest.utime) {
    if (utime - newest.utime > max_extrapolation_us) return std::nullopt;
    const Sample& before = samples_[samples_.size() - 2];
    const double s = static_cast<double>(utime - before.utime) /
                     static_cast<double>(newest.utime - before.utime);
    return InterpolatePose(before.fMe, newest.fMe, s);
  }
  // The first state after utime, and the one before it.
  const auto after =
      std::upper_bound(samples_.begin(), samples_.end(), utime,
                       [](std::int64_t time, const Sample& sample) { return time < sample.utime; });
  assert(after != samples_.begin() && after != samples_.end());
  const Sample& before = *(after - 1);
  const double s =
      static_cast<double>(utime - before.utime) / static_cast<double>(after->utime - before.utime);
  return InterpolatePose(before.fMe, after->fMe, s);
}

}  // namespace eyeloop::servo
