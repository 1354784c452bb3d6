#include "servo/mission.h"

#include "core/input_error.h"
#include "core/json_file.h"
#include "core/pose.h"
#include "core/pose_json.h"
#include "core/text.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <string_view>

namespace eyeloop::servo {
namespace {

// The goal `cdMo` named `name`, checked: the tag must be in front of the camera.
Goal CheckedGoal(const std::string& name, const Eigen::Isometry3d& cdMo, const std::string& where) {
  if (!(cdMo.translation().z() > 0.0)) {
    throw InputError(where + ": the tag is not in front of the camera (translation z <= 0)");
  }
  Goal goal;
  goal.name = name;
  goal.cdMo = cdMo;
  return goal;
}

}  // namespace

std::vector<Goal> LoadMission(const std::string& path) {
  const nlohmann::json document = ReadJsonFile(path);
  if (!document.is_object() || !document.contains("goals") || !document["goals"].is_array() ||
      document["goals"].empty()) {
    throw InputError(path + ": expected {\"goals\": [...]} with at least one goal");
  }
  std::vector<Goal> goals;
  for (size_t k = 0; k < document["goals"].size(); ++k) {
    const nlohmann::json& entry = document["goals"][k];
    const std::string where = path + ": goal " + std::to_string(k + 1);
    if (!entry.is_object() || !entry.contains("cdMo") || !entry["cdMo"].is_object()) {
      throw InputError(where + ": expected {\"name\": ..., \"cdMo\": {...}}");
    }
    std::string name = "goal " + std::to_string(k + 1);
    if (entry.contains("name")) {
      if (!entry["name"].is_string()) throw InputError(where + ": \"name\" must be a string");
      name = entry["name"].get<std::string>();
    }
    goals.push_back(CheckedGoal(name, PoseFromJson(entry["cdMo"], where), where));
  }
  return goals;
}

Goal ParseGoal(const std::string& name, const std::string& text) {
  std::vector<double> values;
  for (const std::string_view item : Split(text, ',')) {
    double value = 0.0;
    if (ParseDouble(item, &value) != NumberStatus::kOk || !std::isfinite(value)) {
      throw InputError(name + ": " + Quote(item) + " is not a number");
    }
    values.push_back(value);
  }
  if (values.size() != 7) {
    throw InputError(name + ": expected tx,ty,tz,qw,qx,qy,qz (7 numbers), got " +
                     std::to_string(values.size()));
  }
  Eigen::Isometry3d cdMo;
  try {
    cdMo = PoseFromTranslationQuaternion(Eigen::Vector3d(values[0], values[1], values[2]),
                                         Eigen::Vector4d(values[3], values[4], values[5], values[6]));
  } catch (const InputError& error) {
    throw InputError(name + ": " + error.what());
  }
  return CheckedGoal(name, cdMo, name);
}

}  // namespace eyeloop::servo
