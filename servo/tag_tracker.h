// The tag pose chosen consistently over time: a planar tag's two poses (the mirror ambiguity of
// vision::TargetObservation::alternative_cMo) fit its corners almost equally well when it is
// small or seen nearly frontally, so choosing the better fit in every image can flip the pose
// between images and kick the servo. The tracker keeps the one that continues the previous pose.
#pragma once

#include "vision/target_observation.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <optional>

namespace eyeloop::servo {

struct TagTrackerOptions {
  /// The alternative pose is taken only while its RMS reprojection error is below
  /// ambiguity_ratio x the better pose's RMS + ambiguity_margin_px: beyond that the images
  /// decide and the better fit is kept whatever the history.
  double ambiguity_ratio = 3.0;
  double ambiguity_margin_px = 0.3;
  /// Two candidates closer than this (rad) are one pose measured twice, not a flip: the better
  /// fit is kept (continuity would lock onto whichever was taken first).
  double min_flip_rad = 2.0 * M_PI / 180.0;
  /// After this long without a detection the history is forgotten (seconds).
  double memory_s = 0.5;
};

/// The pose the tracker chose for one image.
struct TrackedTag {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();  ///< tag pose in camera frame c, m
  double reprojection_rms_px = 0.0;
  bool took_alternative = false;  ///< the continuing pose was the estimator's second choice
};

class TagTracker {
 public:
  explicit TagTracker(const TagTrackerOptions& options = {});

  /// Chooses the pose for `observation` (which must be detected), taken at `utime` (us).
  /// Without history (first image, or none for memory_s) the better fit is taken. Otherwise, of
  /// the two candidates, the one whose rotation is nearer the previous chosen pose, provided it
  /// is still a plausible fit (TagTrackerOptions).
  TrackedTag Choose(const vision::TargetObservation& observation, std::int64_t utime);

  /// Forgets the history (a new target, a restart).
  void Reset() { previous_.reset(); }

  /// How many times the alternative pose was taken since construction.
  long alternatives_taken() const { return alternatives_taken_; }

 private:
  TagTrackerOptions options_;
  struct Previous {
    Eigen::Isometry3d cMo;
    std::int64_t utime;
  };
  std::optional<Previous> previous_;
  long alternatives_taken_ = 0;
};

}  // namespace eyeloop::servo
