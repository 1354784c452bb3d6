#include "calib/robust_mean.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>
#include <utility>

namespace eyeloop::calib {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

double WrapToZeroTwoPi(double angle) {
  const double wrapped = std::fmod(angle, kTwoPi) + (angle < 0.0 ? kTwoPi : 0.0);
  // fmod(-1e-17, 2pi) + 2pi rounds to 2pi, which belongs to 0.
  return wrapped < kTwoPi ? wrapped : 0.0;
}

double WrapToMinusPiPi(double angle) {
  const double wrapped = WrapToZeroTwoPi(angle);
  return wrapped > kPi ? wrapped - kTwoPi : wrapped;
}

double Median(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2 == 1) return *middle;
  return 0.5 * (*std::max_element(values.begin(), middle) + *middle);
}

double MedianAbsoluteDeviation(const std::vector<double>& samples, double center) {
  std::vector<double> deviations(samples.size());
  std::transform(samples.begin(), samples.end(), deviations.begin(),
                 [center](double sample) { return std::abs(sample - center); });
  return Median(std::move(deviations));
}

double Mean(const std::vector<double>& samples) {
  return std::accumulate(samples.begin(), samples.end(), 0.0) / static_cast<double>(samples.size());
}

double SumOfSquaredDeviations(const std::vector<double>& samples) {
  const double mean = Mean(samples);
  return std::accumulate(samples.begin(), samples.end(), 0.0,
                         [mean](double sum, double x) { return sum + (x - mean) * (x - mean); });
}

void ValidateOptions(const RobustMeanOptions& options) {
  std::ostringstream problem;
  if (!(options.huber_k > 0.0)) problem << "huber_k must be > 0, got " << options.huber_k;
  if (!(options.mad_to_sigma > 0.0)) {
    problem << "mad_to_sigma must be > 0, got " << options.mad_to_sigma;
  }
  if (options.max_iterations < 1) {
    problem << "max_iterations must be >= 1, got " << options.max_iterations;
  }
  if (!(options.tolerance >= 0.0)) problem << "tolerance must be >= 0, got " << options.tolerance;
  if (!problem.str().empty()) throw InputError("robust mean: " + problem.str());
}

void ValidateSamples(const std::vector<double>& samples) {
  if (samples.empty()) throw InputError("robust mean: no samples to estimate a location from");
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!std::isfinite(samples[i])) {
      throw InputError("robust mean: sample " + std::to_string(i) + " (0-based) is not finite");
    }
  }
}

double HuberPsi(double residual, double k) { return std::clamp(residual, -k, k); }

// RR-3507's residual method: Newton-Raphson on f(T) = sum psi((x_i - T) / S0) = 0, whose slope
// is -(number of |r_i| <= k) / S0, since psi' = 1 inside [-k, k] and 0 outside. f is piecewise
// linear, so once T is in the right piece the next step lands on the root.
LocationEstimate HuberResidual(const std::vector<double>& samples, double start, double scale,
                               const RobustMeanOptions& options) {
  LocationEstimate estimate;
  estimate.location = start;
  estimate.converged = false;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    double sum_psi = 0.0;
    int inside = 0;
    for (double sample : samples) {
      const double residual = (sample - estimate.location) / scale;
      sum_psi += HuberPsi(residual, options.huber_k);
      if (std::abs(residual) <= options.huber_k) ++inside;
    }
    // f is flat here (every residual clipped): Newton has no step; report non-convergence.
    if (inside == 0) break;
    const double step = scale * sum_psi / inside;
    estimate.location += step;
    estimate.iterations = iteration;
    if (std::abs(step) <= options.tolerance) {
      estimate.converged = true;
      break;
    }
  }
  return estimate;
}

