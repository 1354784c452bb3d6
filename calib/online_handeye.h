// Online hand-eye recalibration: the linear method of Andreff et al. (RR-3507, 3.13, 3.14,
// 4.3, 4.4)
// updated one motion at a time, for a servo that keeps calibrating while it works (RR-3507 1.5 and
// 3.6.2: a few large motions, then small, exponentially decaying ones).
//
// Each motion updates the constant-size sums of linear_system.h (constant cost and memory per
// update, whatever came before); Solve runs the batch method's own solve on them, so without
// forgetting the updater equals SolveLinear on the same motions. With forgetting a changed eMc
// (a camera knocked on its mount) is tracked:
//  - exponential: every sum times beta before each motion; an old motion weighs beta^age;
//  - directional (default): forget only along the directions the new motion re-excites, so a
//    servo turning about one axis keeps what it knew of the others, and a stationary servo
//    (no keyframe, so no motion) forgets nothing.
// AddStation picks the motions (keyframes.h): only pairs large against the pose noise, gated by
// the rigidity invariants.
//
// Solve gives the batch verdict (full / translation_up_to_line / rotation_only / unobservable),
// a first-order covariance (LinearUncertainty), and whether the estimate is determined well
// enough to be used.
//
// Frames as in station.h and kronecker.h: motions A = cMo_i * inv(cMo_j), B = inv(fMe_i) *
// fMe_j; the estimate is eMc. Units: metres, radians, seconds.
//
// The state (sums, counts, recent invariant residuals, keyframes, station window, options) is
// a plain value, OnlineHandEyeState, so that a restarted servo continues exactly where it
// stopped; io/online_handeye_state.h saves it to a file and reads it back. The change
// detector's two seconds of stations are not saved: they refill after a restart.
#pragma once

#include "calib/change_detector.h"
#include "calib/handeye_estimate.h"
#include "calib/keyframes.h"
#include "calib/kronecker.h"
#include "calib/linear_system.h"
#include "calib/station.h"
#include "calib/station_window.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace eyeloop::calib {

enum class Forgetting {
  kNone,         ///< every motion counts for ever: equals SolveLinear on the same motions
  kExponential,  ///< every sum times forgetting_factor before each motion
  kDirectional,  ///< forget only along what each new motion re-excites (Kulhavy)
};

/// "none", "exponential", "directional".
std::string ToString(Forgetting forgetting);

struct OnlineOptions {
  LinearOptions linear;
  Forgetting forgetting = Forgetting::kDirectional;
  /// beta in (0, 1]: the memory is about 1 / (1 - beta) motions (50 for 0.98) along the
  /// directions the motions keep exciting.
  double forgetting_factor = 0.98;
  /// The noise floor of the verdict comes from the rigidity invariants of the last this many
  /// motions (the batch method uses all of its motions: the two agree while the updater has seen
  /// no more than this many).
  int noise_window = 256;
  /// Keyframe selection and invariant gating for AddStation. check_pitch is ignored (off) when
  /// the camera translations are known only up to scale.
  KeyframeOptions keyframes;
  /// The maximum-likelihood stage over a window of keyframe stations (station_window.h); off
  /// (capacity 0) with per-motion scales, which share no scene.
  StationWindowOptions window;
  /// The change-point test over the last stations (change_detector.h), which finds a knocked
  /// camera at any moment, before the window has a settled estimate too. Metric camera
  /// translations only (off otherwise).
  bool detect_changes = true;
  ChangeDetectorOptions change;
  /// An estimate is usable when its one-sigma bounds (LinearUncertainty, or the refinement's)
  /// are within these.
  double max_rotation_sigma_rad = 0.005;
  double max_translation_sigma_m = 0.002;
};

/// What the updater knows now.
struct OnlineEstimate {
  /// As SolveLinear reports it (verdict, eMc, free axis, scale, message), with the algebraic
  /// residuals of LinearSolution, `covariance` set from `uncertainty` when the verdict is full
  /// or translation_up_to_line, and no per-motion `scales`.
  HandEyeEstimate estimate;
  LinearUncertainty uncertainty;
  /// Excitation: the ratio of the weakest eigenvalue that must be determined to its floor, for
  /// the rotation system (the second smallest of M) and the translation system (the smallest).
  /// Above 1 the direction counts as determined; 0 when there is nothing to judge.
  double rotation_excitation = 0.0;
  double translation_excitation = 0.0;
  /// The invariant noise of the recent motions (rad) the floors were computed with.
  double rotation_noise_rad = 0.0;
  /// motion_weight: the motions counted, forgotten ones in part.
  double effective_motion_count = 0.0;
  /// The estimate may be used: the verdict determines it, the one-sigma bound is within
  /// max_rotation_sigma_rad (rotation) and also max_translation_sigma_m (translation), and the
  /// window does not find the mount drifting (the linear method takes it as fixed).
  bool rotation_usable = false;
  bool translation_usable = false;
  /// The maximum-likelihood estimate over the window of keyframe stations, when the window has
  /// run; usable when it is valid, the linear verdict is full, and its one-sigma bounds are
  /// within max_rotation_sigma_rad and max_translation_sigma_m.
  WindowRefinement refined;
  bool refined_usable = false;

