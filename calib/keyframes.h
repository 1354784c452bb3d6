// Which motion pairs an online hand-eye calibration should use, and which it should refuse.
//
// Near convergence a servo's successive frames barely move: their relative motion is mostly pose
// noise, and RR-3507 (1.5 and 3.6.2) shows small motions are useful only while they
// stay large against it. KeyframeSelector keeps the last keyframe station (fMe, cMo, time) and
// takes a new station as the next keyframe only when the motion to it is large against the pose
// noise, so the motions chain keyframe to keyframe (PairSelection::kConsecutive between
// keyframes, as one scale per motion needs).
//
// Each candidate motion is gated by the rigidity invariants of AX = XB (RR-3507 3.2.2): A and B are
// conjugate, so
//   angle(R_A) = angle(R_B)                  (rotation angle)
//   n_A . t_A = n_B . t_B                    (screw pitch: translation along the rotation axis;
//                                             n_A . (I - R_A) cte = 0 since R_A^T n_A = n_A).
// A wrong detection breaks them. The noise of each difference comes from a first-order model of
// the configured pose noise, times a robust scale estimated from the recent candidates (so a
// model that is too optimistic does not reject everything); a candidate beyond `gate_sigmas` of
// it is rejected and counted.
//
// The invariants are necessary, not sufficient: a wrong detection can happen to keep them (a
// planar target's pose flip sometimes does). A new keyframe is therefore only pending until the
// next keyframe confirms it: the motion into it is emitted when the motion out of it passes the
// gate too. When the motions out of a pending keyframe to two stations in a row fail but the
// motions from the confirmed keyframe to them pass, the pending keyframe was the wrong one: it
// is dropped and the second station takes its place. The cost is one keyframe of latency.
//
// Motions follow station.h: A = cMo_keyframe * inv(cMo_new), B = inv(fMe_keyframe) * fMe_new.
// Units: metres, radians, seconds.
#pragma once

#include "calib/station.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace eyeloop::calib {

/// The most recent values, at most `capacity` of them, in constant memory (a ring): pushing
/// past the capacity drops the oldest.
class RecentValues {
 public:
  /// @throws InputError when capacity < 1.
  explicit RecentValues(int capacity);
  void Push(double value);
  int size() const { return size_; }
  int capacity() const { return static_cast<int>(values_.size()); }
  /// The values, oldest first.
  std::vector<double> InOrder() const;

 private:
  std::vector<double> values_;
  int next_ = 0;
  int size_ = 0;
};

/// sqrt(lower median of v^2 / 0.455): a robust standard deviation of zero-mean values (the
/// estimator of RotationNoiseFromInvariants). Zero when empty.
double RobustSigma(std::vector<double> values);

struct KeyframeOptions {
  /// A candidate is a keyframe when the robot rotated at least this much or moved at least
  /// this far since the last keyframe (and, in both cases, at least min_motion_to_noise times the
  /// noise of that quantity).
  double min_rotation_rad = 0.05;
  double min_translation_m = 0.02;
  double min_motion_to_noise = 20.0;
  /// Pose noise, one standard deviation per axis, of one measured pose: the camera's cMo
  /// (rotation in rad, translation in m) and the robot's fMe.
  double camera_rotation_noise_rad = 1e-3;
  double camera_translation_noise_m = 1e-3;
  double robot_rotation_noise_rad = 1e-4;
  double robot_translation_noise_m = 1e-4;
  /// Reject a candidate whose invariant difference exceeds this many standard deviations.
  double gate_sigmas = 4.0;
  /// Gate on the screw pitch too. Needs metric camera translations (off for a camera known up
  /// to scale) and a rotation axis defined well enough: checked only when both angles lie in
  /// [min_pitch_angle_rad, pi - min_pitch_angle_rad].
  bool check_pitch = true;
  double min_pitch_angle_rad = 0.05;
  /// Number of recent normalised invariant differences the robust noise scale is taken from.
  int noise_window = 64;
  /// After this many rejections in a row the keyframe itself is suspect (a wrong detection, or
  /// the target moved): the keyframe restarts at the current station.
  int max_consecutive_rejections = 10;
  /// A keyframe older than this restarts at the current station (0: never).
  double max_keyframe_age_s = 0.0;
};

/// What Observe did with a station.
enum class KeyframeDecision {
  kFirst,          ///< no keyframe yet: the station became the keyframe
  kTooClose,       ///< the motion from the last keyframe is too small: station dropped
  kPending,        ///< passed the gate: the station is the new (pending) keyframe
  kAccepted,       ///< passed the gate and confirmed the pending keyframe: its motion is emitted,
                   ///< the station is the new pending keyframe
  kReplaced,       ///< the pending keyframe failed against this station and the one before while
                   ///< the confirmed one passed: it was dropped, this station is pending instead
  kRejectedAngle,  ///< angle(R_A) != angle(R_B) beyond the gate: station dropped
  kRejectedPitch,  ///< n_A . t_A != n_B . t_B beyond the gate: station dropped
  kRestarted,      ///< the keyframe was too old: the station is the new keyframe, no motion
};

