// The verdict of a target-free calibration per component (eMc's rotation, its translation, the
// scale lambda), from the covariance, with the true reason for each one not determined.
//
// Andreff et al. (RR-3507, 4.3-4.4) solve for eMc and the scale and say which motions determine
// what (Table 3.1); they give no uncertainty. A reconstruction from images can be wrong while
// the linear systems look well conditioned, so a component counts as determined here only when
// its one-sigma bound is within DeterminationOptions. The reason for one that is not is what is
// weak in the robot's motions, measured on them: few motions, small rotations, one dominant
// rotation axis, a robot that only rotates, a broken chain; or, when the motions are fine, the
// camera motions from the images.
//
// Units: radians, metres; lambda's sigma relative to lambda.
#pragma once

#include "calib/handeye_estimate.h"
#include "calib/station.h"
#include "core/units.h"

#include <limits>
#include <string>
#include <vector>

namespace eyeloop::autocalib {

/// When a component counts as determined: its one-sigma bound (the largest of its covariance
/// block's, or lambda's relative sigma) within these.
struct DeterminationOptions {
  double max_rotation_sigma_rad = 0.5 * kDegree;
  double max_translation_sigma_m = 0.005;
  double max_scale_relative_sigma = 0.01;
};

/// One component of the answer (eMc's rotation, eMc's translation, the scale lambda).
struct ComponentVerdict {
  bool determined = false;
  /// One-sigma bound: rad (rotation), m (translation), relative (lambda's sigma / lambda);
  /// infinity when there is none.
  double sigma = std::numeric_limits<double>::infinity();
  /// Why it is not determined, in words; empty when it is.
  std::string reason;
};

struct ComponentVerdicts {
  ComponentVerdict rotation;
  ComponentVerdict translation;
  ComponentVerdict scale;
};

/// What the robot's motions B offer (their own measurement, whatever the images gave).
struct RobotMotionSummary {
  int motions = 0;
  double largest_angle_rad = 0.0;
  double median_angle_rad = 0.0;
  /// How much the motions turn about a second axis: sqrt(e2 / e1) of the eigenvalues e1 >= e2 of
  /// sum w_B w_B^T (w_B = axis * angle); 0 for one axis, 1 for two equally.
  double axis_spread = 0.0;
  double largest_translation_m = 0.0;  ///< largest |t_B|
};

RobotMotionSummary SummarizeRobotMotions(const std::vector<calib::Motion>& motions);

/// What is weak in the motions for determining the rotation (`for_translation` false) or the
/// translation and the scale (true), in words, "; "-separated; `segments` is the number of
/// segments the reconstruction broke into. A generic reason when nothing in the robot's motions
/// is weak: then the camera motions from the images are.
std::string WeakestPoints(const RobotMotionSummary& summary, int segments, bool for_translation);

/// The verdicts for `estimate` (its covariance, its observability; a covariance block that is
/// zero or not finite is no bound) and lambda's relative sigma
/// `scale_relative_sigma` (infinity when unknown); the estimate is made to agree: a rotation not
/// determined makes it kUnobservable, a translation not determined kRotationOnly (translation
/// zeroed), lambda not determined leaves no `scale`; `message` gives the first reason.
ComponentVerdicts DecideComponents(const DeterminationOptions& options,
                                   const RobotMotionSummary& summary, int segments,
                                   double scale_relative_sigma, calib::HandEyeEstimate* estimate);

}  // namespace eyeloop::autocalib
