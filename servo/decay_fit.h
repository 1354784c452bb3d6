// How exponential a servo's error decay is: the rate of exp(-rate t) fitted to the error norm,
// against the ideal exp(-lambda t) of the task-function law (e_dot = -lambda e).
#pragma once

#include <vector>

namespace eyeloop::servo {

struct DecayFit {
  int samples = 0;          ///< samples in the fitted window; 0 when too few
  double rate_per_s = 0.0;  ///< fitted rate r of ||e(t)|| ~ ||e(t1)|| exp(-r (t - t1)), 1/s
  double ideal_rate_per_s = 0.0;
  /// |r / lambda - 1|: how far the decay is from the ideal exponential's rate.
  double relative_rate_error = 0.0;
  /// Largest |ln ||e(t)|| - fitted line| over the window: how far it is from an exponential
  /// at all (0.05 is 5 % off the fitted curve).
  double max_log_deviation = 0.0;
  /// Root mean square of the same deviation over the window.
  double rms_log_deviation = 0.0;
};

/// Fits ln ||e|| against t by least squares over the samples whose error is between
/// to_fraction and from_fraction of the first sample's (the window skips a smooth start at the
/// top and the noise floor at the bottom). Times in seconds, errors > 0, equal sizes;
/// `ideal_rate_per_s` is the gain lambda. Fewer than 3 samples in the window: samples = 0.
DecayFit FitExponentialDecay(const std::vector<double>& times_s,
                             const std::vector<double>& error_norms, double ideal_rate_per_s,
                             double from_fraction = 0.5, double to_fraction = 0.05);

}  // namespace eyeloop::servo
