#include "calib/station_window.h"

#include "calib/linear_system.h"
#include "core/input_error.h"
#include "core/rotation.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace eyeloop::calib {
namespace {

void Validate(const StationWindowOptions& options) {
  const auto require = [](bool condition, const std::string& message) {
    if (!condition) throw InputError("StationWindowOptions: " + message);
  };
  require(options.capacity >= 0, "capacity must be >= 0");
  require(options.change_confirmations >= 1, "change_confirmations must be >= 1");
  require(options.capacity == 0 || options.capacity >= options.change_confirmations,
          "capacity must be 0 or at least change_confirmations (the window restarts from them)");
  require(options.min_stations >= 3, "min_stations must be >= 3");
  require(options.pose_length_m > 0.0, "pose_length_m must be > 0");
  require(options.change_chi2 > 0.0, "change_chi2 must be > 0");
  require(options.min_stations_to_judge >= 0, "min_stations_to_judge must be >= 0");
  require(std::isfinite(options.prior_memory_s) && options.prior_memory_s > 0.0,
          "prior_memory_s must be finite and > 0");
  require(options.refine_after_absorbed >= 1, "refine_after_absorbed must be >= 1");
  require(options.max_deferred >= 0, "max_deferred must be >= 0");
  require(options.min_stations_to_absorb >= options.min_stations,
          "min_stations_to_absorb must be >= min_stations");
  require(options.drift_chi2 > 0.0 && options.fixed_chi2 > 0.0 &&
              options.fixed_chi2 <= options.drift_chi2,
          "drift_chi2 and fixed_chi2 must be > 0, fixed_chi2 at most drift_chi2");
  require(options.drift_confirmations >= 1, "drift_confirmations must be >= 1");
  require(std::isfinite(options.drift_horizon_s) && options.drift_horizon_s > 0.0,
          "drift_horizon_s must be finite and > 0");
  require(std::isfinite(options.sample_interval_s) && options.sample_interval_s >= 0.0,
          "sample_interval_s must be finite and >= 0");
}

double PoseDistance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double length_m) {
  return RotationAngle(a.linear().transpose() * b.linear()) +
         (a.translation() - b.translation()).norm() / length_m;
}

}  // namespace

Eigen::Isometry3d WindowRefinement::HandEyeAt(double at_s) const {
  return drifting ? DriftedHandEye(eMc, drift_rate, at_s - time_s) : eMc;
}

double WindowRefinement::DriftRotationRateSigma() const {
  return LargestSigma(drift_covariance.bottomRightCorner<3, 3>());
}

double WindowRefinement::DriftTranslationRateSigma() const {
  return LargestSigma(drift_covariance.topLeftCorner<3, 3>());
}

double WindowRefinement::RotationSigma() const {
  return LargestSigma(eMc_covariance.bottomRightCorner<3, 3>());
}

double WindowRefinement::TranslationSigma() const {
  return LargestSigma(eMc_covariance.topLeftCorner<3, 3>());
}

StationWindow::StationWindow(const StationWindowOptions& options, bool estimate_scale)
    : options_((Validate(options), options)), estimate_scale_(estimate_scale) {}

StationWindow::StationWindow(const StationWindowOptions& options, bool estimate_scale,
                             const StationWindowState& state)
    : StationWindow(options, estimate_scale) {
  const auto at_most = [](size_t saved, const char* what, int limit, const char* limit_name) {
    if (saved > static_cast<size_t>(limit)) {
      throw InputError("StationWindow: " + std::to_string(saved) + " " + what +
                       " saved, more than " + limit_name + " " + std::to_string(limit));
    }
  };
  at_most(state.stations.size(), "stations", options.capacity, "the capacity");
  at_most(state.suspects.size(), "suspects", options.change_confirmations, "change_confirmations");
  at_most(state.deferred.size(), "deferred stations", options.max_deferred, "max_deferred");
  stations_ = state.stations;
  suspects_ = state.suspects;
  refinement_ = state.refinement;
  changes_ = state.changes;
  prior_ = state.prior;
  prior_time_s_ = state.prior_time_s;
  deferred_ = state.deferred;
  drifting_ = state.drifting;
  drift_votes_ = state.drift_votes;
  drift_vote_time_s_ = state.drift_vote_time_s;
  drifts_ = state.drifts;
}

StationWindowState StationWindow::state() const {
  return StationWindowState{stations_,    suspects_,          refinement_, changes_,
                            prior_,       prior_time_s_,      deferred_,   drifting_,
                            drift_votes_, drift_vote_time_s_, drifts_};
}

