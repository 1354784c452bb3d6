#include "servo/mission.h"

#include "calib/input_error.h"
#include "calib/station_io.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

namespace eyeloop::servo {
namespace {

Goal CheckedGoal(const std::string& name, const Eigen::Vector3d& translation,
                 const Eigen::Vector4d& wxyz, const std::string& where) {
  Goal goal;
  goal.name = name;
  try {
    goal.cdMo = calib::PoseFromTranslationQuaternion(translation, wxyz);
  } catch (const InputError& error) {
    throw InputError(where + ": " + error.what());
  }
  if (!(goal.cdMo.translation().z() > 0.0)) {
    throw InputError(where + ": the tag is not in front of the camera (translation z <= 0)");
  }
  return goal;
}

template <int N>
Eigen::Matrix<double, N, 1> NumberArray(const nlohmann::json& value, const char* key,
                                        const std::string& where) {
  if (!value.contains(key) || !value[key].is_array() || value[key].size() != N) {
    throw InputError(where + ": \"" + key + "\" must be an array of " + std::to_string(N) +
                     " numbers");
  }
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    if (!value[key][i].is_number()) {
      throw InputError(where + ": \"" + key + "\" must be an array of " + std::to_string(N) +
                       " numbers");
    }
    out(i) = value[key][i].get<double>();
  }
  return out;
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
    goals.push_back(CheckedGoal(name, NumberArray<3>(entry["cdMo"], "translation", where),
                                NumberArray<4>(entry["cdMo"], "quaternion_wxyz", where), where));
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
  return CheckedGoal(name, Eigen::Vector3d(values[0], values[1], values[2]),
                     Eigen::Vector4d(values[3], values[4], values[5], values[6]), name);
}

}  // namespace eyeloop::servo
