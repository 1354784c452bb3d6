// How far a hand-eye fit on a bundle-adjusted segment is from what the segment's own covariance
// predicts: the a posteriori variance factor of the motions' residuals of AX = XB.
//
// Why: eMc's covariance is propagated from the bundle adjustment's camera covariance
// (autocalibration.h). That covariance describes the keypoint noise the adjustment assumed; it
// knows neither keypoint errors that are not independent (SIFT on rendered or real images), nor
// a reconstruction that is wrong in part (a repetitive pattern matched one period off, a pose
// placed on too few points). Both show in the hand-eye residuals: the robot measures every
// motion B, and AX = XB must hold within the camera motion's predicted uncertainty. The factor
// is the robust mean of the normalized squared residuals over 6 degrees of freedom; the
// covariance, times it when above 1, is what the data support (a least-squares fit's a
// posteriori variance, made robust with the median).
//
// Over every pair (i, j) of the segment's cameras, not only consecutive ones: the errors of a
// chained reconstruction accumulate along it, and the distant pairs are where a covariance that
// misses them shows. Per pair: A = c_iMw * inv(c_jMw) with the
// translation times lambda (metres), B = inv(fMe_i) * fMe_j, X = inv(eMc) = cMe; the residual
// is Log(A X inv(B) inv(X)) = (translation m, rotation rad), camera frame i, zero for a perfect
// fit. With the adjustment's left perturbations cMw <- Exp(delta) cMw, to first order it moves
// by D delta_i - Ad(A) D delta_j, D = diag(lambda I3, I3), whose covariance comes from the 12x12
// blocks of the two cameras; a floor (the robot's repeatability) is added to it.
#pragma once

#include "autocalib/sequence_reconstruction.h"

#include <Eigen/Geometry>

#include <optional>
#include <vector>

namespace eyeloop::autocalib {

struct PosteriorVarianceOptions {
  /// Added to every residual's standard deviation, squared (m, rad): what a robot's pose and
  /// repeatability leave in B.
  double floor_translation_m = 1e-4;
  double floor_rotation_rad = 1e-4;
};

struct PosteriorVariance {
  /// Median of the normalized squared residuals over 5.35 (the median of a chi-square with 6
  /// degrees of freedom): about 1 when the covariance is right.
  double factor = 1.0;
  int motions = 0;  ///< residuals (camera pairs) it is taken over
};

/// The factor over the pairs of cameras of `cameras` (one segment's covariance blocks) whose
/// images are both in `inliers`, for the robot poses `fMe` (per image), the segment's poses
/// `cMw` (per image) and the fit (eMc, lambda). Nothing when fewer than 2 motions qualify.
std::optional<PosteriorVariance> HandEyePosteriorVariance(
    const std::vector<Eigen::Isometry3d>& fMe,
    const std::vector<std::optional<Eigen::Isometry3d>>& cMw,
    const SceneReconstruction::CameraCovariance& cameras, const std::vector<int>& inliers,
    const Eigen::Isometry3d& eMc, double lambda, const PosteriorVarianceOptions& options = {});

}  // namespace eyeloop::autocalib