double StationWindow::Distance(const Keyframe& station) const {
  if (!refinement_.valid) return 0.0;
  const Eigen::Isometry3d eMc = refinement_.HandEyeAt(station.time_s);
  const Eigen::Matrix<double, 6, 1> r =
      PoseResidual(station.station, eMc, refinement_.fMo, refinement_.scale);
  return r.dot(ResidualCovariance(station.station, eMc, refinement_.fMo, refinement_.scale,
                                  refinement_.noise_covariance, refinement_.robot_noise)
                   .ldlt()
                   .solve(r));
}

bool StationWindow::Contains(std::int64_t index) const {
  for (const Keyframe& kept : stations_) {
    if (kept.index == index) return true;
  }
  return false;
}

void StationWindow::Add(const Keyframe& keyframe) {
  if (!enabled()) return;
  if (drifting_ && static_cast<int>(stations_.size()) >= options_.capacity) {
    stations_.erase(stations_.begin());  // a time window: the oldest goes
  } else if (static_cast<int>(stations_.size()) >= options_.capacity) {
    // Of the closest pair of robot poses, the older station goes.
    size_t drop = 0;
    double closest = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < stations_.size(); ++i) {
      for (size_t j = i + 1; j < stations_.size(); ++j) {
        const double distance = PoseDistance(stations_[i].station.fMe, stations_[j].station.fMe,
                                             options_.pose_length_m);
        if (distance < closest) {
          closest = distance;
          drop = i;
        }
      }
    }
    // The newcomer competes too: when it is closer to a kept station than any pair, it replaces
    // that station (the newer of two near-identical stations is kept).
    for (size_t i = 0; i < stations_.size(); ++i) {
      const double distance =
          PoseDistance(stations_[i].station.fMe, keyframe.station.fMe, options_.pose_length_m);
      if (distance < closest) {
        closest = distance;
        drop = i;
      }
    }
    Absorb(stations_[drop]);
    stations_.erase(stations_.begin() + static_cast<std::ptrdiff_t>(drop));
  }
  // In time order (a motion's first keyframe can come after a newer station sampled in drift).
  stations_.insert(
      std::upper_bound(stations_.begin(), stations_.end(), keyframe,
                       [](const Keyframe& a, const Keyframe& b) { return a.time_s < b.time_s; }),
      keyframe);
}

void StationWindow::Absorb(const Keyframe& station) {
  if (!enabled() || !options_.marginalize) return;
  if (drifting_) {
    // Not marginalized (header comment), but kept one in sample_interval_s: a servo standing still
    // sees the drift on its own.
    ++absorbed_since_refine_;
    if (SampleDue(station)) Add(station);
    return;
  }
  if (CanAbsorb()) {
    AbsorbNow(station);
    return;
  }
  if (static_cast<int>(stations_.size()) < options_.capacity && SampleDue(station)) {
    // A window too thin to absorb at takes a station in every sample_interval_s: the first turns
    // give few keyframes, and a drift (or the noise) shows in the stations between them.
    Add(station);
    ++absorbed_since_refine_;
  } else if (options_.max_deferred > 0) {
    if (static_cast<int>(deferred_.size()) >= options_.max_deferred) {
      deferred_.erase(deferred_.begin());
    }
    deferred_.push_back(station);
  }
}

bool StationWindow::SampleDue(const Keyframe& station) const {
  return stations_.empty() ||
         station.time_s >= stations_.back().time_s + options_.sample_interval_s;
}

bool StationWindow::CanAbsorb() const {
  return !drifting_ && refinement_.valid &&
         refinement_.stations >= std::min(options_.min_stations_to_absorb, options_.capacity);
}

void StationWindow::AbsorbDeferred() {
  std::vector<Keyframe> deferred;
  deferred.swap(deferred_);
  for (const Keyframe& station : deferred) {
    if (Distance(station) <= options_.change_chi2) AbsorbNow(station);
  }
}

void StationWindow::AbsorbNow(const Keyframe& station) {
  double weight = 1.0;
  if (prior_.empty()) {
    prior_time_s_ = station.time_s;
  } else if (station.time_s >= prior_time_s_) {
    Forget(std::exp(-(station.time_s - prior_time_s_) / options_.prior_memory_s), &prior_);
    prior_time_s_ = station.time_s;
  } else {
    weight = std::exp(-(prior_time_s_ - station.time_s) / options_.prior_memory_s);
  }
  Relinearize(refinement_.eMc, refinement_.fMo, refinement_.scale, &prior_);
  calib::Absorb(station.station, refinement_.noise_covariance, refinement_.robot_noise, weight,
                &prior_);
  ++absorbed_since_refine_;
}

