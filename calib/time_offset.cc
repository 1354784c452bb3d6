#include "calib/time_offset.h"

#include "core/input_error.h"
#include "core/internal_error.h"
#include "core/rotation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace eyeloop::calib {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// V(w) of SE(3)'s exponential: t = V(w) v for the twist (v, w) of unit time.
Eigen::Matrix3d LeftJacobian(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  const Eigen::Matrix3d W = Skew(w);
  if (angle < 1e-8) return Eigen::Matrix3d::Identity() + 0.5 * W;
  const double a = (1.0 - std::cos(angle)) / (angle * angle);
  const double b = (angle - std::sin(angle)) / (angle * angle * angle);
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

std::string Seconds(double value) {
  std::ostringstream text;
  text << value << " s";
  return text.str();
}

// The profile cost of the header, counting its evaluations.
class Profile {
 public:
  Profile(const StationsAtOffset& stations_at, bool eye_to_hand, ProgressCallback progress)
      : stations_at_(stations_at), eye_to_hand_(eye_to_hand), progress_(std::move(progress)) {}

  std::vector<Station> StationsAt(double offset_s) const {
    const std::vector<Station> stations = stations_at_(offset_s);
    return eye_to_hand_ ? ToEyeInHandForm(stations) : stations;
  }

  // The refinement at `offset_s` with the noise covariance estimated from the data.
  RefinementResult Refine(double offset_s, const Eigen::Isometry3d& initial_eMc) {
    Count();
    return RefineMaximumLikelihood(StationsAt(offset_s), initial_eMc);
  }

  // sum r^T S_i^-1 r at the refinement's solution with the noise of `noise` (its camera and
  // robot parts) held fixed; +inf when the refinement has no solution.
  double Cost(double offset_s, const Eigen::Isometry3d& initial_eMc,
              const RefinementResult& noise) {
    Count();
    RefinementOptions options;
    options.known_noise_covariance = noise.noise_covariance;
    options.known_robot_noise = noise.robot_noise;
    const RefinementResult result =
        RefineMaximumLikelihood(StationsAt(offset_s), initial_eMc, 1.0, options);
    if (result.squared_mahalanobis.empty()) return std::numeric_limits<double>::infinity();
    double cost = 0.0;
    for (double d : result.squared_mahalanobis) cost += d;
    return cost;
  }

  int evaluations() const { return evaluations_; }

 private:
  void Count() {
    ++evaluations_;
    if (progress_) progress_("time offset", evaluations_, 0);
  }

  const StationsAtOffset& stations_at_;
  bool eye_to_hand_;
  ProgressCallback progress_;
  int evaluations_ = 0;
};

// The minimiser of `cost` on [low, high] by golden-section search, to `tolerance`.
template <typename Cost>
double GoldenSection(Cost&& cost, double low, double high, double tolerance) {
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  double inner_low = high - ratio * (high - low), inner_high = low + ratio * (high - low);
  double cost_low = cost(inner_low), cost_high = cost(inner_high);
  while (high - low > tolerance) {
    if (cost_low < cost_high) {
      high = inner_high;
      inner_high = inner_low;
      cost_high = cost_low;
      inner_low = high - ratio * (high - low);
      cost_low = cost(inner_low);
    } else {
      low = inner_low;
      inner_low = inner_high;
      cost_low = cost_high;
      inner_high = low + ratio * (high - low);
      cost_high = cost(inner_high);
    }
  }
  return cost_low < cost_high ? inner_low : inner_high;
}

TimeOffsetEstimate Undetermined(TimeOffsetEstimate estimate, const std::string& message,
                                const Profile& profile) {
  estimate.determined = false;
  estimate.message = "time offset not determined: " + message;
  estimate.offset_s.reset();
  estimate.sigma_s.reset();
  estimate.evaluations = profile.evaluations();
  return estimate;
}

}  // namespace

Eigen::Matrix<double, 6, 1> BodyTwistBetween(const Eigen::Isometry3d& fMe_a,
                                             const Eigen::Isometry3d& fMe_b, double dt_s) {
  const Eigen::Isometry3d aMb = fMe_a.inverse() * fMe_b;
  const Eigen::Vector3d w = RotationLog(aMb.linear());
  Vector6d twist;
  twist.head<3>() = LeftJacobian(w).inverse() * aMb.translation() / dt_s;
  twist.tail<3>() = w / dt_s;
  return twist;
}

Eigen::Isometry3d MoveByBodyTwist(const Eigen::Isometry3d& fMe,
                                  const Eigen::Matrix<double, 6, 1>& e_twist, double dt_s) {
  const Eigen::Vector3d w = dt_s * e_twist.tail<3>();
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.linear() = RotationExp(w);
  step.translation() = LeftJacobian(w) * (dt_s * e_twist.head<3>());
  return fMe * step;
}

std::vector<Station> Retimed(const std::vector<TimedStation>& stations, double offset_s) {
  std::vector<Station> retimed;
  retimed.reserve(stations.size());
  for (const TimedStation& timed : stations) {
    retimed.push_back(
        {MoveByBodyTwist(timed.station.fMe, timed.e_twist, offset_s), timed.station.cMo});
  }
  return retimed;
}

