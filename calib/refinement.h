// Maximum-likelihood refinement of eye-in-hand calibration over eMc and the fixed target pose fMo.
//
// Model: every measured target pose cMo_i is the true one, inv(eMc) * inv(fMe_i) * fMo, with
// zero-mean Gaussian noise on (translation, rotation) in the camera frame:
//   r_t = predicted_cto / scale - t_meas                      (units of t_meas: m when metric)
//   r_R = log(predicted_cRo * R_meas^T)                       (rad, rotation vector)
// The covariance of (r_t, r_R) is estimated from the data themselves (alternating with the pose
// estimate), so no noise level is hand-set: six camera variances (depth noise is typically
// several times the lateral one), each shrunk towards its group's mean so that a few stations
// still give sane weights (the rotation ones pooled as far as the data cannot tell them
// apart); with enough stations, the robot's own pose noise too; with many, the full 6x6
// covariance.
//
// Robot noise: fMe_meas = fMe * exp(xi), xi = (translation, rotation) in the end-effector frame,
// isotropic. The camera then sees the target moved by exp(-Ad(cMe) xi), so station i's residual
// gets the extra covariance G_i Sigma_xi G_i^T with
//   G_i = [cRe / scale, [cte - cto_i]x cRe / scale; 0, cRe]           (RobotNoiseMap)
// where cto_i is the predicted target position: the end-effector's rotation noise turns the
// target about the flange, a lever arm of the viewing distance, which couples r_t with r_R
// differently at every station. Its translation noise adds sigma^2 I3 to r_t, which the camera's
// translation variances already hold, so only the rotation level is estimated
// (NoiseModel::kCameraAndRobot). Eye-to-hand stations in eye-in-hand form (ToEyeInHandForm)
// invert the robot pose, which moves its noise to the other side: there the model is a
// structured correlation that fits only as far as the data say (its level is estimated).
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
  kAuto,            ///< kDiagonal below 10 stations, kCameraAndRobot from 10, kFullCovariance
                    ///< from 100 on (its 21 unknowns need many residuals before they beat
                    ///< seven); docs/benchmarks/accuracy.md has the measurements behind the switches
  kTwoVariances,    ///< sigma_t^2 I3 and sigma_R^2 I3
  kDiagonal,        ///< six variances: depth noise differs from lateral noise
  kCameraAndRobot,  ///< kDiagonal plus the robot's rotation noise (header comment): seven
                    ///< unknowns, the per-station coupling of r_t and r_R included
  kFullCovariance,  ///< 21 unknowns: correlated translation and rotation noise too
};

/// Robot pose noise (header comment): standard deviations per axis, end-effector frame.
struct RobotNoise {
  double translation_m = 0.0;
  double rotation_rad = 0.0;
};

/// What stations no longer refined one by one still say about (eMc, fMo[, scale]): their
/// Gauss-Newton information, linearized at one point, as a fixed-lag smoother keeps the stations
/// it has marginalized out. Here every station's residual depends on the estimated parameters
/// alone (no per-station unknowns), so the Schur complement of a station is its own information.
/// Its cost, added to the refinement's, is c + 2 b^T d + d^T H d (the absorbed stations' squared
/// residuals to first order, so never negative) in the perturbation d from the point (the
/// refinement's: t = t0 + dt, R = exp([phi]x) R0, for eMc then fMo, then the scale).
struct RefinementPrior {
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();  ///< the linearization point
  Eigen::Isometry3d fMo = Eigen::Isometry3d::Identity();
  double scale = 1.0;
  Eigen::Matrix<double, 13, 13> information = Eigen::Matrix<double, 13, 13>::Zero();  ///< H
  Eigen::Matrix<double, 13, 1> gradient = Eigen::Matrix<double, 13, 1>::Zero();       ///< b
  double cost = 0.0;      ///< c: the cost at the point
  double stations = 0.0;  ///< stations absorbed, the forgotten ones in part

  bool empty() const { return !(stations > 0.0); }
};

/// Moves the prior's linearization point to (eMc, fMo, scale); its cost is unchanged to first
/// order in the rotations (exactly in the translations and the scale).
void Relinearize(const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& fMo, double scale,
                 RefinementPrior* prior);

/// Adds one station's information at the prior's point, times `weight` in (0, 1] (forgetting),
/// its residual covariance the camera part `camera_noise` plus the robot's (ResidualCovariance).
void Absorb(const Station& station, const Eigen::Matrix<double, 6, 6>& camera_noise,
            const RobotNoise& robot_noise, double weight, RefinementPrior* prior);

/// Forgetting: the information, the gradient, the cost and the station count times `factor` in
/// [0, 1].
void Forget(double factor, RefinementPrior* prior);

