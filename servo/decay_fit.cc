#include "servo/decay_fit.h"

#include "core/internal_error.h"

#include <algorithm>
#include <cmath>

namespace eyeloop::servo {

DecayFit FitExponentialDecay(const std::vector<double>& times_s,
                             const std::vector<double>& error_norms, double ideal_rate_per_s,
                             double from_fraction, double to_fraction) {
  EYELOOP_DEMAND(times_s.size() == error_norms.size());
  DecayFit fit;
  fit.ideal_rate_per_s = ideal_rate_per_s;
  if (error_norms.empty() || !(error_norms.front() > 0.0)) return fit;
  const double top = from_fraction * error_norms.front();
  const double bottom = to_fraction * error_norms.front();
  std::vector<double> t, y;
  for (size_t k = 0; k < times_s.size(); ++k) {
    if (error_norms[k] <= top && error_norms[k] >= bottom) {
      t.push_back(times_s[k]);
      y.push_back(std::log(error_norms[k]));
    } else if (error_norms[k] < bottom) {
      break;  // the noise floor from here on
    }
  }
  if (t.size() < 3) return fit;
  const double n = static_cast<double>(t.size());
  double mean_t = 0.0, mean_y = 0.0;
  for (size_t k = 0; k < t.size(); ++k) {
    mean_t += t[k] / n;
    mean_y += y[k] / n;
  }
  double covariance = 0.0, variance = 0.0;
  for (size_t k = 0; k < t.size(); ++k) {
    covariance += (t[k] - mean_t) * (y[k] - mean_y);
    variance += (t[k] - mean_t) * (t[k] - mean_t);
  }
  if (!(variance > 0.0)) return fit;
  const double slope = covariance / variance;
  fit.samples = static_cast<int>(t.size());
  fit.rate_per_s = -slope;
  fit.relative_rate_error = std::abs(fit.rate_per_s / ideal_rate_per_s - 1.0);
  for (size_t k = 0; k < t.size(); ++k) {
    const double line = mean_y + slope * (t[k] - mean_t);
    fit.max_log_deviation = std::max(fit.max_log_deviation, std::abs(y[k] - line));
    fit.rms_log_deviation += (y[k] - line) * (y[k] - line) / n;
  }
  fit.rms_log_deviation = std::sqrt(fit.rms_log_deviation);
  return fit;
}

}  // namespace eyeloop::servo
