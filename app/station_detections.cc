#include "app/station_detections.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <map>

namespace eyeloop::app {
namespace {

bool IsOutlier(const std::vector<int>& outliers, size_t station) {
  return std::find(outliers.begin(), outliers.end(), static_cast<int>(station)) != outliers.end();
}

template <typename T>
T Median(std::vector<T> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace

std::optional<StationDetections> ReadStationDetections(const std::string& folder,
                                                       const std::vector<long>& indices) {
  const std::filesystem::path path = std::filesystem::path(folder) / io::kTargetDetectionsFile;
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return std::nullopt;
  StationDetections result;
  result.path = path.string();
  result.indices = indices;
  std::map<long, io::TargetDetection> by_index;
  for (io::TargetDetection& detection : io::ReadTargetDetections(result.path)) {
    by_index.emplace(detection.index, std::move(detection));
  }
  for (const long index : indices) {
    const auto found = by_index.find(index);
    result.detections.push_back(
        found == by_index.end() ? std::nullopt : std::optional<io::TargetDetection>(found->second));
  }
  return result;
}

void PrintStationDetections(std::ostream& out, const StationDetections& detections,
                            const std::vector<int>& outliers) {
  std::vector<int> points;
  std::vector<double> rms;
  size_t worst = 0;
  std::vector<long> without;
  for (size_t k = 0; k < detections.detections.size(); ++k) {
    const std::optional<io::TargetDetection>& detection = detections.detections[k];
    if (!detection) {
      without.push_back(detections.indices[k]);
      continue;
    }
    if (rms.empty() ||
        detection->reprojection_rms_px > detections.detections[worst]->reprojection_rms_px) {
      worst = k;
    }
    points.push_back(detection->points);
    rms.push_back(detection->reprojection_rms_px);
  }
  out << "target detections (" << detections.path << "): " << rms.size() << " of "
      << detections.detections.size() << " stations";
  if (!rms.empty()) {
    const io::TargetDetection& largest = *detections.detections[worst];
    out << ", " << *std::min_element(points.begin(), points.end()) << ".."
        << *std::max_element(points.begin(), points.end()) << " points per pose (median "
        << Median(points) << "), reprojection RMS median " << std::fixed << std::setprecision(3)
        << Median(rms) << " px, largest " << largest.reprojection_rms_px << " px at station "
        << worst << " (" << largest.image << ")" << std::defaultfloat;
  }
  out << "\n";
  for (const int station : outliers) {
    const size_t k = static_cast<size_t>(station);
    if (k >= detections.detections.size()) continue;
    out << "  station " << station << " (index " << detections.indices[k];
    if (const std::optional<io::TargetDetection>& detection = detections.detections[k]) {
      out << ", " << detection->image << ": " << detection->points << " points, RMS " << std::fixed
          << std::setprecision(3) << detection->reprojection_rms_px << " px" << std::defaultfloat;
    }
    out << ") was left out as an outlier\n";
  }
  if (!without.empty()) {
    out << "  no line for index";
    for (const long index : without) out << " " << index;
    out << " (pose files from another run of eyeloop poses?)\n";
  }
}

nlohmann::ordered_json StationDetectionsToJson(const StationDetections& detections,
                                               const std::vector<int>& outliers) {
  nlohmann::ordered_json stations = nlohmann::ordered_json::array();
  for (size_t k = 0; k < detections.detections.size(); ++k) {
    nlohmann::ordered_json station = {{"station", k}, {"index", detections.indices[k]}};
    if (const std::optional<io::TargetDetection>& detection = detections.detections[k]) {
      station["image"] = detection->image;
      station["points"] = detection->points;
      station["rejected_points"] = detection->rejected_points;
      station["reprojection_rms_px"] = detection->reprojection_rms_px;
    }
    station["outlier"] = IsOutlier(outliers, k);
    stations.push_back(station);
  }
  return {{"file", detections.path}, {"stations", stations}};
}

}  // namespace eyeloop::app
