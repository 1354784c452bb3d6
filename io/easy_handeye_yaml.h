// easy_handeye's calibration YAML (ROS; HandeyeCalibration.to_dict as yaml.dump writes it, and
// `eyeloop calibrate --export easy-handeye`):
//   parameters:                 # or these keys at the top level, as older versions wrote them
//     eye_on_hand: true
//     robot_effector_frame: tool0
//     tracking_base_frame: camera_optical_frame
//     ...
//   transformation:
//     qw: 1.0
//     qx: 0.0  ...  z: 0.1
// The transformation is the camera's (tracking_base_frame's) pose in robot_effector_frame when
// eye_on_hand is true (eMc), in robot_base_frame otherwise (fMc); metres, a unit quaternion in
// ROS's x, y, z, w order.
#pragma once

#include <Eigen/Geometry>

#include <optional>
#include <string>

namespace eyeloop::io {

struct EasyHandeyeCalibration {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  std::optional<bool> eye_on_hand;  ///< empty when the file does not say
};

/// Whether `text` has a top-level "transformation:" key, as easy_handeye's files do.
bool LooksLikeEasyHandeyeYaml(const std::string& text);

/// Reads the block-style YAML above: comments, "%YAML" and "---" lines are skipped; every other
/// line is "key: value" or "key:" opening a map indented below it. Other keys are ignored.
/// @throws InputError "<path>:<line>: <problem>" for a line of another form (a flow map, a list),
///   a duplicate key, a value that is not a number (or true/false for eye_on_hand), or
///   "<path>: <problem>" when a transformation key is missing, the quaternion is not of norm 1
///   (core/pose.h's tolerance) or the translation is beyond kMaxTranslationM.
EasyHandeyeCalibration ReadEasyHandeyeYaml(const std::string& path);

}  // namespace eyeloop::io
