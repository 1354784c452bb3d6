// Reading a hand-eye transform eMc from a file written by `eyeloop calibrate`.
#pragma once

#include <Eigen/Geometry>

#include <string>

namespace eyeloop::app {

/// eMc (camera pose in the end-effector frame, metres) from `eyeloop calibrate --json` output
/// (a .json file: its "eMc" translation and quaternion_wxyz) or `--visp-yaml` output (any other
/// extension: a vpPoseVector YAML, read by io::ReadVispPose).
/// @throws InputError "<path>: <problem>" when the file cannot be read, is an eye-to-hand result
///         (fMc), or the estimate in it is not fully determined (a null translation or rotation:
///         the servo cannot use a transform the data did not determine).
Eigen::Isometry3d LoadHandEye(const std::string& path);

}  // namespace eyeloop::app
