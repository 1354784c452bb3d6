#include "calib/keyframes.h"

#include "calib/kronecker.h"
#include "core/input_error.h"
#include "core/pose.h"
#include "core/rotation.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <utility>

namespace eyeloop::calib {
namespace {

// Fewer recent differences than this say too little about the noise: the scale stays 1.
constexpr int kMinimumDifferencesForScale = 8;
// Standard deviations are kept above this, so that exact data do not divide by zero.
constexpr double kSmallestSigma = 1e-12;

// The shortest form that reads back to the same double (0.98, not 0.97999999999999998).
std::string Number(double value) {
  char buffer[32];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

void Require(bool condition, const std::string& message) {
  if (!condition) throw InputError("KeyframeOptions: " + message);
}

void ValidateOptions(const KeyframeOptions& options) {
  const auto non_negative = [](double value) { return std::isfinite(value) && value >= 0.0; };
  Require(non_negative(options.min_rotation_rad), "min_rotation_rad must be >= 0");
  Require(non_negative(options.min_translation_m), "min_translation_m must be >= 0");
  Require(non_negative(options.min_motion_to_noise), "min_motion_to_noise must be >= 0");
  Require(non_negative(options.camera_rotation_noise_rad),
          "camera_rotation_noise_rad must be >= 0");
  Require(non_negative(options.camera_translation_noise_m),
          "camera_translation_noise_m must be >= 0");
  Require(non_negative(options.robot_rotation_noise_rad), "robot_rotation_noise_rad must be >= 0");
  Require(non_negative(options.robot_translation_noise_m),
          "robot_translation_noise_m must be >= 0");
  Require(std::isfinite(options.gate_sigmas) && options.gate_sigmas > 0.0,
          "gate_sigmas must be > 0");
  Require(non_negative(options.min_pitch_angle_rad) && options.min_pitch_angle_rad < M_PI / 2,
          "min_pitch_angle_rad must be in [0, pi/2)");
  Require(options.noise_window >= 1, "noise_window must be >= 1");
  Require(options.max_consecutive_rejections >= 1, "max_consecutive_rejections must be >= 1");
  Require(non_negative(options.max_keyframe_age_s), "max_keyframe_age_s must be >= 0");
}

}  // namespace

RecentValues::RecentValues(int capacity) {
  if (capacity < 1) throw InputError("RecentValues: capacity must be >= 1");
  values_.assign(static_cast<size_t>(capacity), 0.0);
}

void RecentValues::Push(double value) {
  values_[static_cast<size_t>(next_)] = value;
  next_ = (next_ + 1) % capacity();
  size_ = std::min(size_ + 1, capacity());
}

std::vector<double> RecentValues::InOrder() const {
  std::vector<double> ordered;
  ordered.reserve(static_cast<size_t>(size_));
  const int oldest = (next_ - size_ + capacity()) % capacity();
  for (int k = 0; k < size_; ++k) ordered.push_back(values_[(oldest + k) % capacity()]);
  return ordered;
}

double RobustSigma(std::vector<double> values) {
  // The estimator is the one of the linear method's noise floor.
  return RotationNoiseFromInvariantResiduals(std::move(values));
}

std::string ToString(KeyframeDecision decision) {
  switch (decision) {
    case KeyframeDecision::kFirst:
      return "first";
    case KeyframeDecision::kTooClose:
      return "too_close";
    case KeyframeDecision::kPending:
      return "pending";
    case KeyframeDecision::kAccepted:
      return "accepted";
    case KeyframeDecision::kReplaced:
      return "replaced";
    case KeyframeDecision::kRejectedAngle:
      return "rejected_angle";
    case KeyframeDecision::kRejectedPitch:
      return "rejected_pitch";
    case KeyframeDecision::kRestarted:
      return "restarted";
  }
  return "unknown";
}

KeyframeSelector::KeyframeSelector(const KeyframeOptions& options)
    : options_(options), normalized_differences_(std::max(1, options.noise_window)) {
  ValidateOptions(options_);
}

KeyframeSelector::KeyframeSelector(const KeyframeOptions& options, const KeyframeState& state)
    : KeyframeSelector(options) {
  if (static_cast<int>(state.normalized_differences.size()) > options.noise_window) {
    throw InputError("KeyframeState: " + std::to_string(state.normalized_differences.size()) +
                     " normalized differences, more than noise_window " +
                     std::to_string(options.noise_window));
  }
  if (state.pending && !state.keyframe) {
    throw InputError("KeyframeState: a pending keyframe without a keyframe");
  }
  keyframe_ = state.keyframe;
  pending_ = state.pending;
  pending_motion_ = state.pending_motion;
  last_time_s_ = state.last_time_s;
  consecutive_rejections_ = state.consecutive_rejections;
  pending_failures_ = state.pending_failures;
  counts_ = state.counts;
  for (const double value : state.normalized_differences) normalized_differences_.Push(value);
}

KeyframeState KeyframeSelector::state() const {
  KeyframeState state;
  state.keyframe = keyframe_;
  state.pending = pending_;
  state.pending_motion = pending_motion_;
  state.last_time_s = last_time_s_;
  state.consecutive_rejections = consecutive_rejections_;
  state.pending_failures = pending_failures_;
  state.counts = counts_;
  state.normalized_differences = normalized_differences_.InOrder();
  return state;
}

double KeyframeSelector::noise_scale() const {
  if (normalized_differences_.size() < kMinimumDifferencesForScale) return 1.0;
  return std::max(1.0, RobustSigma(normalized_differences_.InOrder()));
}

void KeyframeSelector::Forget() {
  keyframe_.reset();
  pending_.reset();
  // The candidates that spanned the change had differences of the knock's size, not the
  // noise's: kept, they would raise the scale, and with it the motion a keyframe needs, beyond
  // what the arm makes.
  normalized_differences_ = RecentValues(std::max(1, options_.noise_window));
  consecutive_rejections_ = 0;
  pending_failures_ = 0;
}

void KeyframeSelector::Restart(const Keyframe& keyframe) {
  keyframe_ = keyframe;
  pending_.reset();
  consecutive_rejections_ = 0;
  pending_failures_ = 0;
  ++counts_.restarts;
}

KeyframeSelector::Judgement KeyframeSelector::Judge(const Motion& motion, const Station& to,
                                                    double scale, KeyframeResult* result) const {
  Judgement judgement;
  const Eigen::Vector3d w_A = RotationLog(motion.A.linear());
  const Eigen::Vector3d w_B = RotationLog(motion.B.linear());
  const double angle_A = w_A.norm(), angle_B = w_B.norm();
  const Eigen::Vector3d t_A = motion.A.translation(), t_B = motion.B.translation();

  // First-order noise of the motion's quantities from the pose noise of its two stations (each
  // pose's noise enters twice). The camera's rotation noise also moves t_A through the lever
  // arm of the target distance, the robot's moves t_B through t_B itself.
  const double sc_R = options_.camera_rotation_noise_rad, sr_R = options_.robot_rotation_noise_rad;
  const double sc_t = options_.camera_translation_noise_m,
               sr_t = options_.robot_translation_noise_m;
  const double angle_sigma = std::max(kSmallestSigma, std::sqrt(2.0 * (sc_R * sc_R + sr_R * sr_R)));
  const double camera_translation_variance =
      2.0 * sc_t * sc_t + 2.0 * sc_R * sc_R * to.cMo.translation().squaredNorm();
  const double robot_translation_variance =
      2.0 * sr_t * sr_t + 2.0 * sr_R * sr_R * t_B.squaredNorm();
  const double translation_sigma = std::max(
      kSmallestSigma, std::sqrt(std::max(camera_translation_variance, robot_translation_variance)));

  const double rotation_threshold =
      std::max(options_.min_rotation_rad, options_.min_motion_to_noise * angle_sigma * scale);
  const double translation_threshold = std::max(
      options_.min_translation_m, options_.min_motion_to_noise * translation_sigma * scale);
  judgement.far_enough = angle_B >= rotation_threshold || t_B.norm() >= translation_threshold;
  if (!judgement.far_enough) return judgement;

  // The rigidity invariants.
  result->angle_difference_rad = angle_A - angle_B;
  result->angle_sigma_rad = angle_sigma * scale;
  judgement.angle_z = result->angle_difference_rad / angle_sigma;
  const double lowest = options_.min_pitch_angle_rad, highest = M_PI - options_.min_pitch_angle_rad;
  judgement.pitch_checked = options_.check_pitch && angle_A >= lowest && angle_A <= highest &&
                            angle_B >= lowest && angle_B <= highest && angle_A > 0.0 &&
                            angle_B > 0.0;
  if (judgement.pitch_checked) {
    result->pitch_difference_m = t_A.dot(w_A) / angle_A - t_B.dot(w_B) / angle_B;
    // The axis of an angle-theta rotation moves by about sqrt(2) sigma_R / theta per
    // perpendicular direction, which moves n . t by that times |t|.
    const double pitch_variance = camera_translation_variance + robot_translation_variance +
                                  2.0 * sc_R * sc_R * t_A.squaredNorm() / (angle_A * angle_A) +
                                  2.0 * sr_R * sr_R * t_B.squaredNorm() / (angle_B * angle_B);
    const double pitch_sigma = std::max(kSmallestSigma, std::sqrt(pitch_variance));
    result->pitch_sigma_m = pitch_sigma * scale;
    judgement.pitch_z = result->pitch_difference_m / pitch_sigma;
  }
  const double gate = options_.gate_sigmas * scale;
  judgement.angle_ok = std::abs(judgement.angle_z) <= gate;
  judgement.pitch_ok = !judgement.pitch_checked || std::abs(judgement.pitch_z) <= gate;
  return judgement;
}

KeyframeResult KeyframeSelector::Observe(const Station& station, double time_s) {
  const std::string where = "station " + std::to_string(counts_.stations);
  ValidatePose(station.fMe, where + " fMe");
  ValidatePose(station.cMo, where + " cMo");
  if (!std::isfinite(time_s)) throw InputError(where + ": time is not finite");
  if (counts_.stations > 0 && time_s < last_time_s_) {
    throw InputError(where + ": time " + Number(time_s) + " s is earlier than the previous " +
                     "station's " + Number(last_time_s_) + " s");
  }
  const Keyframe current{station, time_s, counts_.stations++};
  last_time_s_ = time_s;

  KeyframeResult result;
  if (!keyframe_) {
    keyframe_ = current;
    result.decision = KeyframeDecision::kFirst;
    return result;
  }
  const Keyframe& reference = pending_ ? *pending_ : *keyframe_;
  if (options_.max_keyframe_age_s > 0.0 &&
      time_s - reference.time_s > options_.max_keyframe_age_s) {
    Restart(current);
    result.decision = KeyframeDecision::kRestarted;
    return result;
  }

  const auto motion_between = [](const Keyframe& from, const Keyframe& to) {
    Motion motion;
    motion.A = from.station.cMo * to.station.cMo.inverse();
    motion.B = from.station.fMe.inverse() * to.station.fMe;
    motion.from = static_cast<int>(from.index);
    motion.to = static_cast<int>(to.index);
    return motion;
  };
  const double scale = noise_scale();
  const Motion candidate = motion_between(reference, current);
  const Judgement judged = Judge(candidate, station, scale, &result);
  if (!judged.far_enough) {
    ++counts_.too_close;
    result.decision = KeyframeDecision::kTooClose;
    return result;
  }
  // Every candidate, rejected or not, informs the noise scale (the median ignores a minority of
  // wrong ones); the candidate was judged with the scale from before it.
  normalized_differences_.Push(judged.angle_z);
  if (judged.pitch_checked) normalized_differences_.Push(judged.pitch_z);

  if (judged.angle_ok && judged.pitch_ok) {
    consecutive_rejections_ = 0;
    pending_failures_ = 0;
    if (pending_) {
      // The motion out of the pending keyframe passed: the motion into it is confirmed.
      result.motion = pending_motion_;
      ++counts_.accepted;
      keyframe_ = pending_;
      result.decision = KeyframeDecision::kAccepted;
    } else {
      result.decision = KeyframeDecision::kPending;
    }
    pending_ = current;
    pending_motion_ = candidate;
    return result;
  }
  if (pending_) {
    // Which is wrong, the pending keyframe or this station? A wrong station can pass against
    // the confirmed keyframe by chance as well (an error that hardly changes that other
    // motion's invariants), so the pending keyframe is dropped only when two stations in a row
    // fail against it and pass against the confirmed keyframe.
    KeyframeResult alternative_result;
    const Motion alternative = motion_between(*keyframe_, current);
    const Judgement alternative_judged = Judge(alternative, station, scale, &alternative_result);
    if (alternative_judged.far_enough && alternative_judged.angle_ok &&
        alternative_judged.pitch_ok) {
      if (++pending_failures_ >= 2) {
        ++counts_.replaced;
        consecutive_rejections_ = 0;
        pending_failures_ = 0;
        pending_ = current;
        pending_motion_ = alternative;
        result.decision = KeyframeDecision::kReplaced;
        return result;
      }
    } else {
      pending_failures_ = 0;
    }
  }
  if (!judged.angle_ok) {
    ++counts_.rejected_angle;
    result.decision = KeyframeDecision::kRejectedAngle;
  } else {
    ++counts_.rejected_pitch;
    result.decision = KeyframeDecision::kRejectedPitch;
  }
  if (++consecutive_rejections_ >= options_.max_consecutive_rejections) {
    // The keyframes themselves are suspect (a wrong detection, or the target moved).
    Restart(current);
    result.keyframe_restarted = true;
  }
  return result;
}

}  // namespace eyeloop::calib
