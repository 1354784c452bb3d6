// Sparse bundle adjustment of calibrated cameras and scene points (Levenberg-Marquardt, Schur
// complement on the point blocks).
//
// Frames and units: w is the world frame of the reconstruction, c_k the frame of camera k.
// cMw[k] is the pose of w in c_k (ViSP aMb convention: c_p = cMw * w_p); w_p[j] is point j in w.
// Lengths are in the reconstruction's unit (metres only when its scale is known). Observations
// are undistorted normalized image coordinates (x, y) = (X / Z, Y / Z) of (X, Y, Z) = cMw * w_p.
//
// Residual of an observation of point j in camera k, in pixels:
//   r = focal_px * (pi(cMw_k * w_p_j) - (x, y)),   pi(X, Y, Z) = (X / Z, Y / Z),
// so that thresholds read in pixels (focal_px is a nominal focal length, e.g. the camera's fx).
// Cost: sum over observations of the Huber loss of |r| (quadratic up to huber_threshold_px,
// linear beyond), minimised by Levenberg-Marquardt with iteratively reweighted Gauss-Newton
// steps (weight min(1, threshold / |r|)).
//
// Pose perturbation (left, in the camera frame): cMw <- Exp(delta) * cMw, with the twist
// delta = (v, w), linear part first (ViSP order), v in length units and w in rad, both
// expressed in c. Exp is the SE(3) exponential. Camera covariances use the same delta.
//
// Gauge (a reconstruction from images alone is defined up to a similarity):
//  - camera 0 and every camera in BundleAdjustmentOptions::fixed_cameras keep their poses
//    exactly (they are not optimised);
//  - when camera 0 is the only fixed camera, the scale is held by keeping the distance between
//    the centres of camera 0 and of camera `scale_camera` at its initial value: to first order
//    by optimising camera scale_camera's translation only orthogonally to that baseline (its
//    block has 5 degrees of freedom), and exactly by rescaling the whole reconstruction about
//    camera 0's centre after each accepted step (a similarity: reprojection errors unchanged);
//  - when other cameras are fixed as well, they fix the scale and scale_camera is ignored.
//
// Observations that do not enter the cost (BundleAdjustmentResult::excluded_observations):
// those whose point is not in front of the camera at the start, those of points left with
// fewer than two distinct observing cameras (such points are not refined), and those removed by
// BundleAdjustRejectingOutliers. Outlier removal is otherwise left to the caller, who has
// every observation's final residual.
#pragma once

#include "core/progress.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace eyeloop::autocalib {

/// One image measurement: point `point` seen by camera `camera` at undistorted normalized
/// coordinates `xy` (see the file comment).
struct BundleObservation {
  int camera = 0;
  int point = 0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
};

/// The initial reconstruction to refine.
struct BundleAdjustmentProblem {
  std::vector<Eigen::Isometry3d> cMw;  ///< pose of w in camera k, k = 0..K-1 (K >= 2)
  std::vector<Eigen::Vector3d> w_p;    ///< point j in w
  std::vector<BundleObservation> observations;
};

struct BundleAdjustmentOptions {
  double focal_px = 600.0;  ///< residuals are focal_px * normalized error (px)
  /// Huber threshold on |r| (px); +infinity gives plain least squares.
  double huber_threshold_px = 1.5;
  /// The camera whose centre keeps its initial distance to camera 0's centre (scale gauge);
  /// used only when camera 0 is the only fixed camera. Must differ from 0 and have a centre
  /// distinct from camera 0's.
  int scale_camera = 1;
  /// Cameras held fixed in addition to camera 0 (camera 0 is always fixed).
  std::vector<int> fixed_cameras;
  /// Levenberg-Marquardt iterations: each solve of the damped system counts as one, whether
  /// its step is accepted or not.
  int max_iterations = 100;
  /// Converged when an accepted step lowers the cost by less than this fraction of it.
  double function_tolerance = 1e-12;
  /// Converged when the step is shorter than this, relative to the parameters' size.
  double parameter_tolerance = 1e-12;
  /// Compute BundleAdjustmentResult::camera_covariance at the solution.
  bool compute_covariance = false;
  /// Called per iteration ("bundle adjustment", iterations so far, max_iterations); may be empty.
  ProgressCallback progress;
};

