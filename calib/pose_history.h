// The robot's recent end-effector poses, and its pose at any instant among them: robot states
// arrive faster than images and not at the same instants, so the pose at an image's time is
// interpolated between the two states around it along the SE(3) geodesic (the screw motion
// between them).
#pragma once

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

namespace eyeloop::calib {

/// a * exp(s * log(inv(a) * b)): the pose a fraction s of the way along the screw motion from
/// pose a to pose b (s = 0 gives a, s = 1 gives b; s outside [0, 1] extrapolates the same
/// screw). Frames: a and b are poses fMe of one frame e in a fixed frame f.
Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s);

class PoseHistory {
 public:
  /// Keeps the last `capacity` poses (400: 2 s of 200 Hz robot states).
  explicit PoseHistory(std::size_t capacity = 400);

  /// Adds the pose fMe measured at `utime` (us). A utime not after the newest one means the robot
  /// restarted (its clock went back) or a duplicate: a utime equal to the newest is ignored, an
  /// earlier one clears the history first.
  void Add(std::int64_t utime, const Eigen::Isometry3d& fMe);

  /// The pose at `utime`: interpolated between the states around it; after the newest state by
  /// at most `max_extrapolation_us`, extrapolated along the last two states' screw motion.
  /// Empty when utime is before the oldest state, further after the newest, or fewer than two
  /// states are known.
  std::optional<Eigen::Isometry3d> At(std::int64_t utime,
                                      std::int64_t max_extrapolation_us = 10'000) const;

  std::size_t size() const { return samples_.size(); }
  void Clear() { samples_.clear(); }

 private:
  struct Sample {
    std::int64_t utime;
    Eigen::Isometry3d fMe;
  };
  std::size_t capacity_;
  std::deque<Sample> samples_;
};

}  // namespace eyeloop::calib
