// Each camera motion checked against the robot's before it is used (Andreff et al., RR-3507,
// 3.2.2). Whatever eMc, AX = XB makes R_A and R_B similar, so the camera turns by the robot's
// angle; and it moves along its rotation axis as far as the robot does along its own (the screw
// pitch: u_A . t_A = u_B . t_B, since u_A^T (I - R_A) = 0), once the camera's translation has
// its metric scale. A camera motion from images whose angle differs from the robot's by more than
// its own uncertainty allows is wrong (a two-view motion fitted to wrong matches, a repetitive
// pattern matched one period off, a pose chained through a misplaced image): it is left out, and
// said so.
//
// The uncertainty of a motion's angle: for a motion inside a bundle-adjusted segment, from the
// covariance of its two cameras (the angle moves by u . (w_i - w_j) under the adjustment's left
// perturbations, u the rotation axis); for a two-view motion, from its inliers: n points of
// normalized noise s = noise_px / focal_px fix a rotation to about s / sqrt(n) per radian of
// field of view, taken here 10 s / sqrt(n) for the fields of view of real lenses and the
// rotation-translation ambiguity of small baselines.
//
// Units: radians; frames as in calib/station.h.
#pragma once

#include "autocalib/sequence_reconstruction.h"
#include "calib/station.h"
#include "core/units.h"

#include <optional>
#include <string>

namespace eyeloop::autocalib {

struct MotionGateOptions {
  /// A motion is left out beyond this many of its sigmas...
  double sigmas = 4.0;
  /// ... plus this (rad): what the robot's own angle carries, and a margin for a sigma that is
  /// too small (keypoint errors that are not independent).
  double floor_rad = 0.1 * kDegree;
  /// The pitch test needs a rotation axis: motions turning less than this are not judged by it.
  double min_pitch_angle_rad = 5.0 * kDegree;
  /// ... and allows this much besides its sigmas (m): the robot's own translation error.
  double pitch_floor_m = 1e-3;
};

/// Why `motion` breaks the angle invariant (e.g. "the camera turns 12.31 deg, the robot
/// 4.02 deg: 8.29 deg apart, beyond 4 x 0.05 + 0.10 deg"), or nothing when it keeps it.
std::optional<std::string> RotationAngleMismatch(const calib::Motion& motion,
                                                 double angle_sigma_rad,
                                                 const MotionGateOptions& options = {});

/// Why `motion`, its camera translation times `scale` (metres per unit of A's translation),
/// breaks the pitch invariant, or nothing when it keeps it: |u_A . scale t_A - u_B . t_B| within
/// `sigmas` times the pitch's sigma, (angle_sigma_rad / angle) x the larger translation (the
/// axis's direction error over the lever of the translation), plus pitch_floor_m. Not judged
/// (nothing) below min_pitch_angle_rad, nor that close to a half turn (the axes' signs).
std::optional<std::string> ScrewPitchMismatch(const calib::Motion& motion, double scale,
                                              double angle_sigma_rad,
                                              const MotionGateOptions& options = {});

/// The sigma of the rotation angle of A = c_iMw * inv(c_jMw) from blocks `a` and `b` of one
/// segment's camera covariance (file comment); infinity when A hardly turns (no axis).
double ChainedAngleSigma(const SceneReconstruction::CameraCovariance& cameras, int a, int b,
                         const Eigen::Isometry3d& A);

/// The sigma of a two-view motion's angle from `inliers` points of `noise_px` at `focal_px`
/// (file comment).
double TwoViewAngleSigma(int inliers, double noise_px, double focal_px);

}  // namespace eyeloop::autocalib
