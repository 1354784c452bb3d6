#include "io/moveit_samples.h"

#include "core/json_file.h"
#include "core/pose.h"
#include "core/text.h"
#include "io/station_checks.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace eyeloop::io {
namespace {

// A 4x4 row-major homogeneous matrix given as a JSON list of 4 lists of 4 numbers.
Eigen::Isometry3d ReadJsonPose(const nlohmann::json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 4) {
    throw InputError(where + ": expected a 4x4 matrix as a list of 4 rows, found " +
         (value.is_array() ? "a list of " + std::to_string(value.size()) : value.type_name()));
  }
  Eigen::Matrix4d matrix;
  for (int r = 0; r < 4; ++r) {
    const nlohmann::json& row = value[static_cast<size_t>(r)];
    if (!row.is_array() || row.size() != 4) {
      throw InputError(where + ": row " + std::to_string(r) + " is not a list of 4 numbers");
    }
    for (int c = 0; c < 4; ++c) {
      const nlohmann::json& element = row[static_cast<size_t>(c)];
      const std::string element_where =
          where + ": element (" + std::to_string(r) + ", " + std::to_string(c) + ")";
      if (!element.is_number()) throw InputError(element_where + " is not a number: " + JsonExcerpt(element));
      matrix(r, c) = element.get<double>();
      if (!std::isfinite(matrix(r, c))) throw InputError(element_where + " is not finite");
    }
  }
  const Eigen::RowVector4d expected_bottom(0.0, 0.0, 0.0, 1.0);
  if ((matrix.row(3) - expected_bottom).cwiseAbs().maxCoeff() > 1e-9) {
    throw InputError(where + ": bottom row is [" + ShortNumber(matrix(3, 0)) + ", " + ShortNumber(matrix(3, 1)) + ", " +
         ShortNumber(matrix(3, 2)) + ", " + ShortNumber(matrix(3, 3)) + "], expected [0, 0, 0, 1]");
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = matrix.topLeftCorner<3, 3>();
  pose.translation() = matrix.topRightCorner<3, 1>();
  ValidatePose(pose, where);
  return pose;
}

}  // namespace

std::vector<calib::Station> ReadMoveItSamples(const std::string& path) {
  const nlohmann::json root = ReadJsonFile(path);
  if (!root.is_array()) {
    throw InputError(path + ": expected a JSON list of [eef_wrt_world, obj_wrt_sensor] samples, found " +
         std::string(root.type_name()));
  }
  std::vector<calib::Station> stations;
  for (size_t k = 0; k < root.size(); ++k) {
    const nlohmann::json& item = root[k];
    const std::string where = path + ": item [" + std::to_string(k) + "]";
    if (!item.is_array() || item.size() != 2) {
      throw InputError(where + ": expected [eef_wrt_world, obj_wrt_sensor], found " +
           (item.is_array() ? "a list of " + std::to_string(item.size())
                            : std::string(item.type_name())));
    }
    calib::Station station;
    station.fMe = ReadJsonPose(item[0], where + "[0] (eef_wrt_world)");
    station.cMo = ReadJsonPose(item[1], where + "[1] (obj_wrt_sensor)");
    stations.push_back(station);
  }
  if (const auto duplicate = FindDuplicateStations(stations)) {
    throw InputError(path + ": item [" + std::to_string(duplicate->second) + "] is identical to item [" +
         std::to_string(duplicate->first) + "] (within " + ShortNumber(kDuplicateTolerance) + ")");
  }
  if (static_cast<int>(stations.size()) < kMinimumStations) {
    throw InputError(path + ": " + std::to_string(stations.size()) + " sample(s); at least " +
         std::to_string(kMinimumStations) + " are needed");
  }
  return stations;
}

}  // namespace eyeloop::io
