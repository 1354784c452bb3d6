#include "calib/pose_history.h"

#include "calib/time_offset.h"
#include "core/internal_error.h"

#include <algorithm>

namespace eyeloop::calib {
Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                                  double s) {
  return calib::MoveByBodyTwist(a, calib::BodyTwistBetween(a, b, 1.0), s);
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
  EYELOOP_DEMAND(after != samples_.begin() && after != samples_.end());
  const Sample& before = *(after - 1);
  const double s =
      static_cast<double>(utime - before.utime) / static_cast<double>(after->utime - before.utime);
  return InterpolatePose(before.fMe, after->fMe, s);
}

}  // namespace eyeloop::calib
