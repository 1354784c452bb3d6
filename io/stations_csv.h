// The interchange CSV of calibration stations (fMe and cMo per line) and the robot-pose CSV of
// target-free calibration (fMe per line). Writers replace their file atomically.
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

/// The interchange CSV's header line, exactly (no spaces). Columns: the translation of fMe in
/// metres (tx, ty, tz), its rotation as a unit quaternion (qw, qx, qy, qz), then the same for
/// cMo.
inline constexpr const char* kStationsCsvHeader =
    "fMe_tx,fMe_ty,fMe_tz,fMe_qw,fMe_qx,fMe_qy,fMe_qz,"
    "cMo_tx,cMo_ty,cMo_tz,cMo_qw,cMo_qx,cMo_qy,cMo_qz";

/// Reads the interchange CSV: the header line kStationsCsvHeader, then one station per line,
/// 14 comma-separated numbers in the header's order (metres; unit quaternions w, x, y, z; spaces
/// around a number are allowed). Blank lines and lines whose first non-blank character is '#'
/// are ignored anywhere, also before the header. Quaternions within kQuaternionNormTolerance of
/// unit norm are normalised. Windows line ends (CR LF) and a UTF-8 byte-order mark at the start
/// are accepted. The file is read whole, at most kMaxTextFileBytes (core/file_io.h).
/// @param path  the file; messages name it as given.
/// @return the stations in file order (at least kMinimumStations).
/// @throws InputError "<path>:<line>: <problem>" (1-based line) for: a missing or wrong header
///   (the message quotes the expected one); a wrong column count (says how many); a field that
///   is not a number (quoted, made printable, with its column's name); NaN or Inf; a
///   translation beyond kMaxTranslationM ("column cMo_ty: 1e+155 m is beyond the bound
///   |translation| <= 1e+06 m"); a quaternion norm off by
///   more than kQuaternionNormTolerance ("cMo quaternion has norm 0 ..."); a station equal to
///   an earlier one within kDuplicateTolerance (names both lines); fewer than kMinimumStations
///   stations (names the count, at the last line). "<path>: cannot open file ..." when it cannot
///   be read or is a folder, "<path>: larger than ..." beyond the size bound.
std::vector<calib::Station> ReadStationsCsv(const std::string& path);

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
void WriteStationsCsv(const std::string& path, const std::vector<calib::Station>& stations);

}  // namespace eyeloop::io
