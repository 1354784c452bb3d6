// A pose as JSON, the one form every eyeloop file uses:
//   {"translation": [x, y, z], "quaternion_wxyz": [w, x, y, z]}
// aMb's translation atb in metres and its rotation aRb as a unit quaternion (w, x, y, z), the
// frames named by the key the object sits under ("eMc", "cdMo", "fMo", ...).
#pragma once

#include "core/input_error.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <string>

namespace eyeloop {

/// aMb as {"translation", "quaternion_wxyz"} in that order, the quaternion in QuaternionWxyz's
/// canonical sign.
nlohmann::ordered_json PoseToJson(const Eigen::Isometry3d& aMb);

/// The pose that `object` ({"translation", "quaternion_wxyz"}) holds; the quaternion is
/// normalised after PoseFromTranslationQuaternion's check.
/// @param where  prefixed to messages, e.g. "mission.json: goal 2: cdMo".
/// @throws InputError "<where>: expected an object with \"translation\" and \"quaternion_wxyz\"",
///   "<where>: \"translation\" must be an array of 3 numbers", "<where>: \"quaternion_wxyz\" must
///   be an array of 4 numbers", or "<where>: quaternion (w, x, y, z) has norm 0 ...".
Eigen::Isometry3d PoseFromJson(const nlohmann::json& object, const std::string& where);

}  // namespace eyeloop
