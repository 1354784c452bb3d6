// Plausibility of a saved online hand-eye state (calib::OnlineHandEyeState) beyond its schema:
// a file edited by hand, or damaged, can be valid JSON of the right shape and still describe a
// state no updater could have reached (a refined eMc 1 km from the flange, a covariance with a
// negative variance), which a restarted servo would then move the robot by.
#pragma once

#include "calib/online_handeye.h"

#include <string>

namespace eyeloop::io {

/// The largest plausible length of a translation in a saved state, metres: eMc, fMo, and every
/// station's fMe and cMo. A robot arm's workspace and the range at which a camera still detects
/// its target are both well within it.
constexpr double kMaxStateTranslationM = 10.0;

/// The fastest plausible drift of a saved refinement (rad/s, m/s): 34 deg and 600 mm a minute.
/// A mount that moves faster was knocked, and the change detector restarts the window.
constexpr double kMaxDriftRotationRadPerS = 0.01;
constexpr double kMaxDriftTranslationMPerS = 0.01;

/// Checks that `state` is one the updater can reach, `name` (the file) prefixing the message:
/// - every pose is a proper rigid transform (ValidatePose) whose translation is at most
///   kMaxStateTranslationM long (the motions between two stations, twice that);
/// - the sums of the linear system (normal matrices, Gram matrices, axis moments, noise counts)
///   and the refinement's eMc_covariance and noise_covariance are symmetric positive
///   semi-definite, down to rounding (smallest eigenvalue >= -1e-9 times the largest), and the
///   axis moments jointly so ([camera, cross; cross^T, robot] is a sum of outer products);
/// - motion_weight is at most motion_count (each motion weighs 1 or less);
/// - the keyframe counts are non-negative and add up: the outcomes (accepted, too close,
///   rejected, replaced) and the restarts are each at most the stations seen; a keyframe's
///   index is below that count and a pending keyframe comes after its keyframe, in index and
///   time, with the pending motion between those two; no station is later than last_time_s;
/// - the window holds no station from the future (index above the stations seen), and its
///   refinement used at most `capacity` stations, is not later than last_time_s, models a
///   drift only in a drifting window and no faster than kMaxDrift*, with a positive
///   semi-definite drift_covariance.
/// @throws InputError "<name>: <field>: <what is implausible>", e.g.
///         "recalibration.json: window.refinement.eMc: translation is 1e+06 m long, more than
///         the plausible 10 m".
void CheckOnlineHandEyePlausible(const calib::OnlineHandEyeState& state, const std::string& name);

}  // namespace eyeloop::io
