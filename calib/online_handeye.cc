#include "calib/online_handeye.h"

#include "core/input_error.h"
#include "core/pose.h"
#include "core/rotation.h"
#include "core/text.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <optional>
#include <utility>

namespace eyeloop::calib {
namespace {


void ValidateOptions(const OnlineOptions& options) {
  const auto fail = [](const std::string& message) {
    throw InputError("OnlineOptions: " + message);
  };
  if (!(options.forgetting_factor > 0.0 && options.forgetting_factor <= 1.0)) {
    fail("forgetting_factor " + ShortestNumber(options.forgetting_factor) + " is not in (0, 1]");
  }
  if (!(std::isfinite(options.linear.determinacy_factor) &&
        options.linear.determinacy_factor > 0.0)) {
    fail("linear.determinacy_factor " + ShortestNumber(options.linear.determinacy_factor) + " is not > 0");
  }
  if (options.noise_window < 1) {
    fail("noise_window " + std::to_string(options.noise_window) + " is not >= 1");
  }
  if (!(options.max_rotation_sigma_rad >= 0.0) || !(options.max_translation_sigma_m >= 0.0)) {
    fail("max_rotation_sigma_rad and max_translation_sigma_m must be >= 0");
  }
}

StationWindow WindowFor(const OnlineOptions& options, const StationWindowState* state = nullptr) {
  StationWindowOptions window = options.window;
  // Per-motion scales share no scene: there is no fixed target to refine against.
  if (options.linear.scale == ScaleModel::kPerMotion) window.capacity = 0;
  // The change detector decides changes when it runs: the window's test against its refined
  // model, whose covariance can be too confident far from the stations it was fitted on, only
  // holds back single wrong detections.
  if (options.detect_changes && options.linear.scale == ScaleModel::kMetric) {
    window.restart_on_change = false;
  }
  const bool estimate_scale = options.linear.scale == ScaleModel::kCommon;
  if (state == nullptr) return StationWindow(window, estimate_scale);
  return StationWindow(window, estimate_scale, *state);
}

KeyframeOptions KeyframeOptionsFor(const OnlineOptions& options) {
  KeyframeOptions keyframes = options.keyframes;
  // n_A . t_A is comparable with n_B . t_B only for metric camera translations.
  if (options.linear.scale != ScaleModel::kMetric) keyframes.check_pitch = false;
  return keyframes;
}

// A cheap check first, so that the common case builds no message (and allocates nothing).
bool LooksRigid(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix4d& matrix = pose.matrix();
  if (!matrix.allFinite() || matrix.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) return false;
  const Eigen::Matrix3d R = matrix.topLeftCorner<3, 3>();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <=
             kRotationTolerance &&
         R.determinant() > 0.0;
}

void ValidateMotionPose(const Eigen::Isometry3d& pose, std::int64_t index, const char* which) {
  if (LooksRigid(pose)) return;
  const std::string where = "motion " + std::to_string(index) + " " + which;
  ValidatePose(pose, where);
  throw InputError(where + ": not a rigid transform");
}


}  // namespace

std::string ToString(Forgetting forgetting) {
  switch (forgetting) {
    case Forgetting::kNone:
      return "none";
    case Forgetting::kExponential:
      return "exponential";
    case Forgetting::kDirectional:
      return "directional";
  }
  return "none";
}

OnlineHandEye::OnlineHandEye(const OnlineOptions& options)
    : options_(options),
      invariant_residuals_((ValidateOptions(options), options.noise_window)),
      keyframes_(KeyframeOptionsFor(options)),
      window_(WindowFor(options)),
      detector_(options.change) {}

void OnlineHandEye::SetPriorHandEye(const Eigen::Isometry3d& eMc) {
  ValidatePose(eMc, "prior eMc");
  prior_eMc_ = eMc;
}

void OnlineHandEye::KeepOwnEstimate(const HandEyeEstimate& linear) {
  if (window_.refinement().valid) {
    own_eMc_ = window_.refinement().eMc;
  } else if (linear.observability == Observability::kFull) {
    own_eMc_ = linear.eMc;
  }
}

bool OnlineHandEye::DetectsChanges() const {
  return options_.detect_changes && options_.linear.scale == ScaleModel::kMetric;
}

void OnlineHandEye::Restart() {
  system_ = LinearSystem{};
  keyframes_.Forget();
}

void OnlineHandEye::AddMotion(const Motion& motion) {
  ValidateMotionPose(motion.A, system_.motion_count, "A");
  ValidateMotionPose(motion.B, system_.motion_count, "B");
  invariant_residuals_.Push(RotationAngle(motion.A.linear()) - RotationAngle(motion.B.linear()));
  const double beta = options_.forgetting_factor;
  switch (options_.forgetting) {
    case Forgetting::kNone:
      break;
    case Forgetting::kExponential:
      ForgetExponentially(beta, &system_);
      break;
    case Forgetting::kDirectional:
      ForgetDirectionally(motion, beta, &system_);
      break;
  }
  calib::AddMotion(motion, &system_);
}

StationResult OnlineHandEye::AddStation(const Station& station, double time_s) {
  // Checked before the window judges it, as Observe would (a non-finite pose is no suspect).
  if (!LooksRigid(station.fMe) || !LooksRigid(station.cMo) || !std::isfinite(time_s)) {
    const std::string where = "station " + std::to_string(keyframes_.counts().stations);
    ValidatePose(station.fMe, where + " fMe");
    ValidatePose(station.cMo, where + " cMo");
    if (!std::isfinite(time_s)) throw InputError(where + ": time is not finite");
  }
  StationResult result;
  // A held-back station takes the index the keyframe selector would give the next one; the
  // station that confirms a change is then the same index in the window and as a keyframe.
  const std::int64_t index = keyframes_.counts().stations;
  if (const std::optional<Eigen::Isometry3d>& start = own_eMc_ ? own_eMc_ : prior_eMc_;
      DetectsChanges() && start) {
    const WindowRefinement& refined = window_.refinement();
    result.change =
        detector_.Add(station, index, time_s, *start,
                      window_.drifting() && refined.valid ? refined.drift_rate
                                                          : Eigen::Matrix<double, 6, 1>::Zero());
  }
  if (result.change) {
    // The sums and the keyframes describe the old mount: both restart with this station; the
    // window keeps the keyframes of the new mount.
    window_.RestartFrom(result.change->first_index);
    detected_changes_.push_back(*result.change);
    result.window = WindowEvent::kChanged;
    Restart();
  } else {
    result.window = window_.Judge(Keyframe{station, time_s, index});
    if (result.window == WindowEvent::kSuspect) return result;
    if (result.window == WindowEvent::kChanged) {
      Restart();
      detector_.Clear();
    }
  }
  const std::optional<Keyframe> from = keyframes_.keyframe();
  result.keyframe = keyframes_.Observe(station, time_s);
  if (result.keyframe.decision == KeyframeDecision::kTooClose) {
    // Consistent, and no keyframe: its information goes into the window's prior.
    window_.Absorb(Keyframe{station, time_s, index});
    if (window_.refinement().valid &&
        window_.absorbed_since_refine() >= options_.window.refine_after_absorbed) {
      window_.Refine(window_.refinement().eMc, window_.refinement().scale);
      result.refined = true;
      if (window_.refinement().valid) own_eMc_ = window_.refinement().eMc;
    }
  }
  if (!result.keyframe.motion) return result;
  AddMotion(*result.keyframe.motion);
  if (!window_.enabled()) return result;
  // The motion's two stations: the keyframe it starts from (unless the window has it from the
  // motion before) and the one it just confirmed.
  if (from && !window_.Contains(from->index)) window_.Add(*from);
  if (!window_.Contains(keyframes_.keyframe()->index)) window_.Add(*keyframes_.keyframe());
  const OnlineEstimate linear = Solve();
  if (window_.refinement().valid || linear.estimate.observability == Observability::kFull) {
    window_.Refine(linear.estimate.eMc, linear.estimate.scale.value_or(1.0));
    result.refined = true;
  }
  KeepOwnEstimate(linear.estimate);
  return result;
}

double OnlineHandEye::RotationNoise() const {
  return RotationNoiseFromInvariantResiduals(invariant_residuals_.InOrder());
}

OnlineEstimate OnlineHandEye::Solve() const {
  OnlineEstimate result;
  result.rotation_noise_rad = RotationNoise();
  result.effective_motion_count = system_.motion_weight;
  const LinearSolution solution =
      SolveLinearSystem(system_, result.rotation_noise_rad, options_.linear);
  result.estimate = solution.estimate;
  result.uncertainty = UncertaintyOfLinearSolution(system_, solution, options_.linear);
  HandEyeEstimate& estimate = result.estimate;
  if (estimate.observability == Observability::kFull ||
      estimate.observability == Observability::kTranslationUpToLine) {
    estimate.covariance = result.uncertainty.covariance;
  }
  if (system_.motion_count > 0 && solution.rotation_floors(1) > 0.0) {
    result.rotation_excitation = solution.rotation_eigenvalues(1) / solution.rotation_floors(1);
  }
  if (solution.rotation_source != RotationSource::kNone && solution.translation_floors(0) > 0.0) {
    result.translation_excitation =
        solution.translation_eigenvalues(0) / solution.translation_floors(0);
  }
  result.rotation_usable = estimate.IsRotationUsable() &&
                           result.uncertainty.rotation_sigma_rad <= options_.max_rotation_sigma_rad;
  result.translation_usable =
      result.rotation_usable && estimate.IsTranslationUsable() &&
      result.uncertainty.translation_sigma_m <= options_.max_translation_sigma_m;
  if (window_.drifting()) {
    // The linear sums hold motions of every mount the drift went through: their bounds do not
    // say how far the mount has moved since.
    result.rotation_usable = false;
    result.translation_usable = false;
  }
  result.refined = window_.refinement();
  result.refined_usable = result.refined.valid && estimate.observability == Observability::kFull &&
                          result.refined.RotationSigma() <= options_.max_rotation_sigma_rad &&
                          result.refined.TranslationSigma() <= options_.max_translation_sigma_m;
  return result;
}

OnlineHandEyeState OnlineHandEye::state() const {
  OnlineHandEyeState state;
  state.options = options_;
  state.system = system_;
  state.invariant_residuals = invariant_residuals_.InOrder();
  state.keyframes = keyframes_.state();
  state.window = window_.state();
  return state;
}

OnlineHandEye OnlineHandEye::FromState(const OnlineHandEyeState& state) {
  OnlineHandEye updater(state.options);
  updater.system_ = state.system;
  if (state.invariant_residuals.size() > static_cast<size_t>(state.options.noise_window)) {
    throw InputError("invariant_residuals: " + std::to_string(state.invariant_residuals.size()) +
                     " values, more than noise_window " +
                     std::to_string(state.options.noise_window));
  }
  for (const double residual : state.invariant_residuals) {
    updater.invariant_residuals_.Push(residual);
  }
  updater.keyframes_ = KeyframeSelector(KeyframeOptionsFor(state.options), state.keyframes);
  updater.window_ = WindowFor(state.options, &state.window);
  updater.KeepOwnEstimate(updater.Solve().estimate);
  return updater;
}

OnlineHandEye OnlineHandEye::Resume(const OnlineHandEyeState& saved,
                                    const OnlineOptions& expected) {
  const OnlineOptions& was = saved.options;
  const auto mismatch = [](const std::string& field, const std::string& saved_value,
                           const std::string& wanted) {
    throw InputError("saved with " + field + " " + saved_value + ", expected " + wanted);
  };
  if (was.linear.scale != expected.linear.scale) {
    mismatch("scale", ToString(was.linear.scale), ToString(expected.linear.scale));
  }
  if (was.forgetting != expected.forgetting) {
    mismatch("forgetting", ToString(was.forgetting), ToString(expected.forgetting));
  }
  if (was.forgetting_factor != expected.forgetting_factor) {
    mismatch("forgetting_factor", ShortestNumber(was.forgetting_factor),
             ShortestNumber(expected.forgetting_factor));
  }
  if (was.noise_window != expected.noise_window) {
    mismatch("noise_window", std::to_string(was.noise_window),
             std::to_string(expected.noise_window));
  }
  if (was.keyframes.noise_window != expected.keyframes.noise_window) {
    mismatch("keyframes.noise_window", std::to_string(was.keyframes.noise_window),
             std::to_string(expected.keyframes.noise_window));
  }
  if (was.window.capacity != expected.window.capacity) {
    mismatch("window.capacity", std::to_string(was.window.capacity),
             std::to_string(expected.window.capacity));
  }
  OnlineHandEyeState resumed = saved;
  resumed.options = expected;
  return FromState(resumed);
}

}  // namespace eyeloop::calib