// RR-3507's weight method: iterate the weighted mean of eq. 3.17 with
// w_i = psi(r_i) / r_i = min(1, k / |r_i|), r_i = (x_i - T_k) / S0. RR-3507 prints the update as
// "T_{k+1} = T_k + sum w_i x_i / sum w_i", a typo: its fixed point must satisfy eq. 3.17, so the
// update is the weighted mean itself, T_{k+1} = sum w_i x_i / sum w_i.
LocationEstimate HuberWeight(const std::vector<double>& samples, double start, double scale,
                             const RobustMeanOptions& options) {
  LocationEstimate estimate;
  estimate.location = start;
  estimate.converged = false;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    double sum_weights = 0.0;
    double sum_weighted_samples = 0.0;
    for (double sample : samples) {
      const double residual = std::abs(sample - estimate.location) / scale;
      const double weight = residual <= options.huber_k ? 1.0 : options.huber_k / residual;
      sum_weights += weight;
      sum_weighted_samples += weight * sample;
    }
    const double next = sum_weighted_samples / sum_weights;
    const double step = next - estimate.location;
    estimate.location = next;
    estimate.iterations = iteration;
    if (std::abs(step) <= options.tolerance) {
      estimate.converged = true;
      break;
    }
  }
  return estimate;
}

// Estimates every component of one transform and remembers whether all of them converged.
class ComponentAverager {
 public:
  explicit ComponentAverager(const RobustMeanOptions& options) : options_(options) {}

  double Linear(const std::vector<double>& samples) {
    return Record(EstimateLocation(samples, options_));
  }
  double Circular(const std::vector<double>& angles) {
    return Record(CircularLocation(angles, options_));
  }
  bool converged() const { return converged_; }

 private:
  double Record(const LocationEstimate& estimate) {
    converged_ = converged_ && estimate.converged;
    return estimate.location;
  }

  const RobustMeanOptions& options_;
  bool converged_ = true;
};

struct RollPitchYaw {
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
};

// aRb = Rz(yaw) Ry(pitch) Rx(roll), pitch in [-pi/2, pi/2]. Yaw comes from the first column,
// then pitch and roll from Rz(yaw)^T aRb = Ry(pitch) Rx(roll), so the angles rebuild aRb to
// rounding even at pitch = +-pi/2, where atan2(0, 0) = 0 sets yaw and roll takes the rest.
RollPitchYaw ToRollPitchYaw(const Eigen::Matrix3d& aRb) {
  RollPitchYaw angles;
  angles.yaw = std::atan2(aRb(1, 0), aRb(0, 0));
  const double c = std::cos(angles.yaw);
  const double s = std::sin(angles.yaw);
  angles.pitch = std::atan2(-aRb(2, 0), c * aRb(0, 0) + s * aRb(1, 0));
  angles.roll = std::atan2(s * aRb(0, 2) - c * aRb(1, 2), c * aRb(1, 1) - s * aRb(0, 1));
  return angles;
}

