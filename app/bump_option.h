// The --bump-camera option of `eyeloop simrobot` and `eyeloop demo`: camera knocks on the
// simulated arm's flange (sim::CameraBump).
#pragma once

#include "sim/sim_robot.h"

#include <cstdint>
#include <string>
#include <vector>

namespace eyeloop::app {

/// Bumps separated by ';', each "T_S,DEG[,MM]" (the camera turned DEG degrees about an axis and
/// moved MM millimetres along a direction, both drawn from `seed`) or "T_S,RX,RY,RZ,TX,TY,TZ"
/// (the change stated: a rotation vector in degrees and a translation in mm, flange frame), in
/// time order; T_S is simulated seconds from the start.
/// @throws InputError "--bump-camera: bump 2 '...': <problem>".
std::vector<sim::CameraBump> ParseCameraBumps(const std::string& text, std::uint32_t seed);

}  // namespace eyeloop::app