struct BundleAdjustmentResult {
  /// False when the problem does not determine the unknowns (e.g. a free camera sees fewer
  /// than 3 points): cMw and w_p are then the initial values. See `message`.
  bool usable = false;
  /// True when a convergence test was met; a usable result may have stopped at
  /// max_iterations (converged false), lower in cost than the start but not at the minimum.
  bool converged = false;
  std::string message;  ///< why it stopped, and what was excluded
  int iterations = 0;
  std::vector<Eigen::Isometry3d> cMw;  ///< refined camera poses (fixed ones unchanged)
  /// Refined points; points not refined move only with the scale gauge's rescaling.
  std::vector<Eigen::Vector3d> w_p;
  /// RMS reprojection error (px), per image coordinate, over the observations that enter the
  /// cost: sqrt(sum |r|^2 / (2 n)). Outliers count fully here (the Huber loss does not).
  double initial_rms_px = 0.0;
  double final_rms_px = 0.0;
  /// |r| (px) of every observation of the problem at the solution, in the problem's order,
  /// excluded ones included; +infinity where the point is not in front of the camera.
  std::vector<double> residuals_px;
  /// Indices into the problem's observations that did not enter the cost (file comment).
  std::vector<int> excluded_observations;
  int refined_points = 0;  ///< points that were optimised
  /// Robust estimate of the image noise, px per coordinate, from the median squared residual
  /// at the solution with the degrees of freedom of the fit removed.
  double noise_sigma_px = 0.0;
  /// When requested and usable: the 6K x 6K covariance of the camera pose perturbations delta
  /// (file comment), camera k's block at rows and columns 6k..6k+5, cross-covariances between
  /// cameras included (motions between cameras need them). It is noise_sigma_px^2 times the
  /// inverse of the Gauss-Newton information at the solution (with the final Huber weights),
  /// in the gauge above: fixed cameras' blocks are zero, the scale camera's is rank 5.
  Eigen::MatrixXd camera_covariance;

  bool IsSolutionUsable() const { return usable; }
  bool HasCovariance() const { return camera_covariance.size() > 0; }
  /// The 6x6 covariance block of cameras (k, l) of camera_covariance; requires HasCovariance().
  Eigen::Matrix<double, 6, 6> CameraCovariance(int k, int l) const;
  Eigen::Matrix<double, 6, 6> CameraCovariance(int k) const { return CameraCovariance(k, k); }
};

/// Refines the cameras and points of `problem` (file comment).
/// @throws eyeloop::InputError naming the offending entry when there are fewer than 2 cameras,
/// an index is out of range, a value is not finite, a rotation is not a rotation, an option is
/// out of range, or the scale gauge's cameras 0 and scale_camera share a centre.
BundleAdjustmentResult BundleAdjust(const BundleAdjustmentProblem& problem,
                                    const BundleAdjustmentOptions& options = {});

/// BundleAdjust, then, up to `max_rounds` times, removes the observations whose residual
/// exceeds max_residual_px and adjusts again from the refined values. The result covers all of
/// the problem's observations: removed ones are in excluded_observations (with their final
/// residuals in residuals_px); initial_rms_px is the first adjustment's (every observation),
/// final_rms_px is over the observations kept, iterations is the total of all rounds.
/// @throws eyeloop::InputError as BundleAdjust, or when max_residual_px is not positive.
BundleAdjustmentResult BundleAdjustRejectingOutliers(const BundleAdjustmentProblem& problem,
                                                     double max_residual_px,
                                                     const BundleAdjustmentOptions& options = {},
                                                     int max_rounds = 3);

/// The SE(3) exponential of the twist (v, w) (linear first; v in length units, w in rad) as an
/// isometry, so that the adjustment's update is PerturbPose(delta) * cMw.
Eigen::Isometry3d PerturbPose(const Eigen::Matrix<double, 6, 1>& delta);

/// The residual r = focal_px * (pi(cMw * w_p) - xy) (px) of one observation, and optionally its
/// Jacobians with respect to the pose perturbation delta (cMw <- Exp(delta) * cMw, 2x6) and to
/// w_p (2x3). The point must be in front of the camera (cMw * w_p has z > 0).
Eigen::Vector2d ReprojectionResidual(const Eigen::Isometry3d& cMw, const Eigen::Vector3d& w_p,
                                     const Eigen::Vector2d& xy, double focal_px,
                                     Eigen::Matrix<double, 2, 6>* d_pose = nullptr,
                                     Eigen::Matrix<double, 2, 3>* d_point = nullptr);

}  // namespace eyeloop::autocalib
