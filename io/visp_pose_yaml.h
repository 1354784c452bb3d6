// ViSP's pose files (vpPoseVector YAML, as ViSP's hand-eye tutorials write them) and folders of
// them (pose_fPe_<i>.yaml or pose_rPe_<i>.yaml with pose_cPo_<i>.yaml).
//
// Frames (see calib/station.h): f robot base, e end-effector, c camera, o target. A Station holds
//   fMe  the end-effector pose in the robot base (from the robot's forward kinematics),
//   cMo  the target pose in the camera (from the camera's pose estimation).
// Units: metres and radians. Quaternions are stored (w, x, y, z), Eigen's constructor order
// (ViSP prints x y z w).
//
// Bad input is answered, never guessed around: every reader throws eyeloop::InputError whose
// message names the file, the line (or the item) and the problem. Every reader insists on at
// least kMinimumStations stations and no duplicates (io/station_checks.h).
#pragma once

#include "calib/station.h"
#include "core/input_error.h"
#include "io/station_checks.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace eyeloop::io {

/// Reads one vpPoseVector YAML file, as vpPoseVector::saveYAML writes it:
/// @code
///   rows: 6
///   cols: 1
///   data:
///     - [tx]
///     - [ty]
///     - [tz]
///     - [tux]
///     - [tuy]
///     - [tuz]
/// @endcode
/// the translation atb in metres and the rotation aRb as a theta-u vector (axis times angle, in
/// radians). Lines before "data:" other than rows/cols are allowed (ViSP writes optional header
/// lines there). The values are read by ViSP (vpPoseVector::loadYAML) and converted with
/// vpHomogeneousMatrix, after a strict check of the file's layout: loadYAML has no diagnostics
/// and, given a longer or differently indented data block, silently misreads it or writes past
/// its array.
/// @return the pose aMb the file stores (fMe for pose_fPe_*.yaml, cMo for pose_cPo_*.yaml).
/// @throws InputError "<path>:<line>: <problem>" when the file cannot be opened, is not laid out
///   as above (rows/cols other than 6/1, a missing "data:", other than 6 data lines, a value
///   that is not a number, indentation that loadYAML would misread, a UTF-8 byte-order mark,
///   which loadYAML cannot read), holds NaN or Inf, or a translation beyond kMaxTranslationM;
///   "<path>: cannot open file: it is a folder" or "<path>: larger than ..." (ReadFileText).
Eigen::Isometry3d ReadVispPose(const std::string& path);

/// The file names of a folder's pose series (io/pose_file_pattern.h): patterns with one "%d",
/// e.g. "franka_pose_rPe_%d.yaml"; empty, found in the folder.
struct PoseFolderPatterns {
  std::string robot;   ///< robot poses fMe (--robot-pattern)
  std::string camera;  ///< camera poses cMo (--camera-pattern)
};

/// Reads a folder of ViSP hand-eye files: robot poses and camera poses, each read by
/// ReadVispPose; station i has fMe from the robot file and cMo from the camera file with the same
/// index i. The files are those of `patterns`, or, for a pattern not given, the folder's one
/// series "<prefix>pose_fPe_<i>.yaml" or "<prefix>pose_rPe_<i>.yaml" (r the robot's reference
/// frame, read as f) and "<prefix>pose_cPo_<i>.yaml", any prefix (ViSP 3.7's apps write
/// "franka_pose_rPe_<i>.yaml"); among several camera series, the one with the robot series'
/// prefix. Indices are non-negative decimal integers, may start at 0 or 1 and may have gaps;
/// stations come in increasing numeric index order (2 before 10). Other files are ignored.
/// @param folder  the folder; messages name files as folder/name.
/// @throws InputError "<folder>: <problem>" or "<file>:<line>: <problem>" when: the folder is
///   missing or not a folder; it holds no pose files, or none matches a given pattern (naming
///   the files it holds); a pattern is not one; it holds several robot or camera series (e.g.
///   pose_fPe_* and pose_rPe_*: ambiguous, naming each with its count); an index has a robot
///   pose but no camera pose or vice versa ("unequal numbers of robot and camera poses", naming
///   each unmatched index and its missing file); two files give one index (pose_cPo_1.yaml and
///   pose_cPo_01.yaml); a file fails ReadVispPose; fewer than kMinimumStations stations; two
///   stations are duplicates (naming both indices).
/// @param indices  if not null, receives each station's index i, in the stations' order.
std::vector<calib::Station> ReadVispPoseFolder(const std::string& folder,
                                               std::vector<long>* indices = nullptr,
                                               const PoseFolderPatterns& patterns = {});

/// Reads only the robot poses of a folder of ViSP pose files (`robot_pattern`, or the folder's
/// one robot series as ReadVispPoseFolder finds it; camera poses are ignored), in increasing
/// index order, with the rules and messages of ReadVispPoseFolder.
std::vector<Eigen::Isometry3d> ReadVispRobotPoseFolder(const std::string& folder,
                                                       const std::string& robot_pattern = "");

/// Writes the pose aMb as a vpPoseVector YAML file (the layout ReadVispPose documents, byte for
/// byte what vpPoseVector::saveYAML writes, which vpPoseVector::loadYAML reads back) but with
/// every value printed to 17 significant digits: saveYAML prints 6 digits, losing up to 5e-7
/// m and rad. Replaces `path` atomically (temporary file in the same folder, then rename).
/// @param path  the file, e.g. "pose_fPe_1.yaml".
/// @param aMb   the pose to store; translation in metres, rotation stored as theta-u in radians.
/// @throws InputError if aMb fails ValidatePose, or "<path>: cannot write ...: <reason>".
void WriteVispPose(const std::string& path, const Eigen::Isometry3d& aMb);

}  // namespace eyeloop::io
