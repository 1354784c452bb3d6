#include "servo/mission.h"

#include "core/input_error.h"
#include "core/pose.h"
#include "core/pose_json.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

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
  std::ifstream file(path);
  if (!file) throw InputError(path + ": cannot read the mission file");
  nlohmann::json document;
  try {
    file >> document;
  } catch (const nlohmann::json::exception& error) {
    throw InputError(path + ": not JSON: " + error.what());
  }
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
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    try {
      size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(name + ": '" + item + "' is not a number");
    }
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