/// "first", "too_close", "pending", "accepted", "replaced", "rejected_angle",
/// "rejected_pitch", "restarted".
std::string ToString(KeyframeDecision decision);

struct KeyframeResult {
  KeyframeDecision decision = KeyframeDecision::kFirst;
  /// For kAccepted: the motion into the keyframe just confirmed (from/to are station indices in
  /// observation order, 0-based).
  std::optional<Motion> motion;
  /// The candidate's (from the last keyframe, pending or not, to this station) invariant
  /// differences, angle(R_A) - angle(R_B) (rad) and n_A . t_A - n_B . t_B (m), and the standard
  /// deviations the gate used (the pitch ones zero when the pitch was not checked). Zero for
  /// kFirst, kTooClose and kRestarted.
  double angle_difference_rad = 0.0;
  double angle_sigma_rad = 0.0;
  double pitch_difference_m = 0.0;
  double pitch_sigma_m = 0.0;
  /// The keyframe moved to this station after too many rejections in a row.
  bool keyframe_restarted = false;
};

struct KeyframeCounts {
  std::int64_t stations = 0;
  std::int64_t accepted = 0;  ///< motions emitted
  std::int64_t too_close = 0;
  std::int64_t rejected_angle = 0;  ///< stations rejected by the angle invariant
  std::int64_t rejected_pitch = 0;  ///< stations rejected by the pitch invariant
  std::int64_t replaced = 0;        ///< pending keyframes found wrong and dropped
  std::int64_t restarts = 0;        ///< keyframe restarts (age or consecutive rejections)
};

/// A keyframe station and when it was observed.
struct Keyframe {
  Station station;
  double time_s = 0.0;
  std::int64_t index = 0;  ///< in observation order, 0-based
};

/// Everything a KeyframeSelector holds besides its options (for saving and restoring).
struct KeyframeState {
  std::optional<Keyframe> keyframe;  ///< the last confirmed keyframe
  std::optional<Keyframe> pending;   ///< the keyframe awaiting confirmation
  Motion pending_motion;             ///< keyframe -> pending (meaningful with `pending`)
  double last_time_s = 0.0;          ///< time of the last station observed (when stations > 0)
  int consecutive_rejections = 0;
  /// Stations in a row that failed against the pending keyframe and passed against the
  /// confirmed one.
  int pending_failures = 0;
  KeyframeCounts counts;
  std::vector<double> normalized_differences;  ///< recent ones, oldest first
};

class KeyframeSelector {
 public:
  /// @throws InputError for options out of range (negative thresholds or noise, gate_sigmas or
  /// noise_window or max_consecutive_rejections < 1).
  explicit KeyframeSelector(const KeyframeOptions& options = {});
  /// Continues from a saved state. @throws InputError as above, or when the state has more
  /// normalized differences than noise_window.
  KeyframeSelector(const KeyframeOptions& options, const KeyframeState& state);

  /// One station measured at `time_s`. Constant time and memory.
  /// @throws InputError for a pose failing ValidatePose (core/pose.h; "station 12 fMe: ..."),
  /// a non-finite time, or a time earlier than the previous station's.
  KeyframeResult Observe(const Station& station, double time_s);

  /// Drops the keyframe and the pending one, so that the next station is a first keyframe: the
  /// stations before a changed eMc must not make motions with those after. The counts are kept;
  /// the noise scale restarts at 1 (the recent differences spanned the change).
  void Forget();

  KeyframeState state() const;
  const KeyframeCounts& counts() const { return counts_; }
  /// The time of the last station observed (s); none before the first.
  std::optional<double> LastTime() const {
    return counts_.stations > 0 ? std::optional<double>(last_time_s_) : std::nullopt;
  }
  const KeyframeOptions& options() const { return options_; }
  /// The last confirmed keyframe, and the pending one.
  const std::optional<Keyframe>& keyframe() const { return keyframe_; }
  const std::optional<Keyframe>& pending() const { return pending_; }
  /// The factor (>= 1) by which the recent candidates say the modelled noise is too small.
  double noise_scale() const;

 private:
  // The invariants of a candidate motion, judged with the scale from before it.
  struct Judgement {
    bool far_enough = false;
    bool angle_ok = true, pitch_ok = true;
    bool pitch_checked = false;
    double angle_z = 0.0, pitch_z = 0.0;
  };
  Judgement Judge(const Motion& motion, const Station& to, double scale,
                  KeyframeResult* result) const;
  void Restart(const Keyframe& station);

  KeyframeOptions options_;
  std::optional<Keyframe> keyframe_;
  std::optional<Keyframe> pending_;
  Motion pending_motion_;
  double last_time_s_ = 0.0;
  int consecutive_rejections_ = 0;
  int pending_failures_ = 0;
  KeyframeCounts counts_;
  RecentValues normalized_differences_;
};

}  // namespace eyeloop::calib
