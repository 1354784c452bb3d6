// Reading a hand-eye transform eMc from a file written by `eyeloop calibrate`.
#pragma once

#include <Eigen/Geometry>

#include <string>

namespace eyeloop::app {

/// The longest plausible eMc translation, metres: a camera on a robot's flange is within reach of
/// it, and a longer one is a typing error or a file of another kind.
constexpr double kMaxHandEyeTranslationM = 10.0;

/// eMc (camera pose in the end-effector frame, metres) from `eyeloop calibrate --json` output
/// (a .json file: its "eMc" translation and quaternion_wxyz), easy_handeye's calibration YAML
/// (a file with a top-level "transformation:", io/easy_handeye_yaml.h; `calibrate --export
/// easy-handeye` writes one) or `--visp-yaml` output (any other file: a vpPoseVector YAML, read
/// by io::ReadVispPose).
/// @throws InputError "<path>: <problem>" when the file cannot be read, is an eye-to-hand result
///         (fMc, or easy_handeye's eye_on_hand: false), the estimate in it is not fully determined
///         (a null translation or rotation, or an "observability" other than "full": with
///         "translation_up_to_line" the translation written is one point of a line, and the servo
///         cannot use a transform the data did not determine), or its translation is longer than
///         kMaxHandEyeTranslationM.
Eigen::Isometry3d LoadHandEye(const std::string& path);

}  // namespace eyeloop::app