TimeOffsetEstimate EstimateTimeOffset(const std::vector<TimedStation>& stations,
                                      const Eigen::Isometry3d& initial_eMc,
                                      const TimeOffsetOptions& options) {
  return EstimateTimeOffset([&](double offset_s) { return Retimed(stations, offset_s); },
                            initial_eMc, options);
}

TimeOffsetEstimate EstimateTimeOffset(const StationsAtOffset& stations_at,
                                      const Eigen::Isometry3d& initial_eMc,
                                      const TimeOffsetOptions& options) {
  if (!(options.range_s > 0.0) || !std::isfinite(options.range_s)) {
    throw InputError("time offset: the search range must be a positive number of seconds");
  }
  if (options.grid_points < 5) throw InputError("time offset: the grid needs at least 5 points");
  if (!(options.tolerance_s > 0.0)) throw InputError("time offset: the tolerance must be > 0");

  TimeOffsetEstimate estimate;
  estimate.range_s = options.range_s;
  Profile profile(stations_at, options.eye_to_hand, options.progress);
  const std::vector<Station> earliest = stations_at(-options.range_s);
  const std::vector<Station> latest = stations_at(options.range_s);
  EYELOOP_DEMAND(earliest.size() == latest.size());
  if (earliest.size() < 3) return Undetermined(estimate, "fewer than 3 stations", profile);
  // An offset moves each robot pose along the robot's motion: with none it changes nothing.
  bool moves = false;
  for (size_t i = 0; i < earliest.size() && !moves; ++i) {
    const Eigen::Isometry3d change = earliest[i].fMe.inverse() * latest[i].fMe;
    moves = RotationAngle(change.linear()) > 1e-9 || change.translation().norm() > 1e-9;
  }
  if (!moves) {
    return Undetermined(estimate,
                        "the robot does not move at the images' times, so no offset within +-" +
                            Seconds(options.range_s) + " changes any station",
                        profile);
  }

  const RefinementResult at_zero = profile.Refine(0.0, initial_eMc);
  if (at_zero.residuals.empty()) {
    return Undetermined(estimate, "no refinement at offset 0: " + at_zero.message, profile);
  }
  const Eigen::Isometry3d start_eMc = at_zero.eMc;

  // Coarse grid with the noise of offset 0.
  const int n = options.grid_points;
  const double step = 2.0 * options.range_s / (n - 1);
  int best = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double cost =
        profile.Cost(-options.range_s + i * step, start_eMc, at_zero);
    if (cost < best_cost) {
      best_cost = cost;
      best = i;
    }
  }
  if (!std::isfinite(best_cost)) {
    return Undetermined(estimate, "no refinement within the range", profile);
  }
  if (best == 0 || best == n - 1) {
    return Undetermined(
        estimate,
        "the best fit is at the edge of the range (" + Seconds(-options.range_s + best * step) +
            "): the offset may lie outside +-" + Seconds(options.range_s) + "; widen the range",
        profile);
  }

  // Golden section within the grid's best cell, twice, each time with the noise re-estimated
  // at the current best offset (the noise at offset 0 includes the offset's own errors).
  double offset = -options.range_s + best * step;
  RefinementResult noise = at_zero;
  for (int pass = 0; pass < 2; ++pass) {
    const RefinementResult here = profile.Refine(offset, start_eMc);
    if (here.residuals.empty()) {
      return Undetermined(estimate, "no refinement at " + Seconds(offset), profile);
    }
    noise = here;
    const auto cost = [&](double d) { return profile.Cost(d, start_eMc, noise); };
    offset = GoldenSection(cost, offset - step, offset + step, options.tolerance_s);
  }

  // Curvature: a step h with C(offset +- h) about 1..100 above C(offset).
  const double cost_at_offset = profile.Cost(offset, start_eMc, noise);
  double h = step / 8.0, rise = 0.0;
  for (int attempt = 0; attempt < 40; ++attempt) {
    rise = 0.5 * (profile.Cost(offset + h, start_eMc, noise) +
                  profile.Cost(offset - h, start_eMc, noise)) -
           cost_at_offset;
    if (rise < 1.0 && h < options.range_s) {
      h = std::min(options.range_s, 4.0 * h);
    } else if (rise > 100.0 && h > 1e-9) {
      h /= 4.0;
    } else {
      break;
    }
  }
  if (!(rise >= 1.0)) {
    return Undetermined(estimate,
                        "the profile cost rises by less than 1 (one sigma) within +-" +
                            Seconds(options.range_s) + " of the best offset",
                        profile);
  }
  const double sigma = h / std::sqrt(rise);
  estimate.cost_decrease = std::max(0.0, profile.Cost(0.0, start_eMc, noise) - cost_at_offset);
  if (3.0 * sigma > options.range_s) {
    return Undetermined(estimate,
                        "its one-sigma uncertainty (" + Seconds(sigma) +
                            ") is over a third of the range +-" + Seconds(options.range_s),
                        profile);
  }
  estimate.determined = true;
  estimate.offset_s = offset;
  estimate.sigma_s = sigma;
  estimate.evaluations = profile.evaluations();
  return estimate;
}

}  // namespace eyeloop::calib