WindowEvent StationWindow::Judge(const Keyframe& station) {
  if (!enabled()) return WindowEvent::kConsistent;
  const bool judged =
      refinement_.valid && static_cast<int>(stations_.size()) >= options_.min_stations_to_judge;
  if (!judged || Distance(station) <= options_.change_chi2) {
    suspects_.clear();  // a station that agrees: the suspects were wrong detections
    return WindowEvent::kConsistent;
  }
  suspects_.push_back(station);
  if (static_cast<int>(suspects_.size()) < options_.change_confirmations) {
    return WindowEvent::kSuspect;
  }
  if (!options_.restart_on_change) {
    suspects_.clear();
    return WindowEvent::kConsistent;
  }
  stations_ = suspects_;
  suspects_.clear();
  deferred_.clear();
  refinement_ = WindowRefinement{};
  prior_ = RefinementPrior{};
  EndDrift();
  ++changes_;
  return WindowEvent::kChanged;
}

void StationWindow::RestartFrom(std::int64_t first_index) {
  std::vector<Keyframe> kept;
  for (const Keyframe& keyframe : stations_) {
    if (keyframe.index >= first_index) kept.push_back(keyframe);
  }
  stations_ = std::move(kept);
  std::vector<Keyframe> deferred;
  for (const Keyframe& station : deferred_) {
    if (station.index >= first_index) deferred.push_back(station);
  }
  deferred_ = std::move(deferred);
  suspects_.clear();
  refinement_ = WindowRefinement{};
  prior_ = RefinementPrior{};
  EndDrift();
  ++changes_;
}

void StationWindow::EndDrift() {
  drifting_ = false;
  drift_votes_ = 0;
}

void StationWindow::Refine(const Eigen::Isometry3d& initial_eMc, double initial_scale) {
  if (drifting_ && !stations_.empty()) {
    const double oldest_s = stations_.back().time_s - options_.drift_horizon_s;
    stations_.erase(std::remove_if(stations_.begin(), stations_.end(),
                                   [&](const Keyframe& kept) { return kept.time_s < oldest_s; }),
                    stations_.end());
  }
  Fit(initial_eMc, initial_scale);
  if (VoteOnDrift()) Fit(refinement_.eMc, refinement_.scale);
  if (!deferred_.empty() && CanAbsorb()) {
    AbsorbDeferred();
    Fit(refinement_.eMc, refinement_.scale);
  }
}

bool StationWindow::VoteOnDrift() {
  // A vote needs stations newer than the last one's: a refinement of the same stations (with
  // more of the prior) is no new evidence.
  if (!refinement_.valid || !options_.detect_drift || refinement_.time_s <= drift_vote_time_s_) {
    return false;
  }
  drift_vote_time_s_ = refinement_.time_s;
  const bool vote = drifting_ ? refinement_.drift_statistic <= options_.fixed_chi2
                              : refinement_.drift_statistic > options_.drift_chi2;
  drift_votes_ = vote ? drift_votes_ + 1 : 0;
  if (drift_votes_ < options_.drift_confirmations) return false;
  drift_votes_ = 0;
  drifting_ = !drifting_;
  if (drifting_) {
    // What was marginalized, or waits to be, describes a fixed mount.
    ++drifts_;
    prior_ = RefinementPrior{};
    deferred_.clear();
  }
  return true;
}

void StationWindow::Fit(const Eigen::Isometry3d& initial_eMc, double initial_scale) {
  if (!enabled() || static_cast<int>(stations_.size()) < options_.min_stations) {
    refinement_ = WindowRefinement{};
    return;
  }
  std::vector<Station> stations;
  stations.reserve(stations_.size());
  for (const Keyframe& keyframe : stations_) stations.push_back(keyframe.station);
  RefinementOptions options;
  options.estimate_scale = estimate_scale_;
  if (!prior_.empty()) options.prior = prior_;
  const double newest_s = stations_.back().time_s;
  if (options_.detect_drift) {
    for (const Keyframe& keyframe : stations_) {
      options.station_times_s.push_back(keyframe.time_s - newest_s);
    }
    options.estimate_drift = drifting_;
  }
  absorbed_since_refine_ = 0;
  const bool warm = refinement_.valid;
  const RefinementResult result =
      RefineMaximumLikelihood(stations, warm ? refinement_.HandEyeAt(newest_s) : initial_eMc,
                              warm ? refinement_.scale : initial_scale, options);
  refinement_ = WindowRefinement{};
  if (!result.converged) return;
  refinement_.valid = true;
  refinement_.stations = static_cast<int>(stations.size());
  refinement_.eMc = result.eMc;
  refinement_.fMo = result.fMo;
  refinement_.scale = result.scale;
  refinement_.eMc_covariance = result.eMc_covariance;
  refinement_.noise_covariance = result.noise_covariance;
  refinement_.robot_noise = result.robot_noise;
  refinement_.time_s = newest_s;
  refinement_.drifting = drifting_;
  refinement_.drift_rate = result.drift_rate;
  refinement_.drift_covariance = result.drift_covariance;
  refinement_.drift_statistic = result.drift_statistic;
}

}  // namespace eyeloop::calib
