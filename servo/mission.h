// A mission: the goals the servo reaches one after the other, each a desired pose of the tag in
// the camera frame, read from a JSON file.
#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace eyeloop::servo {

/// One goal: the camera is where it sees the tag at cdMo (pose of the tag frame o in the
/// desired camera frame cd, translation in metres).
struct Goal {
  std::string name;
  Eigen::Isometry3d cdMo = Eigen::Isometry3d::Identity();
};

/// Reads a mission file:
///
///     {"goals": [
///       {"name": "centre", "cdMo": {"translation": [0, 0, 0.5], "quaternion_wxyz": [0, 1, 0, 0]}},
///       {"name": "left",   "cdMo": {"translation": [0.05, 0, 0.45], "quaternion_wxyz": [...]}}]}
///
/// Quaternions are (w, x, y, z) of unit norm (within 1e-3); a goal without a name is named
/// "goal <k>" (from 1). (0, 1, 0, 0) is the camera facing the tag upright (cRo = diag(1,-1,-1)).
/// @throws InputError "<path>: goal <k>: <problem>" when the file cannot be read (ReadJsonFile:
///         a folder, trailing text, too deep a nesting), is not such JSON, has no goal, or a goal's pose is missing, not finite, has a zero quaternion, or
///         puts the tag behind the camera (translation z <= 0).
std::vector<Goal> LoadMission(const std::string& path);

/// The goal of `text` "tx,ty,tz,qw,qx,qy,qz" (metres, quaternion (w, x, y, z)), named `name`.
/// @throws InputError as LoadMission, naming `name`.
Goal ParseGoal(const std::string& name, const std::string& text);

}  // namespace eyeloop::servo
