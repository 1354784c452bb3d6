#include "servo/control_law.h"

#include "core/input_error.h"
#include "core/internal_error.h"
#include "core/numerical_error.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace eyeloop::servo {
namespace {

void Require(bool condition, const std::string& message) {
  if (!condition) throw InputError(message);
}

// A velocity limit: positive, possibly infinite (no limit), never NaN.
bool IsVelocityLimit(double limit) { return limit > 0.0; }

// The factor in (0, 1] that brings (v, w) within the limits.
double SaturationScale(const Vector6d& twist, double max_linear, double max_angular) {
  const double linear = twist.head<3>().norm();
  const double angular = twist.tail<3>().norm();
  double scale = 1.0;
  if (linear > max_linear) scale = std::min(scale, max_linear / linear);
  if (angular > max_angular) scale = std::min(scale, max_angular / angular);
  return scale;
}

}  // namespace

void ValidateGainOptions(const GainOptions& options) {
  if (!options.adaptive) {
    Require(
        std::isfinite(options.lambda) && options.lambda > 0.0,
        "GainOptions: lambda must be positive and finite, got " + std::to_string(options.lambda));
    return;
  }
  Require(std::isfinite(options.lambda_zero) && std::isfinite(options.lambda_infinity) &&
              std::isfinite(options.slope_at_zero),
          "GainOptions: the adaptive gain's parameters must be finite");
  Require(options.lambda_infinity > 0.0, "GainOptions: lambda_infinity must be positive, got " +
                                             std::to_string(options.lambda_infinity));
  Require(options.lambda_zero >= options.lambda_infinity,
          "GainOptions: lambda_zero (" + std::to_string(options.lambda_zero) +
              ") must be at least lambda_infinity (" + std::to_string(options.lambda_infinity) +
              ")");
  Require(options.slope_at_zero >= 0.0,
          "GainOptions: slope_at_zero must be >= 0, got " + std::to_string(options.slope_at_zero));
}

double Gain(const GainOptions& options, double x) {
  ValidateGainOptions(options);
  Require(std::isfinite(x) && x >= 0.0, "Gain: x must be finite and >= 0");
  if (!options.adaptive) return options.lambda;
  const double a = options.lambda_zero - options.lambda_infinity;
  // ViSP's vpAdaptiveGain::initStandard: b = 0 when a is zero within machine epsilon.
  const double b = a <= std::numeric_limits<double>::epsilon() ? 0.0 : options.slope_at_zero / a;
  return a * std::exp(-b * x) + options.lambda_infinity;
}

Vector6d SaturateTwist(const Vector6d& twist, double max_linear_velocity_m_s,
                       double max_angular_velocity_rad_s) {
  Require(IsVelocityLimit(max_linear_velocity_m_s) && IsVelocityLimit(max_angular_velocity_rad_s),
          "SaturateTwist: the velocity limits must be positive");
  Require(twist.allFinite(), "SaturateTwist: the twist is not finite");
  return SaturationScale(twist, max_linear_velocity_m_s, max_angular_velocity_rad_s) * twist;
}

TaskFunctionLaw::TaskFunctionLaw(const ControlLawOptions& options) : options_(options) {
  ValidateGainOptions(options.gain);
  Require(IsVelocityLimit(options.max_linear_velocity_m_s),
          "ControlLawOptions: max_linear_velocity_m_s must be positive (infinity: no limit)");
  Require(IsVelocityLimit(options.max_angular_velocity_rad_s),
          "ControlLawOptions: max_angular_velocity_rad_s must be positive (infinity: no limit)");
  Require(std::isfinite(options.smooth_start_s) && options.smooth_start_s >= 0.0,
          "ControlLawOptions: smooth_start_s must be finite and >= 0 (0: no smooth start)");
  Require(options.singular_value_threshold > 0.0 && options.singular_value_threshold < 1.0,
          "ControlLawOptions: singular_value_threshold must be in (0, 1)");
}

TaskFunctionLaw::Output TaskFunctionLaw::Compute(const Eigen::VectorXd& error,
                                                 const Eigen::MatrixXd& interaction,
                                                 double time_since_start_s) {
  if (error.size() == 0 || interaction.cols() != 6 || interaction.rows() != error.size()) {
    std::ostringstream message;
    message << "TaskFunctionLaw::Compute: the interaction matrix is " << interaction.rows() << "x"
            << interaction.cols() << " for an error of size " << error.size()
            << "; it must be m x 6 for an error of size m >= 1";
    throw InternalError(message.str());
  }
  if (!error.allFinite()) throw NumericalError("TaskFunctionLaw::Compute: the error is not finite");
  if (!interaction.allFinite()) {
    throw NumericalError("TaskFunctionLaw::Compute: the interaction matrix is not finite");
  }
  Require(std::isfinite(time_since_start_s) && time_since_start_s >= 0.0,
          "TaskFunctionLaw::Compute: the time must be finite and >= 0");

  // L^+ e from the thin SVD, dropping the singular values that the relative threshold calls zero.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(interaction,
                                              Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& singular_values = svd.singularValues();
  const double cutoff =
      options_.singular_value_threshold * (singular_values.size() > 0 ? singular_values(0) : 0.0);
  Output output;
  Eigen::VectorXd projected = svd.matrixU().transpose() * error;
  for (Eigen::Index i = 0; i < singular_values.size(); ++i) {
    if (singular_values(i) > cutoff) {
      projected(i) /= singular_values(i);
      ++output.task_rank;
    } else {
      projected(i) = 0.0;
    }
  }
  const Vector6d direction = svd.matrixV() * projected;

  output.gain = Gain(options_.gain, direction.lpNorm<Eigen::Infinity>());
  Vector6d twist = -output.gain * direction;
  if (options_.smooth_start_s > 0.0) {
    if (!has_start_) {
      has_start_ = true;
      start_time_s_ = time_since_start_s;
      start_direction_ = direction;
    }
    Require(time_since_start_s >= start_time_s_,
            "TaskFunctionLaw::Compute: the time went back before the first call since Reset");
    const double elapsed = time_since_start_s - start_time_s_;
    twist += output.gain * std::exp(-elapsed / options_.smooth_start_s) * start_direction_;
  }
  const double scale =
      SaturationScale(twist, options_.max_linear_velocity_m_s, options_.max_angular_velocity_rad_s);
  output.saturated = scale < 1.0;
  output.camera_twist = scale * twist;
  return output;
}

Vector6d EndEffectorTwist(const Vector6d& camera_twist, const Eigen::Isometry3d& eMc) {
  return TwistTransform(eMc) * camera_twist;
}

}  // namespace eyeloop::servo