struct RefinementOptions {
  NoiseModel noise_model = NoiseModel::kAuto;
  /// When set, the residual covariance (translation in the units of the measured camera
  /// translations, rotation) is this, not estimated: the estimate that "knows the true noise",
  /// used by the accuracy benchmark.
  std::optional<Eigen::Matrix<double, 6, 6>> known_noise_covariance;
  /// With known_noise_covariance: the robot's noise, also known (the estimate that knows all the
  /// noise). Ignored otherwise.
  RobotNoise known_robot_noise;
  bool estimate_scale = false;  ///< one common scale on the camera translations (RR-3507 4.3)
  /// Stations marginalized earlier (RefinementPrior): their cost is added to the stations', and
  /// their information to the covariance. The noise is still estimated from the stations alone.
  std::optional<RefinementPrior> prior;
  /// Each station's time (s) from a reference time (the newest station's, say: then <= 0), one per
  /// station; empty: no time model. With times, the result tests a fixed mount against a drifting
  /// one (drift_statistic); with estimate_drift too, eMc drifts at a constant rate as well,
  /// eMc(tau) = (t + tau v, exp([tau w]x) R), and the result's eMc is the one at the reference
  /// time.
  std::vector<double> station_times_s;
  bool estimate_drift = false;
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
  /// The estimated (or given) camera part of the residual covariance, camera frame,
  /// (translation, rotation).
  Eigen::Matrix<double, 6, 6> noise_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// The robot's part (zero unless kCameraAndRobot found some, or it was given).
  RobotNoise robot_noise;
  /// With estimate_drift: the drift rate (v in m/s, w in rad/s, the perturbations of eMc above)
  /// and its covariance; zero otherwise.
  Eigen::Matrix<double, 6, 1> drift_rate = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> drift_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// With station times: how strongly the stations say the mount drifts, chi-square with 6
  /// degrees of freedom for a fixed mount. Without estimate_drift the score test of a zero rate;
  /// with it the Wald statistic of the estimated rate. 0 without times.
  double drift_statistic = 0.0;
  /// Per-station residuals (r_t, r_R) at the solution, and r^T S_i^-1 r under each station's
  /// residual covariance S_i (ResidualCovariance).
  std::vector<Eigen::Matrix<double, 6, 1>> residuals;
  std::vector<double> squared_mahalanobis;
};

/// Refines eMc and fMo from an initial eMc (e.g. the linear one). fMo is initialised as the
/// chordal mean of fMe_i * eMc * cMo_i. Needs at least 3 stations with rotations about two axes;
/// otherwise `converged` is false and `message` says why.
/// @throws InputError when a station or initial_eMc is not a finite rigid transform,
///         initial_scale is not a positive number, or the station times are not one finite
///         number per station (or are missing with estimate_drift).
RefinementResult RefineMaximumLikelihood(const std::vector<Station>& stations,
                                         const Eigen::Isometry3d& initial_eMc,
                                         double initial_scale = 1.0,
                                         const RefinementOptions& options = {});

/// eMc moved by a drift `rate` (v in m/s, w in rad/s) over `tau_s` seconds:
/// (t + tau v, exp([tau w]x) R), the drift model of RefinementOptions.
Eigen::Isometry3d DriftedHandEye(const Eigen::Isometry3d& eMc,
                                 const Eigen::Matrix<double, 6, 1>& rate, double tau_s);

/// The residual (r_t, r_R) of one station under (eMc, fMo, scale), as the refinement defines it
/// (header comment): camera frame, r_t in the units of the measured translations, r_R in rad.
Eigen::Matrix<double, 6, 1> PoseResidual(const Station& station, const Eigen::Isometry3d& eMc,
                                         const Eigen::Isometry3d& fMo, double scale = 1.0);

/// G_i of the header comment: how robot noise xi moves one station's residual, r = r_0 - G_i xi
/// to first order (the sign is lost in the covariance G_i S G_i^T).
Eigen::Matrix<double, 6, 6> RobotNoiseMap(const Station& station, const Eigen::Isometry3d& eMc,
                                          const Eigen::Isometry3d& fMo, double scale = 1.0);

/// A station's residual covariance: camera part plus G_i diag(sigma_t^2 I3, sigma_R^2 I3) G_i^T.
Eigen::Matrix<double, 6, 6> ResidualCovariance(const Station& station,
                                               const Eigen::Isometry3d& eMc,
                                               const Eigen::Isometry3d& fMo, double scale,
                                               const Eigen::Matrix<double, 6, 6>& camera_noise,
                                               const RobotNoise& robot_noise);

/// The chordal mean of rigid transforms: mean translation, and the rotation nearest to the mean
/// rotation matrix.
Eigen::Isometry3d ChordalMean(const std::vector<Eigen::Isometry3d>& poses);

}  // namespace eyeloop::calib
