// Unit conversions. eyeloop computes in SI units (metres, radians, seconds); options and
// messages for people speak degrees and millimetres, converted at the edge with these.
#pragma once

namespace eyeloop {

inline constexpr double kPi = 3.14159265358979323846;
/// One degree in radians: `angle_rad = angle_deg * kDegree`.
inline constexpr double kDegree = kPi / 180.0;

}  // namespace eyeloop
