// The robust "mean" of several estimates of one rigid transform, after RR-3507's section 3.3
// "Transformation moyenne" (Andreff, Espiau, Horaud, RR-3507): drawing subsets of the stations
// gives n estimates of the hand-eye transform, and their mean is the answer.
//
// Frames: every input is an estimate of the same transform aMb (the pose of frame b in frame a,
// e.g. eMc); the result is again an aMb. The linear part of each input must be a rotation.
// Units: radians and metres; outputs are in the inputs' units.
//
// Method (RR-3507 3.3): the rotation is reduced to scalar components, either roll-pitch-yaw angles
// (3.3.1) or an axis and an angle (3.3.2); each component, and each translation coordinate, gets a
// location estimate (arithmetic mean, median, or Huber's M-estimator, RR-3507 3.3.3); the rotation
// is rebuilt from the estimated components. Angles are circular: CircularLocation applies the
// RR-3507's wrap-around rule before estimating.
#pragma once

#include "core/input_error.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace eyeloop::calib {

/// How a rotation is reduced to scalars before averaging.
enum class RotationParameterization {
  /// RR-3507 3.3.1: aRb = Rz(yaw) * Ry(pitch) * Rx(roll) (ViSP's vpRzyxVector order), each angle
  /// averaged on its own. Near the singularity pitch = +-pi/2 see MeanTransform.
  kRollPitchYaw,
  /// RR-3507 3.3.2: aRb = AngleAxis(angle, axis); the angle is averaged on the circle, the axis
  /// coefficient by coefficient, then normalised. When the rotation angle is comparable to the
  /// noise the axis is poorly defined and this is biased (0.01 rad noise, angles of 0.005 to
  /// 0.03 rad: errors of 0.003 to 0.006 rad where roll-pitch-yaw errs by 0.0012); prefer
  /// kRollPitchYaw for rotations near the identity.
  kAxisAngle,
};

/// The location estimator applied to every scalar component (RR-3507 3.3.3).
enum class LocationEstimator {
  kMean,    ///< arithmetic mean
  kMedian,  ///< median (the mean of the two middle samples when their number is even)
  /// Huber's M-estimator by RR-3507's residual method: Newton-Raphson on
  /// sum psi((x_i - T) / S0) = 0 (RR-3507 eq. 3.16).
  kHuberResidual,
  /// Huber's M-estimator by RR-3507's weight method: iteratively reweighted mean (eq. 3.17).
  kHuberWeight,
};

/// Settings of MeanTransform, EstimateLocation and CircularLocation.
struct RobustMeanOptions {
  RotationParameterization rotation = RotationParameterization::kAxisAngle;
  LocationEstimator estimator = LocationEstimator::kHuberWeight;
  /// Huber's psi(r) = r for |r| <= k, k sgn(r) otherwise; 1.345 gives 95% efficiency at the
  /// normal law [Hub81]. Must be > 0.
  double huber_k = 1.345;
  /// S = mad_to_sigma * MAD estimates the standard deviation of normal samples. Must be > 0.
  double mad_to_sigma = 1.483;
  /// Iteration limit of the Huber estimators. Must be >= 1.
  int max_iterations = 50;
  /// The Huber iterations stop when a step moves the location by at most this much (absolute,
  /// in the samples' unit: radians or metres). Must be >= 0.
  double tolerance = 1e-12;
};

/// A location estimate of scalar samples.
struct LocationEstimate {
  double location = 0.0;  ///< T, in the samples' unit
  /// S = mad_to_sigma * median(|x_i - T|), the robust scale around the returned location
  /// (whatever the estimator); 0 when more than half of the samples equal T.
  double scale = 0.0;
  int iterations = 0;  ///< Huber iterations taken (0 for the mean and the median)
  /// False when a Huber iteration stopped at max_iterations before meeting the tolerance, or
  /// could not step; `location` is then the last iterate. Always true for the mean and median.
  bool converged = true;
};

/// The location of scalar samples by `options.estimator` (`options.rotation` is unused).
/// The Huber estimators start from T0 = median, fix the scale S0 = mad_to_sigma * MAD around
/// T0 (RR-3507 3.3.3 following [HRRS86]: scale estimated once, apart from the location), and
/// return the median when S0 = 0 (more than half of the samples equal).
/// @throws InputError if `samples` is empty, a sample is not finite, or an option is invalid.
LocationEstimate EstimateLocation(const std::vector<double>& samples,
                                  const RobustMeanOptions& options);

/// The location of angles (radians, any real values) on the circle, by RR-3507's rule (3.3.1):
/// the angles are expressed both in [0, 2pi) and in (-pi, pi]; the expression whose variance
/// is smaller is kept (the (-pi, pi] one only when strictly smaller), and `options.estimator`
/// is applied to it, so a cluster split by one interval's end is estimated whole in the other.
/// @return the estimate with `location` brought back to (-pi, pi]; `scale` is in radians.
/// @throws InputError as EstimateLocation.
LocationEstimate CircularLocation(const std::vector<double>& angles,
                                  const RobustMeanOptions& options);

/// The mean transform and whether its estimates converged.
struct MeanTransformResult {
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();  ///< the mean, in the inputs' frames
  /// False when some component's Huber iteration did not converge (see LocationEstimate).
  bool converged = true;
};

/// The robust mean of `aMb_estimates`, all estimates of one transform aMb (RR-3507 3.3).
///
/// Translation: each coordinate atb.x, .y, .z (metres) by EstimateLocation.
///
/// Roll-pitch-yaw: roll and yaw by CircularLocation; pitch, which the extraction keeps in
/// [-pi/2, pi/2] and so never wraps, by EstimateLocation. At pitch = +-pi/2 only roll - yaw or
/// roll + yaw is defined, so near it the separate angles are noise. Hence when the median of
/// |pitch_i| exceeds pi/4, the estimates are first turned to aRb_i * Ry(-pi/2), which takes a
/// pitch of magnitude p to one of magnitude at most pi/2 - p, averaged there, and turned back by
/// Ry(pi/2): the same angle averaging, in a body frame where the estimates are far from the
/// singularity.
///
/// Axis-angle: Eigen gives each estimate's angle in [0, pi]. The axis coefficient c of largest
/// mean magnitude is made non-negative in every estimate, the sign change being carried to the
/// angle: (theta, n) -> (2pi - theta, -n), the same rotation. The angles, now in [0, 2pi), are
/// averaged by CircularLocation, the axis coefficients by EstimateLocation, and the axis is
/// normalised. (RR-3507 does this only near theta = pi and chooses by variance whether to carry
/// the sign to the angle; see robust_mean.cc for why the sign is always carried here.)
///
/// @throws InputError if `aMb_estimates` is empty, an element is not finite, an option is
///         invalid, or (axis-angle) the averaged axis is zero, i.e. the axes are spread over
///         the whole sphere and no estimate of one rotation is left.
MeanTransformResult MeanTransform(const std::vector<Eigen::Isometry3d>& aMb_estimates,
                                  const RobustMeanOptions& options);

/// Parses a command-line rotation parameterization: "rpy" or "axis-angle".
/// @throws InputError naming the bad value and the valid choices.
RotationParameterization ParseRotationParameterization(const std::string& name);

/// Parses a command-line location estimator: "mean", "median", "huber-newton" (kHuberResidual)
/// or "huber-irls" (kHuberWeight).
/// @throws InputError naming the bad value and the valid choices.
LocationEstimator ParseLocationEstimator(const std::string& name);

}  // namespace eyeloop::calib
