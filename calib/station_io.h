// Reading and writing calibration stations: the interchange CSV, folders of ViSP pose files, and
// MoveIt's JSON samples; plus the pose checks and quaternion conversions the readers use.
//
// Frames (see calib/station.h): f robot base, e end-effector, c camera, o target. A Station holds
//   fMe  the end-effector pose in the robot base (from the robot's forward kinematics),
//   cMo  the target pose in the camera (from the camera's pose estimation).
// Units: metres and radians. Quaternions are stored (w, x, y, z), Eigen's constructor order
// (ViSP prints x y z w).
//
// Bad input is answered, never guessed around: every reader throws eyeloop::InputError whose
// message names the file, the line (or the item) and the problem, e.g.
//   "poses.csv:14: cMo quaternion has norm 0 (expected 1 within 0.001)".
// Every reader insists on at least kMinimumStations stations and no duplicate stations (two
// stations equal within kDuplicateTolerance), since a calibration cannot use either.
//
// Writers replace their file atomically: they write a temporary file in the same folder and
// rename it over the target, so no half-written file ever exists under the target's name.
#pragma once

#include "calib/input_error.h"
#include "calib/station.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace eyeloop::calib {

/// The fewest stations a reader accepts: hand-eye calibration needs two motions with
/// non-parallel rotation axes, hence at least three stations.
inline constexpr int kMinimumStations = 3;

/// A quaternion read from a file is accepted when |norm - 1| <= this, then normalised; beyond
/// it the file is rejected (a norm that far from 1 means a wrong column or a wrong format).
inline constexpr double kQuaternionNormTolerance = 1e-3;

/// A rotation matrix is accepted when every element of |R^T R - I| is <= this and det R > 0.
inline constexpr double kRotationTolerance = 1e-6;

/// Two stations are duplicates when every element of their fMe and cMo 4x4 matrices agrees
/// within this (absolute; metres for translations).
inline constexpr double kDuplicateTolerance = 1e-12;

/// The interchange CSV's header line, exactly (no spaces). Columns: the translation of fMe in
/// metres (tx, ty, tz), its rotation as a unit quaternion (qw, qx, qy, qz), then the same for
/// cMo.
inline constexpr const char* kStationsCsvHeader =
    "fMe_tx,fMe_ty,fMe_tz,fMe_qw,fMe_qx,fMe_qy,fMe_qz,"
    "cMo_tx,cMo_ty,cMo_tz,cMo_qw,cMo_qx,cMo_qy,cMo_qz";

// ---------------------------------------------------------------------------------------------
// Pose checks and conversions
// ---------------------------------------------------------------------------------------------

/// Checks that `pose` is a rigid transform: every element finite, the bottom row of its 4x4
/// matrix exactly [0 0 0 1], and its rotation R orthonormal (every element of |R^T R - I| <=
/// kRotationTolerance) with det R > 0 (a rotation, not a reflection).
/// @param pose   the pose to check, any frames aMb.
/// @param where  what the pose is and where it came from, prefixed to the message, e.g.
///               "poses.csv:14: fMe". May be empty.
/// @throws InputError "<where>: <problem>", e.g. "poses.csv:14: fMe: rotation is not
///         orthonormal: max |R^T R - I| = 0.5 > 1e-06".
void ValidatePose(const Eigen::Isometry3d& pose, const std::string& where);

/// The pose aMb with translation `atb` (metres) and rotation aRb given by the quaternion `wxyz`
/// = (w, x, y, z), which is normalised first.
/// @throws InputError if an element is not finite or |norm(wxyz) - 1| > kQuaternionNormTolerance
///         (message e.g. "quaternion (w, x, y, z) has norm 0 (expected 1 within 0.001)").
Eigen::Isometry3d PoseFromTranslationQuaternion(const Eigen::Vector3d& atb,
                                                const Eigen::Vector4d& wxyz);

/// The unit quaternion (w, x, y, z) of the rotation `aRb` in canonical sign: w >= 0, and when
/// w == 0 the first non-zero of x, y, z is positive, so that one rotation has one quaternion.
/// Precondition: aRb is a rotation matrix (see ValidatePose); the result is normalised.
Eigen::Vector4d QuaternionWxyz(const Eigen::Matrix3d& aRb);

// ---------------------------------------------------------------------------------------------
// Interchange CSV
// ---------------------------------------------------------------------------------------------

/// Reads the interchange CSV: the header line kStationsCsvHeader, then one station per line,
/// 14 comma-separated numbers in the header's order (metres; unit quaternions w, x, y, z; spaces
/// around a number are allowed). Blank lines and lines whose first non-blank character is '#'
/// are ignored anywhere, also before the header. Quaternions within kQuaternionNormTolerance of
/// unit norm are normalised. Windows line ends (CR LF) are accepted.
/// @param path  the file; messages name it as given.
/// @return the stations in file order (at least kMinimumStations).
/// @throws InputError "<path>:<line>: <problem>" (1-based line) for: a missing or wrong header
///   (the message quotes the expected one); a wrong column count (says how many); a field that
///   is not a number (quoted, with its column's name); NaN or Inf; a quaternion norm off by
///   more than kQuaternionNormTolerance ("cMo quaternion has norm 0 ..."); a station equal to
///   an earlier one within kDuplicateTolerance (names both lines); fewer than kMinimumStations
///   stations (names the count, at the last line). "<path>: cannot open file ..." when it cannot
///   be read.
std::vector<Station> ReadStationsCsv(const std::string& path);

/// The header of a robot-pose CSV (target-free autocalibration: the camera poses come from the
/// images): fMe's seven columns of kStationsCsvHeader.
inline constexpr const char* kRobotPosesCsvHeader =
    "fMe_tx,fMe_ty,fMe_tz,fMe_qw,fMe_qx,fMe_qy,fMe_qz";

