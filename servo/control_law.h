// The task-function control law of RR-3507 paper's introduction (section 1.2), as ViSP's vpServo
// computes it for an eye-in-hand camera (EYEINHAND_CAMERA) with the interaction matrix at the
// current features (CURRENT) and its pseudo-inverse (PSEUDO_INVERSE):
//
//     c_twist = -lambda L^+ e
//
// with e = s - s* the task error, L its interaction matrix (e_dot = L c_twist, see
// servo/interaction_matrix.h) and c_twist = (v, w) the camera's twist in frame c (m/s, rad/s).
// On top: ViSP's adaptive gain, ViSP's smooth start, and a saturation that keeps the direction.
// EndEffectorTwist then maps the camera twist to the flange with the hand-eye estimate eMc.
#pragma once

#include "servo/twist_transform.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace eyeloop::servo {

/// The gain lambda (1/s), constant or ViSP's vpAdaptiveGain:
///
///     lambda(x) = (lambda_zero - lambda_infinity) exp(-slope_at_zero x / (lambda_zero -
///                 lambda_infinity)) + lambda_infinity
///
/// so that lambda(0) = lambda_zero, lambda(x -> infinity) = lambda_infinity and the slope at 0 is
/// -slope_at_zero. Like vpServo, TaskFunctionLaw evaluates it at x = ||L^+ e||_inf: the largest
/// component of the undamped camera twist direction (m or rad), not of the error e itself, so the
/// same tuning serves pixel and pose features.
struct GainOptions {
  double lambda = 1.0;  ///< the constant gain, 1/s (> 0), used when adaptive is false
  bool adaptive = false;
  double lambda_zero = 4.0;      ///< lambda(0), 1/s (>= lambda_infinity)
  double lambda_infinity = 0.4;  ///< lambda at large x, 1/s (> 0)
  double slope_at_zero = 30.0;   ///< -d lambda / dx at x = 0 (>= 0); ViSP's lambda'_0
};

/// @throws InputError when a value the options use is not finite or out of its range above.
void ValidateGainOptions(const GainOptions& options);

/// lambda(x) for x >= 0 (the constant lambda when not adaptive), 1/s. Equals
/// vpAdaptiveGain(lambda_zero, lambda_infinity, slope_at_zero).value(x); when lambda_zero ==
/// lambda_infinity it is that constant, as in ViSP.
/// @throws InputError on invalid options or x < 0 or not finite.
double Gain(const GainOptions& options, double x);

struct ControlLawOptions {
  GainOptions gain;
  /// Saturation: the whole twist is scaled by one factor so that |v| <= this (m/s, > 0; infinity
  /// disables) and |w| <= max_angular_velocity_rad_s (rad/s, > 0; infinity disables).
  double max_linear_velocity_m_s = 0.25;
  double max_angular_velocity_rad_s = 0.75;
  /// Time constant tau of the smooth start (s, >= 0; 0 disables), see TaskFunctionLaw::Compute.
  double smooth_start_s = 0.0;
  /// Singular values of L below this fraction of the largest are treated as zero in L^+ and in
  /// the rank (ViSP's vpServo uses 1e-6 too). In (0, 1).
  double singular_value_threshold = 1e-6;
};

/// Saturates `twist` = (v, w) by the single factor k = min(1, max_linear / |v|, max_angular / |w|)
/// (m/s, rad/s), which keeps its direction.
/// @throws InputError unless both limits are > 0 (infinity allowed) and the twist is finite.
Vector6d SaturateTwist(const Vector6d& twist, double max_linear_velocity_m_s,
                       double max_angular_velocity_rad_s);

/// c_twist = -lambda L^+ e, with smooth start and saturation. Holds the smooth start's memory, so
/// one instance serves one goal at a time; Reset() starts a new one.
class TaskFunctionLaw {
 public:
  struct Output {
    Vector6d camera_twist = Vector6d::Zero();  ///< (v, w) in frame c, m/s and rad/s
    double gain = 0.0;                         ///< lambda used, 1/s
    int task_rank = 0;                         ///< numerical rank of L (< 6: L^+ e is min-norm)
    bool saturated = false;                    ///< the twist was scaled down by the limits
  };

  /// @throws InputError when the options are invalid (see the option fields).
  explicit TaskFunctionLaw(const ControlLawOptions& options);

  const ControlLawOptions& options() const { return options_; }

  /// Forgets the smooth start's initial term: the next Compute is time 0 of a new goal.
  void Reset() { has_start_ = false; }

  /// The camera twist for the task error `error` (m features) and its interaction matrix
  /// `interaction` (m x 6, for the camera twist in frame c), `time_since_start_s` seconds after
  /// the goal was set (use the same clock for every call; it only matters with a smooth start).
  ///
  /// With d = L^+ e (SVD, singular values below singular_value_threshold times the largest
  /// dropped) and lambda = Gain(gain, ||d||_inf):
  /// - without smooth start: c_twist = -lambda d;
  /// - with smooth start, tau = smooth_start_s: c_twist = -lambda d + lambda exp(-(t - t0) / tau)
  ///   d0, where d0 and t0 are d and the time of the first Compute after construction or Reset.
  ///   The twist starts at exactly zero and blends into the plain law with time constant tau.
  ///   This is vpServo::computeControlLaw(t) with mu = 1 / tau when the first call is at t0 = 0
  ///   (ViSP refreshes d0 whenever t == 0; here only Reset does);
  /// then saturation (SaturateTwist) with the velocity limits.
  ///
  /// @throws NumericalError when the error or L has a value that is not finite (a degenerate
  ///         measurement: the servo loop commands zero velocity and counts it).
  /// @throws InputError when the time is not finite, negative, or before the first call since
  ///         Reset.
  /// @throws InternalError when L is not m x 6 with m = error.size() >= 1 (a bug of the caller's).
  Output Compute(const Eigen::VectorXd& error, const Eigen::MatrixXd& interaction,
                 double time_since_start_s);

 private:
  ControlLawOptions options_;
  bool has_start_ = false;
  double start_time_s_ = 0.0;
  Vector6d start_direction_ = Vector6d::Zero();
};

/// The end-effector twist (v, w in frame e) that moves the camera with `camera_twist` (v, w in
/// frame c), given the hand-eye pose eMc (camera frame c in the end-effector frame e):
/// TwistTransform(eMc) * camera_twist. With an estimate of eMc this is where its error enters.
Vector6d EndEffectorTwist(const Vector6d& camera_twist, const Eigen::Isometry3d& eMc);

}  // namespace eyeloop::servo