Eigen::Matrix3d FromRollPitchYaw(const RollPitchYaw& angles) {
  return (Eigen::AngleAxisd(angles.yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(angles.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(angles.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// RR-3507 3.3.1: each angle on its own; pitch never wraps, being kept in [-pi/2, pi/2].
Eigen::Matrix3d AverageRollPitchYaw(const std::vector<Eigen::Matrix3d>& aRb_estimates,
                                    ComponentAverager& averager) {
  std::vector<double> roll;
  std::vector<double> pitch;
  std::vector<double> yaw;
  for (const Eigen::Matrix3d& aRb : aRb_estimates) {
    const RollPitchYaw angles = ToRollPitchYaw(aRb);
    roll.push_back(angles.roll);
    pitch.push_back(angles.pitch);
    yaw.push_back(angles.yaw);
  }
  RollPitchYaw mean;
  mean.roll = averager.Circular(roll);
  mean.pitch = averager.Linear(pitch);
  mean.yaw = averager.Circular(yaw);
  return FromRollPitchYaw(mean);
}

// Near pitch = +-pi/2 roll and yaw are separately undefined, so the estimates are averaged in the
// body frame turned by Ry(-pi/2), where pitch p becomes asin(-cos p cos roll), of magnitude at
// most pi/2 - |p|. The turn is chosen once for the whole set, so every estimate is treated alike.
Eigen::Matrix3d MeanRotationRollPitchYaw(const std::vector<Eigen::Matrix3d>& aRb_estimates,
                                         ComponentAverager& averager) {
  std::vector<double> pitch_magnitudes;
  for (const Eigen::Matrix3d& aRb : aRb_estimates) {
    pitch_magnitudes.push_back(std::abs(ToRollPitchYaw(aRb).pitch));
  }
  if (Median(pitch_magnitudes) <= kPi / 4.0) return AverageRollPitchYaw(aRb_estimates, averager);

  const Eigen::Matrix3d bRt = Eigen::AngleAxisd(-kPi / 2.0, Eigen::Vector3d::UnitY()).matrix();
  std::vector<Eigen::Matrix3d> aRt_estimates;
  for (const Eigen::Matrix3d& aRb : aRb_estimates) aRt_estimates.push_back(aRb * bRt);
  return AverageRollPitchYaw(aRt_estimates, averager) * bRt.transpose();
}

// RR-3507 3.3.2, with one change. RR-3507 forces an axis coefficient positive only when the mean
// angle is near pi, and then keeps, of the angles with and without the sign change carried over
// (theta -> -theta), the set of smaller variance. Here the sign is always carried,
// (theta, n) -> (2pi - theta, -n), which is the same rotation, because:
//  - Eigen's angle is in [0, pi] with the axis sign tied to it, so a rotation of -d about n comes
//    out as (d, -n): near 0 the axes need a common sign too, and the carried angles 2pi - d then
//    sit just below 2pi, where CircularLocation handles them;
//  - near pi the uncarried angles, all folded into [0, pi], always have the smaller variance, so
//    RR-3507's test would always keep them, turning each (pi + d, n) into (pi - d, n): a 2d
//    rotation error per estimate and a mean angle biased about 0.8 sigma below pi.
// Away from 0 and pi the axes already share a sign, and flipping them all changes no rotation.
Eigen::Matrix3d MeanRotationAxisAngle(const std::vector<Eigen::Matrix3d>& aRb_estimates,
                                      ComponentAverager& averager) {
  std::vector<Eigen::AngleAxisd> angle_axes;
  Eigen::Vector3d summed_magnitudes = Eigen::Vector3d::Zero();
  for (const Eigen::Matrix3d& aRb : aRb_estimates) {
    angle_axes.emplace_back(aRb);
    summed_magnitudes += angle_axes.back().axis().cwiseAbs();
  }
  Eigen::Index forced;
  summed_magnitudes.maxCoeff(&forced);

  std::vector<double> angles;
  std::array<std::vector<double>, 3> axis_coefficients;
  for (const Eigen::AngleAxisd& angle_axis : angle_axes) {
    const bool flip = angle_axis.axis()(forced) < 0.0;
    angles.push_back(flip ? kTwoPi - angle_axis.angle() : angle_axis.angle());
    for (int j = 0; j < 3; ++j) {
      axis_coefficients[j].push_back(flip ? -angle_axis.axis()(j) : angle_axis.axis()(j));
    }
  }
  const double angle = averager.Circular(angles);
  Eigen::Vector3d axis;
  for (int j = 0; j < 3; ++j) axis(j) = averager.Linear(axis_coefficients[j]);
  if (axis.squaredNorm() == 0.0) {
    throw InputError(
        "robust mean: the averaged rotation axis is zero: the estimates' axes are spread over "
        "the whole sphere, so they do not estimate one rotation");
  }
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

}  // namespace

LocationEstimate EstimateLocation(const std::vector<double>& samples,
                                  const RobustMeanOptions& options) {
  ValidateOptions(options);
  ValidateSamples(samples);
  LocationEstimate estimate;
  switch (options.estimator) {
    case LocationEstimator::kMean:
      estimate.location = Mean(samples);
      break;
    case LocationEstimator::kMedian:
      estimate.location = Median(samples);
      break;
    case LocationEstimator::kHuberResidual:
    case LocationEstimator::kHuberWeight: {
      const double median = Median(samples);
      const double scale = options.mad_to_sigma * MedianAbsoluteDeviation(samples, median);
      // Scale 0: more than half of the samples equal the median, which is then the answer.
      if (scale == 0.0) {
        estimate.location = median;
      } else if (options.estimator == LocationEstimator::kHuberResidual) {
        estimate = HuberResidual(samples, median, scale, options);
      } else {
        estimate = HuberWeight(samples, median, scale, options);
      }
      break;
    }
  }
  estimate.scale = options.mad_to_sigma * MedianAbsoluteDeviation(samples, estimate.location);
  return estimate;
}

LocationEstimate CircularLocation(const std::vector<double>& angles,
                                  const RobustMeanOptions& options) {
  ValidateSamples(angles);
  std::vector<double> unsigned_angles;  // in [0, 2pi)
  std::vector<double> signed_angles;    // in (-pi, pi]
  for (double angle : angles) {
    unsigned_angles.push_back(WrapToZeroTwoPi(angle));
    signed_angles.push_back(WrapToMinusPiPi(angle));
  }
  // RR-3507 compares variances with the same 1 / (n - 1) factor; the sums compare alike and
  // stay defined for one angle.
  const bool use_signed =
      SumOfSquaredDeviations(unsigned_angles) > SumOfSquaredDeviations(signed_angles);
  LocationEstimate estimate =
      EstimateLocation(use_signed ? signed_angles : unsigned_angles, options);
  estimate.location = WrapToMinusPiPi(estimate.location);
  return estimate;
}

MeanTransformResult MeanTransform(const std::vector<Eigen::Isometry3d>& aMb_estimates,
                                  const RobustMeanOptions& options) {
  ValidateOptions(options);
  if (aMb_estimates.empty()) throw InputError("robust mean: no transforms to average");
  std::vector<Eigen::Matrix3d> aRb_estimates;
  std::array<std::vector<double>, 3> coordinates;
  for (size_t i = 0; i < aMb_estimates.size(); ++i) {
    if (!aMb_estimates[i].matrix().allFinite()) {
      throw InputError("robust mean: transform " + std::to_string(i) +
                       " (0-based) has an element that is not finite");
    }
    aRb_estimates.push_back(aMb_estimates[i].linear());
    for (int j = 0; j < 3; ++j) coordinates[j].push_back(aMb_estimates[i].translation()(j));
  }

  ComponentAverager averager(options);
  MeanTransformResult result;
  result.aMb.linear() = options.rotation == RotationParameterization::kRollPitchYaw
                            ? MeanRotationRollPitchYaw(aRb_estimates, averager)
                            : MeanRotationAxisAngle(aRb_estimates, averager);
  for (int j = 0; j < 3; ++j) result.aMb.translation()(j) = averager.Linear(coordinates[j]);
  result.converged = averager.converged();
  return result;
}

RotationParameterization ParseRotationParameterization(const std::string& name) {
  if (name == "rpy") return RotationParameterization::kRollPitchYaw;
  if (name == "axis-angle") return RotationParameterization::kAxisAngle;
  throw InputError("unknown rotation parameterization \"" + name +
                   "\" (valid choices: rpy, axis-angle)");
}

LocationEstimator ParseLocationEstimator(const std::string& name) {
  if (name == "mean") return LocationEstimator::kMean;
  if (name == "median") return LocationEstimator::kMedian;
  if (name == "huber-newton") return LocationEstimator::kHuberResidual;
  if (name == "huber-irls") return LocationEstimator::kHuberWeight;
  throw InputError("unknown location estimator \"" + name +
                   "\" (valid choices: mean, median, huber-newton, huber-irls)");
}

}  // namespace eyeloop::calib