/// Reads a robot-pose CSV: the header kRobotPosesCsvHeader, then one end-effector pose fMe per
/// line, with the rules and messages of ReadStationsCsv (7 columns instead of 14; two identical
/// poses are refused, since no motion separates them).
std::vector<Eigen::Isometry3d> ReadRobotPosesCsv(const std::string& path);

/// Writes `fMe` as a robot-pose CSV that ReadRobotPosesCsv reads back, with WriteStationsCsv's
/// number format and atomic replacement.
/// @throws InputError as WriteStationsCsv.
void WriteRobotPosesCsv(const std::string& path, const std::vector<Eigen::Isometry3d>& fMe);

/// Writes `stations` as an interchange CSV that ReadStationsCsv reads back: the header, then
/// one line per station, numbers printed as %.17g (exact round trip of every double),
/// quaternions in QuaternionWxyz's canonical sign. Replaces `path` atomically (temporary file in
/// the same folder, then rename). Does not require kMinimumStations or distinct stations, so a
/// recording can be saved as it grows; ReadStationsCsv will insist on them.
/// @throws InputError if a pose fails ValidatePose ("station 3 cMo: ...", 0-based), or
///   "<path>: cannot write ...: <reason>" if the file cannot be written.
void WriteStationsCsv(const std::string& path, const std::vector<Station>& stations);

// ---------------------------------------------------------------------------------------------
// ViSP pose files (vpPoseVector YAML, as ViSP's hand-eye tutorials write them)
// ---------------------------------------------------------------------------------------------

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
///   that is not a number, indentation that loadYAML would misread), or holds NaN or Inf.
Eigen::Isometry3d ReadVispPose(const std::string& path);

/// Reads a folder of ViSP hand-eye tutorial files: robot poses pose_fPe_<i>.yaml (or
/// pose_rPe_<i>.yaml; r the robot's reference frame, read as f) and camera poses
/// pose_cPo_<i>.yaml, each read by ReadVispPose; station i has fMe from the robot file and cMo
/// from the camera file with the same index i. Indices are non-negative decimal integers, may
/// start at 0 or 1 and may have gaps; stations come in increasing numeric index order (2 before
/// 10). Other files in the folder are ignored.
/// @param folder  the folder; messages name files as folder/name.
/// @throws InputError "<folder>: <problem>" or "<file>:<line>: <problem>" when: the folder is
///   missing or not a folder; it holds no pose files; it holds both pose_fPe_* and pose_rPe_*
///   files (ambiguous); an index has a robot pose but no camera pose or vice versa ("unequal
///   numbers of robot and camera poses", naming each unmatched index and its missing file); two
///   files give one index (pose_cPo_1.yaml and pose_cPo_01.yaml); a file fails ReadVispPose;
///   fewer than kMinimumStations stations; two stations are duplicates (naming both indices).
std::vector<Station> ReadVispPoseFolder(const std::string& folder);

/// Reads only the robot poses of a folder of ViSP pose files (pose_fPe_<i>.yaml or
/// pose_rPe_<i>.yaml; pose_cPo_<i>.yaml files are ignored), in increasing index order, with the
/// rules and messages of ReadVispPoseFolder.
std::vector<Eigen::Isometry3d> ReadVispRobotPoseFolder(const std::string& folder);

/// Writes the pose aMb as a vpPoseVector YAML file (the layout ReadVispPose documents, byte for
/// byte what vpPoseVector::saveYAML writes, which vpPoseVector::loadYAML reads back) but with
/// every value printed to 17 significant digits: saveYAML prints 6 digits, losing up to 5e-7
/// m and rad. Replaces `path` atomically (temporary file in the same folder, then rename).
/// @param path  the file, e.g. "pose_fPe_1.yaml".
/// @param aMb   the pose to store; translation in metres, rotation stored as theta-u in radians.
/// @throws InputError if aMb fails ValidatePose, or "<path>: cannot write ...: <reason>".
void WriteVispPose(const std::string& path, const Eigen::Isometry3d& aMb);

// ---------------------------------------------------------------------------------------------
// MoveIt calibration samples (JSON)
// ---------------------------------------------------------------------------------------------

/// Reads MoveIt Calibration's pose samples (its solver tests' pose_samples.json): a JSON list
/// whose items are [eef_wrt_world, obj_wrt_sensor], each a 4x4 homogeneous matrix given as a
/// list of 4 rows of 4 numbers (row-major, metres). Station.fMe = eef_wrt_world (end-effector in
/// the robot base), Station.cMo = obj_wrt_sensor (target in the camera). The file's samples are
/// eye-to-hand; this reads them as they are (see ToEyeInHandForm to solve them).
/// @return the stations in file order.
/// @throws InputError "<path>: <problem>" when the file cannot be opened, is not valid JSON
///   (with nlohmann's line and column) or is not a list; "<path>: item [k]: ..." or
///   "<path>: item [k][m] (eef_wrt_world|obj_wrt_sensor): ..." (k, m 0-based) for an item that is
///   not a pair, a matrix that is not 4x4, an element that is not a finite number, a bottom row
///   other than [0 0 0 1] (within 1e-9), a rotation failing ValidatePose; "<path>: item [k] is
///   identical to item [j] ..." for a duplicate; "<path>: 2 sample(s); at least 3 are needed".
std::vector<Station> ReadMoveItSamples(const std::string& path);

/// Writes `content` to `path` atomically: a temporary file in the same folder, flushed to disk,
/// then renamed over `path`, so readers see the old file or the new one, never a part.
/// @throws InputError "<path>: cannot write: <reason>".
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace eyeloop::calib
