#include "io/online_handeye_plausibility.h"

#include "core/input_error.h"
#include "core/pose.h"
#include "core/text.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace eyeloop::io {
namespace {

using calib::Keyframe;

// Rounding in sums of outer products and in directional forgetting's congruences leaves
// eigenvalues of a semi-definite matrix slightly below zero; a real defect is far larger.
constexpr double kSemiDefiniteTolerance = 1e-9;

class Checker {
 public:
  explicit Checker(const std::string& name) : name_(name) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& problem) const {
    throw InputError(name_ + ": " + field + ": " + problem);
  }

  void Pose(const Eigen::Isometry3d& pose, const std::string& field,
            double max_translation_m = kMaxStateTranslationM) const {
    try {
      ValidatePose(pose, "");
    } catch (const InputError& error) {
      Fail(field, error.what());
    }
    const double length = pose.translation().norm();
    if (!(length <= max_translation_m)) {
      Fail(field, "translation is " + ShortestNumber(length) + " m long, more than the plausible " +
                      ShortestNumber(max_translation_m) + " m");
    }
  }

  template <typename Matrix>
  void SemiDefinite(const Matrix& matrix, const std::string& field) const {
    const double scale = std::max(matrix.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
    const double asymmetry = (matrix - matrix.transpose()).cwiseAbs().maxCoeff();
    if (!(asymmetry <= kSemiDefiniteTolerance * scale)) {
      Fail(field, "not symmetric (max |M - M^T| = " + ShortestNumber(asymmetry) + ")");
    }
    const Eigen::SelfAdjointEigenSolver<Matrix> solver(matrix, Eigen::EigenvaluesOnly);
    const double smallest = solver.eigenvalues().minCoeff();
    const double largest = solver.eigenvalues().cwiseAbs().maxCoeff();
    if (!(smallest >= -kSemiDefiniteTolerance * largest)) {
      Fail(field, "not positive semi-definite (eigenvalue " + ShortestNumber(smallest) + ")");
    }
  }

  void Station(const Keyframe& keyframe, const std::string& field) const {
    Pose(keyframe.station.fMe, field + ".fMe");
    Pose(keyframe.station.cMo, field + ".cMo");
  }

  void AtMost(std::int64_t value, std::int64_t limit, const std::string& field,
              const std::string& limit_name) const {
    if (value < 0) Fail(field, std::to_string(value) + " is negative");
    if (value > limit) {
      Fail(field, std::to_string(value) + " is more than " + limit_name + " (" +
                      std::to_string(limit) + ")");
    }
  }

 private:
  const std::string& name_;
};

void CheckSystem(const Checker& check, const calib::LinearSystem& system) {
  check.SemiDefinite(system.rotation_normal, "system.rotation_normal");
  check.SemiDefinite(system.translation_gram, "system.translation_gram");
  check.SemiDefinite(system.projected_translation_gram, "system.projected_translation_gram");
  check.SemiDefinite(system.rotation_noise_count, "system.rotation_noise_count");
  check.SemiDefinite(system.translation_noise_count, "system.translation_noise_count");
  check.SemiDefinite(system.projected_translation_noise_count,
                     "system.projected_translation_noise_count");
  Eigen::Matrix<double, 6, 6> moments;
  moments << system.camera_axis_moment, system.cross_axis_moment,
      system.cross_axis_moment.transpose(), system.robot_axis_moment;
  check.SemiDefinite(system.camera_axis_moment, "system.camera_axis_moment");
  check.SemiDefinite(system.robot_axis_moment, "system.robot_axis_moment");
  check.SemiDefinite(moments, "system.cross_axis_moment (with the axis moments)");
  if (system.motion_count < 0) {
    check.Fail("system.motion_count", std::to_string(system.motion_count) + " is negative");
  }
  const double motions = static_cast<double>(system.motion_count);
  if (!(system.motion_weight >= 0.0 && system.motion_weight <= motions * (1.0 + 1e-12))) {
    check.Fail("system.motion_weight",
               ShortestNumber(system.motion_weight) + " is not in 0..motion_count (" +
                   std::to_string(system.motion_count) + ")");
  }
}

void CheckKeyframes(const Checker& check, const calib::KeyframeState& state) {
  const calib::KeyframeCounts& counts = state.counts;
  const std::int64_t seen = counts.stations;
  if (seen < 0) check.Fail("keyframes.counts.stations", std::to_string(seen) + " is negative");
  check.AtMost(counts.restarts, seen, "keyframes.counts.restarts", "stations");
  // Each station has at most one of these outcomes (a first or pending keyframe has none).
  const std::pair<const char*, std::int64_t> outcomes[] = {
      {"accepted", counts.accepted},
      {"too_close", counts.too_close},
      {"rejected_angle", counts.rejected_angle},
      {"rejected_pitch", counts.rejected_pitch},
      {"replaced", counts.replaced}};
  std::int64_t judged = 0;
  for (const auto& [key, count] : outcomes) {
    check.AtMost(count, seen, std::string("keyframes.counts.") + key, "stations");
    judged += count;
  }
  check.AtMost(judged, seen, "keyframes.counts (accepted + too_close + rejected + replaced)",
               "stations");
  if (state.keyframe) {
    check.Station(*state.keyframe, "keyframes.keyframe");
    check.AtMost(state.keyframe->index, seen - 1, "keyframes.keyframe.index",
                 "the last station's index");
    if (seen > 0 && state.keyframe->time_s > state.last_time_s) {
      check.Fail("keyframes.keyframe.time_s", "later than last_time_s");
    }
  }
  if (state.pending) {
    check.Station(*state.pending, "keyframes.pending");
    check.AtMost(state.pending->index, seen - 1, "keyframes.pending.index",
                 "the last station's index");
    if (!state.keyframe || state.pending->index <= state.keyframe->index ||
        state.pending->time_s < state.keyframe->time_s) {
      check.Fail("keyframes.pending", "does not come after keyframes.keyframe");
    }
    if (state.pending->time_s > state.last_time_s) {
      check.Fail("keyframes.pending.time_s", "later than last_time_s");
    }
    if (state.pending->index <= std::numeric_limits<int>::max() &&
        (state.pending_motion.from != state.keyframe->index ||
         state.pending_motion.to != state.pending->index)) {
      check.Fail("keyframes.pending_motion", "is not the motion from the keyframe to the pending one");
    }
    check.Pose(state.pending_motion.A, "keyframes.pending_motion.A", 2.0 * kMaxStateTranslationM);
    check.Pose(state.pending_motion.B, "keyframes.pending_motion.B", 2.0 * kMaxStateTranslationM);
  }
}

void CheckWindow(const Checker& check, const calib::OnlineHandEyeState& state) {
  const calib::StationWindowState& window = state.window;
  const std::int64_t seen = state.keyframes.counts.stations;
  for (size_t k = 0; k < window.stations.size(); ++k) {
    const std::string field = "window.stations[" + std::to_string(k) + "]";
    check.Station(window.stations[k], field);
    check.AtMost(window.stations[k].index, seen, field + ".index", "the stations seen");
  }
  for (size_t k = 0; k < window.suspects.size(); ++k) {
    const std::string field = "window.suspects[" + std::to_string(k) + "]";
    check.Station(window.suspects[k], field);
    check.AtMost(window.suspects[k].index, seen, field + ".index", "the stations seen");
  }
  for (size_t k = 0; k < window.deferred.size(); ++k) {
    const std::string field = "window.deferred[" + std::to_string(k) + "]";
    check.Station(window.deferred[k], field);
    check.AtMost(window.deferred[k].index, seen, field + ".index", "the stations seen");
  }
  if (!window.prior.empty()) {
    check.Pose(window.prior.eMc, "window.prior.eMc");
    check.Pose(window.prior.fMo, "window.prior.fMo");
    check.SemiDefinite(window.prior.information, "window.prior.information");
  }
  if (!window.refinement.valid) return;
  const calib::WindowRefinement& refinement = window.refinement;
  check.AtMost(refinement.stations, state.options.window.capacity, "window.refinement.stations",
               "the window's capacity");
  check.Pose(refinement.eMc, "window.refinement.eMc");
  check.Pose(refinement.fMo, "window.refinement.fMo");
  check.SemiDefinite(refinement.eMc_covariance, "window.refinement.eMc_covariance");
  check.SemiDefinite(refinement.noise_covariance, "window.refinement.noise_covariance");
  check.SemiDefinite(refinement.drift_covariance, "window.refinement.drift_covariance");
  if (refinement.drifting && !window.drifting) {
    check.Fail("window.refinement.drifting", "a drift refinement of a window not drifting");
  }
  if (refinement.drift_rate.tail<3>().norm() > kMaxDriftRotationRadPerS ||
      refinement.drift_rate.head<3>().norm() > kMaxDriftTranslationMPerS) {
    check.Fail("window.refinement.drift_rate",
               "faster than a creeping mount (" + ShortestNumber(kMaxDriftRotationRadPerS) +
                   " rad/s, " + ShortestNumber(kMaxDriftTranslationMPerS) + " m/s)");
  }
  if (state.keyframes.counts.stations > 0 && refinement.time_s > state.keyframes.last_time_s) {
    check.Fail("window.refinement.time_s", "later than keyframes.last_time_s");
  }
}

}  // namespace

void CheckOnlineHandEyePlausible(const calib::OnlineHandEyeState& state, const std::string& name) {
  const Checker check(name);
  CheckSystem(check, state.system);
  CheckKeyframes(check, state.keyframes);
  CheckWindow(check, state);
}

}  // namespace eyeloop::io
