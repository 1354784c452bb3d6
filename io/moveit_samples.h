// MoveIt Calibration's pose samples (JSON): pairs of 4x4 matrices, end-effector in the world and
// target in the sensor.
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

/// Reads MoveIt Calibration's pose samples (its solver tests' pose_samples.json): a JSON list
/// whose items are [eef_wrt_world, obj_wrt_sensor], each a 4x4 homogeneous matrix given as a
/// list of 4 rows of 4 numbers (row-major, metres). calib::Station.fMe = eef_wrt_world (end-effector in
/// the robot base), calib::Station.cMo = obj_wrt_sensor (target in the camera). The file's samples are
/// eye-to-hand; this reads them as they are (see ToEyeInHandForm to solve them).
/// @return the stations in file order.
/// @throws InputError "<path>: <problem>" when the file cannot be opened, is not valid JSON
///   or has anything after the document ("not valid JSON at line L, column C: ..."), nests
///   deeper than kMaxJsonDepth (ReadJsonFile, core/json_file.h), or is not a list; "<path>: item [k]: ..." or
///   "<path>: item [k][m] (eef_wrt_world|obj_wrt_sensor): ..." (k, m 0-based) for an item that is
///   not a pair, a matrix that is not 4x4, an element that is not a finite number, a bottom row
///   other than [0 0 0 1] (within 1e-9), a rotation failing ValidatePose; "<path>: item [k] is
///   identical to item [j] ..." for a duplicate; "<path>: 2 sample(s); at least 3 are needed".
std::vector<calib::Station> ReadMoveItSamples(const std::string& path);

}  // namespace eyeloop::io
