// Maximum-likelihood refinement of eye-in-hand calibration over eMc and the fixed target pose fMo.
//
// Model: every measured target pose cMo_i is the true one, inv(eMc) * inv(fMe_i) * fMo, with
// zero-mean Gaussian noise on (translation, rotation) in the camera frame:
//   r_t = t_pred / scale - t_meas                      (units of t_meas: m when metric)
//   r_R = log(R_pred * R_meas^T)                       (rad, rotation vector)
// The 6x6 covariance of (r_t, r_R) is estimated from the data themselves (alternating with the
// pose estimate), so no noise level is hand-set: six variances (depth noise is typically several
// times the lateral one), each shrunk towards its group's mean so that a few stations still give
// sane weights, and the full 6x6 covariance (correlated translation and rotation) once there are
// enough stations to estimate it. Robot noise maps into the same residuals.
#pragma once

#include "calib/station.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace eyeloop::calib {

/// How the residual covariance is estimated.
enum class NoiseModel {
  kAuto,            ///< kDiagonal below 100 stations, kFullCovariance from 100 on (21
                    ///< unknowns need many residuals before they beat six)
  kTwoVariances,    ///< sigma_t^2 I3 and sigma_R^2 I3
  kDiagonal,        ///< six variances: depth noise differs from lateral noise
  kFullCovariance,  ///< 21 unknowns: correlated translation and rotation noise too
};

struct RefinementOptions {
  NoiseModel noise_model = NoiseModel::kAuto;
  /// When set, the residual covariance (translation in the units of the measured camera
  /// translations, rotation) is this, not estimated: the estimate that "knows the true noise",
  /// used by the accuracy benchmark.
  std::optional<Eigen::Matrix<double, 6, 6>> known_noise_covariance;
  bool estimate_scale = false;  ///< one common scale on the camera translations (seed 4.3)
  int max_iterations = 30;
  int noise_estimation_rounds = 3;
};

struct RefinementResult {
  bool converged = false;
  std::string message;
  int iterations = 0;
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d fMo = Eigen::Isometry3d::Identity();
  double scale = 1.0;
  /// Covariance of eMc's (translation, rotation), both in the end-effector frame
  /// (t = t_est + dt, R = exp([dtheta]x) R_est).
  Eigen::Matrix<double, 6, 6> eMc_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// The estimated (or given) residual covariance, camera frame, (translation, rotation).
  Eigen::Matrix<double, 6, 6> noise_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// Per-station residuals (r_t, r_R) at the solution.
  std::vector<Eigen::Matrix<double, 6, 1>> residuals;
};

/// Refines eMc and fMo from an initial eMc (e.g. the linear one). fMo is initialised as the
/// chordal mean of fMe_i * eMc * cMo_i. Needs at least 3 stations with rotations about two axes;
/// otherwise `converged` is false and `message` says why.
RefinementResult RefineMaximumLikelihood(const std::vector<Station>& stations,
                                         const Eigen::Isometry3d& initial_eMc,
                                         double initial_scale = 1.0,
                                         const RefinementOptions& options = {});

/// The residual (r_t, r_R) of one station under (eMc, fMo, scale), as the refinement defines it
/// (header comment): camera frame, r_t in the units of the measured translations, r_R in rad.
Eigen::Matrix<double, 6, 1> PoseResidual(const Station& station, const Eigen::Isometry3d& eMc,
                                         const Eigen::Isometry3d& fMo, double scale = 1.0);

/// The chordal mean of rigid transforms: mean translation, and the rotation nearest to the mean
/// rotation matrix.
Eigen::Isometry3d ChordalMean(const std::vector<Eigen::Isometry3d>& poses);

}  // namespace eyeloop::calib