  /// What a servo should use: the refined eMc when usable, else the linear one when usable.
  bool usable() const { return refined_usable || (rotation_usable && translation_usable); }
  const Eigen::Isometry3d& eMc() const { return refined_usable ? refined.eMc : estimate.eMc; }
  /// That eMc at `time_s`: moved by the refinement's drift when it models one (extrapolated
  /// from its newest station: meant for the second or so until the next refinement).
  Eigen::Isometry3d EMcAt(double time_s) const {
    return refined_usable ? refined.HandEyeAt(time_s) : estimate.eMc;
  }
  /// The eMc drifts (the refinement models a creeping mount and is used).
  bool drifting() const { return refined_usable && refined.drifting; }
  /// The one-sigma bounds of that eMc (rad, m): the refinement's when usable, else the linear
  /// ones (infinity when not determined).
  double RotationSigma() const {
    return refined_usable ? refined.RotationSigma() : uncertainty.rotation_sigma_rad;
  }
  double TranslationSigma() const {
    return refined_usable ? refined.TranslationSigma() : uncertainty.translation_sigma_m;
  }
};

/// What AddStation did with a station.
struct StationResult {
  /// The window's judgement (kConsistent when the window is off). A suspect station is held
  /// back: the keyframe selector does not see it (`keyframe` is then a default kFirst).
  /// kChanged also when the change detector found a knock (`change`).
  WindowEvent window = WindowEvent::kConsistent;
  /// The knock the change detector confirmed with this station, if any.
  std::optional<DetectedChange> change;
  /// The window refined its estimate with this station (a keyframe, or refine_after_absorbed
  /// stations since the last refinement).
  bool refined = false;
  KeyframeResult keyframe;
};

/// The whole state of an OnlineHandEye (what a saved state file holds).
struct OnlineHandEyeState {
  OnlineOptions options;
  LinearSystem system;
  std::vector<double> invariant_residuals;  ///< rad, oldest first, at most options.noise_window
  KeyframeState keyframes;
  StationWindowState window;
};

class OnlineHandEye {
 public:
  /// @throws InputError for options out of range ("OnlineOptions: forgetting_factor 1.5 is not
  /// in (0, 1]", a non-positive determinacy_factor, noise_window < 1, bad KeyframeOptions).
  explicit OnlineHandEye(const OnlineOptions& options = {});

  /// One motion (see station.h for A and B), forgetting first. Constant time, no allocation.
  /// @throws InputError when A or B fails ValidatePose ("motion 12 A: ...", 0-based count).
  void AddMotion(const Motion& motion);

  /// One measured station at time `time_s`: tested by the change detector (change_detector.h)
  /// and judged by the window (station_window.h: a suspect is held back); then keyframe
  /// selection and gating, and AddMotion for an accepted motion, whose two stations also go to
  /// the window, which is then refined (cost bounded by the window's capacity). When either
  /// finds a changed eMc, the linear sums and the keyframes restart, and the window keeps only
  /// the stations of the new mount: nothing measured with the old mount is mixed with the new.
  /// @throws InputError as KeyframeSelector::Observe.
  StationResult AddStation(const Station& station, double time_s);

  /// The eMc the change detector starts its fits from while the updater has no estimate of its
  /// own (a servo's initial eMc).
  void SetPriorHandEye(const Eigen::Isometry3d& eMc);

  /// The estimate from everything added so far. Constant time (the refinement is the one the
  /// last accepted station ran).
  OnlineEstimate Solve() const;

  /// Everything the updater holds, as plain values.
  OnlineHandEyeState state() const;

  /// An updater continuing from `state`, with the options it holds.
  /// @throws InputError for invalid options (as the constructor), more invariant residuals
  /// than noise_window, or a window state the options cannot hold.
  static OnlineHandEye FromState(const OnlineHandEyeState& state);
  /// The same, insisting that the state was made with `expected`'s scale model, forgetting,
  /// forgetting factor and window sizes (what the saved sums and buffers mean); the other
  /// options (thresholds) are taken from `expected`.
  /// @throws InputError as FromState, or "saved with forgetting_factor 0.98, expected 0.95".
  static OnlineHandEye Resume(const OnlineHandEyeState& saved, const OnlineOptions& expected);

  const OnlineOptions& options() const { return options_; }
  const LinearSystem& system() const { return system_; }
  const KeyframeSelector& keyframes() const { return keyframes_; }
  const StationWindow& window() const { return window_; }
  const ChangeDetector& change_detector() const { return detector_; }
  /// Every change the detector confirmed, oldest first (the window's changes() counts these and
  /// the ones its own test found).
  const std::vector<DetectedChange>& detected_changes() const { return detected_changes_; }
  /// Motions added (through AddMotion or AddStation).
  std::int64_t motion_count() const { return system_.motion_count; }
  /// The invariant noise of the recent motions (rad): RotationNoiseFromInvariants over them.
  double RotationNoise() const;

 private:
  bool DetectsChanges() const;
  void Restart();  // the linear sums and the keyframes, after a changed eMc
  // The detector's start from the updater's own estimate: the window's refinement when valid,
  // else `linear` when its verdict is full; unchanged otherwise.
  void KeepOwnEstimate(const HandEyeEstimate& linear);

  OnlineOptions options_;
  LinearSystem system_;
  RecentValues invariant_residuals_;
  KeyframeSelector keyframes_;
  StationWindow window_;
  // Not part of OnlineHandEyeState: a restarted updater refills it within a second.
  ChangeDetector detector_;
  // The detector's starting point: the updater's own latest estimate, else the caller's prior.
  std::optional<Eigen::Isometry3d> own_eMc_;
  std::optional<Eigen::Isometry3d> prior_eMc_;
  std::vector<DetectedChange> detected_changes_;
};

}  // namespace eyeloop::calib
