// A stream of time-stamped poses in a CSV file (calibrate --robot-stream / --camera-stream):
//   - the ETH hand_eye_calibration layout, without a header: t, x, y, z, qx, qy, qz, qw per line
//     (t in seconds; the quaternion in x, y, z, w order);
//   - or any column order under a header that names them: a time column t_s, t_us or t_ns
//     (seconds, microseconds, nanoseconds; "t", "time" and "timestamp" are seconds), the
//     position x, y, z (or tx, ty, tz) and the quaternion qw, qx, qy, qz (or q_w, ...): for
//     instance eyeloop's t_s,tx,ty,tz,qw,qx,qy,qz.
// Metres; a unit quaternion (core/pose.h's tolerance). Blank lines and '#' comments are skipped.
#pragma once

#include "calib/pose_streams.h"

#include <string>
#include <vector>

namespace eyeloop::io {

/// The poses of `path`, in time order (strictly increasing times required).
/// @throws InputError "<path>:<line>: <problem>": a header without a time, position or
///   quaternion column, a line of another column count, a value that is not a finite number, a
///   quaternion not of norm 1, a time not after the one before; "<path>: ..." for fewer than 2
///   poses.
std::vector<calib::TimedPose> ReadPoseStreamCsv(const std::string& path);

}  // namespace eyeloop::io
