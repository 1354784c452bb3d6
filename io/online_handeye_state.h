// The online hand-eye updater's state (calib::OnlineHandEyeState: sums, counts, recent invariant
// residuals, keyframes, station window, options) as a small JSON file, written atomically, so
// that a restarted servo continues exactly where it stopped. Format (version 4; version 3 had no
// robot noise, version 2 had no station window, version 1 one keyframe and no
// pending one), every matrix a list of rows:
//   {"format": "eyeloop.online_handeye", "version": 4,
//    "options": {"scale": "metric"|"common"|"per_motion", "determinacy_factor",
//                "forgetting": "none"|"exponential"|"directional", "forgetting_factor",
//                "noise_window", "max_rotation_sigma_rad", "max_translation_sigma_m",
//                "keyframes": {every KeyframeOptions field by name},
//                "window": {every StationWindowOptions field by name}},
//    "system": {"motion_count", "motion_weight", "rotation_normal" 9x9, "translation_gram"
//               13x13, "projected_translation_gram" 12x12, "camera_axis_moment" 3x3,
//               "robot_axis_moment" 3x3, "cross_axis_moment" 3x3, "rotation_noise_count" 9x9,
//               "translation_noise_count" 13x13, "projected_translation_noise_count" 12x12},
//    "invariant_residuals": [oldest ... newest] (rad, at most noise_window),
//    "keyframes": {"keyframe": null | {"fMe" 4x4, "cMo" 4x4, "time_s", "index"},
//                  "pending": null | {the same}, "pending_motion": {"A" 4x4, "B" 4x4, "from",
//                  "to"}, "last_time_s", "consecutive_rejections", "pending_failures",
//                  "counts": {"stations", "accepted", "too_close", "rejected_angle",
//                             "rejected_pitch", "replaced", "restarts"},
//                  "normalized_differences": [oldest ... newest]},
//    "window": {"stations": [keyframe ...], "suspects": [keyframe ...], "changes",
//               "refinement": null | {"stations", "eMc" 4x4, "fMo" 4x4, "scale",
//                                     "eMc_covariance" 6x6, "noise_covariance" 6x6,
//                                     "robot_noise": [translation_m, rotation_rad]}}}
// Numbers are written in the shortest form that reads back to the same double, so a restored
// updater continues bit for bit.
#pragma once

#include "calib/online_handeye.h"
#include "core/input_error.h"

#include <string>

namespace eyeloop::io {

/// The state as the JSON text SaveOnlineHandEye writes.
std::string OnlineHandEyeToJson(const calib::OnlineHandEyeState& state);

/// Writes the updater's state to `path` atomically.
/// @throws InputError "<path>: cannot write: ...".
void SaveOnlineHandEye(const std::string& path, const calib::OnlineHandEye& updater);

/// The state held in JSON `text`; `name` stands for the path in messages.
/// @throws InputError "<name>: <what is wrong>" for text that is not JSON, not this format or
/// version, or that lacks a field or has one of the wrong type, size or range (named, e.g.
/// "<name>: system.translation_gram: expected 13 rows"), or that is not plausible
/// (CheckOnlineHandEyePlausible, io/online_handeye_plausibility.h).
calib::OnlineHandEyeState OnlineHandEyeStateFromJson(const std::string& text,
                                                     const std::string& name);

/// An updater continuing from the state saved in `path`, with the options it was saved with.
/// @throws InputError "<path>: <what is wrong>" for a missing or unreadable file, or as
/// OnlineHandEyeStateFromJson.
calib::OnlineHandEye LoadOnlineHandEye(const std::string& path);
/// The same, insisting that the state was made with `expected`'s scale model, forgetting,
/// forgetting factor and window sizes (calib::OnlineHandEye::Resume); the other options
/// (thresholds) are taken from `expected`.
/// @throws InputError as above, or "<path>: saved with forgetting_factor 0.98, expected 0.95".
calib::OnlineHandEye LoadOnlineHandEye(const std::string& path,
                                       const calib::OnlineOptions& expected);

}  // namespace eyeloop::io
