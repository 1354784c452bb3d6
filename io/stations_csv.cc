#include "io/stations_csv.h"

#include "core/file_io.h"
#include "core/pose.h"
#include "core/text.h"
#include "io/station_checks.h"

#include <Eigen/Geometry>

#include <cmath>
#include <string_view>

namespace eyeloop::io {
namespace {

// The columns of a pose CSV: 7 per pose (tx, ty, tz, qw, qx, qy, qz), named <pose>_<field>.
std::vector<std::string> PoseColumnNames(const std::vector<std::string>& pose_names) {
  std::vector<std::string> columns;
  for (const std::string& pose : pose_names) {
    for (const char* field : {"tx", "ty", "tz", "qw", "qx", "qy", "qz"}) {
      columns.push_back(pose + "_" + field);
    }
  }
  return columns;
}

std::string JoinCommas(const std::vector<std::string>& columns) {
  std::string line;
  for (const std::string& column : columns) line += (line.empty() ? "" : ",") + column;
  return line;
}

bool LooksLikeDataLine(std::string_view content, size_t column_count) {
  const std::vector<std::string_view> fields = Split(content, ',');
  if (fields.size() != column_count) return false;
  double value = 0.0;
  for (std::string_view field : fields) {
    if (ParseDouble(Trim(field), &value) != NumberStatus::kOk) return false;
  }
  return true;
}

// " (column 11 is 'cMo_qW', expected 'cMo_qw')": where a wrong header first departs from ours.
std::string HeaderDifference(std::string_view found, const std::vector<std::string>& columns) {
  const std::vector<std::string_view> fields = Split(found, ',');
  for (size_t k = 0; k < fields.size() && k < columns.size(); ++k) {
    if (Trim(fields[k]) != columns[k]) {
      return " (column " + std::to_string(k + 1) + " is " + Quote(Trim(fields[k])) +
             ", expected '" + columns[k] + "')";
    }
  }
  if (fields.size() != columns.size()) {
    return " (" + std::to_string(fields.size()) + " columns, expected " +
           std::to_string(columns.size()) + ")";
  }
  return std::string();
}

// One pose from 7 CSV values (tx, ty, tz, qw, qx, qy, qz); `name` is "fMe" or "cMo".
Eigen::Isometry3d CsvPose(const double* values, const std::string& where, const std::string& name) {
  const Eigen::Vector3d translation(values[0], values[1], values[2]);
  const Eigen::Vector4d wxyz(values[3], values[4], values[5], values[6]);
  const double norm = wxyz.norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
    throw InputError(where + ": " + name + " quaternion has norm " + ShortNumber(norm) + " (expected 1 within " +
         ShortNumber(kQuaternionNormTolerance) + ")");
  }
  return PoseFromTranslationQuaternion(translation, wxyz);
}

void AppendCsvPose(const Eigen::Isometry3d& pose, std::string* out) {
  const Eigen::Vector3d& t = pose.translation();
  const Eigen::Vector4d q = QuaternionWxyz(pose.linear());
  for (int i = 0; i < 3; ++i) *out += RoundTripNumber(t[i]) + ",";
  for (int i = 0; i < 4; ++i) *out += RoundTripNumber(q[i]) + (i < 3 ? "," : "");
}

// The rows of a pose CSV whose header names `pose_names`' columns (PoseColumnNames), with the
// 1-based line of each row and the file's last line.
struct PoseCsv {
  std::vector<std::vector<Eigen::Isometry3d>> rows;
  std::vector<int> lines;
  int last_line = 0;
};

// `what` names the rows in messages ("stations", "robot poses").
PoseCsv ReadPoseCsv(const std::string& path, const std::vector<std::string>& pose_names,
                    const std::string& what) {
  const std::vector<std::string> columns = PoseColumnNames(pose_names);
  const std::string header = JoinCommas(columns);
  PoseCsv csv;
  bool have_header = false;
  int line_number = 0;
  for (const ContentLine& line : ReadContentLines(path, &line_number)) {
    const std::string_view content = line.text;
    const std::string where = FileAndLine(path, line.number);
    if (!have_header) {
      if (content != header) {
        if (LooksLikeDataLine(content, columns.size())) {
          throw InputError(where + ": missing header line; expected '" + header + "' before the " + what);
        }
        throw InputError(where + ": wrong header; expected '" + header + "', found " + Quote(content) +
             HeaderDifference(content, columns));
      }
      have_header = true;
      continue;
    }
    const std::vector<std::string_view> fields = Split(content, ',');
    if (fields.size() != columns.size()) {
      throw InputError(where + ": " + std::to_string(fields.size()) + " columns, expected " +
           std::to_string(columns.size()) + " (" + header + ")");
    }
    std::vector<double> values(columns.size());
    for (size_t k = 0; k < columns.size(); ++k) {
      values[k] = ParseFiniteNumber(Trim(fields[k]), where, "column " + columns[k]);
      if (k % 7 < 3) CheckTranslationBound(values[k], where + ": column " + columns[k]);
    }
    std::vector<Eigen::Isometry3d> poses;
    for (size_t p = 0; p < pose_names.size(); ++p) {
      poses.push_back(CsvPose(values.data() + 7 * p, where, pose_names[p]));
    }
    csv.rows.push_back(poses);
    csv.lines.push_back(line.number);
  }
  if (!have_header) {
    throw InputError(FileAndLine(path, std::max(line_number, 1)) + ": no header line (the file is empty or all " +
         "comments); expected '" + header + "'");
  }
  csv.last_line = std::max(line_number, 1);
  return csv;
}

}  // namespace

std::vector<calib::Station> ReadStationsCsv(const std::string& path) {
  const PoseCsv csv = ReadPoseCsv(path, {"fMe", "cMo"}, "stations");
  std::vector<calib::Station> stations;
  for (const std::vector<Eigen::Isometry3d>& row : csv.rows) {
    calib::Station station;
    station.fMe = row[0];
    station.cMo = row[1];
    stations.push_back(station);
  }
  if (const auto duplicate = FindDuplicateStations(stations)) {
    throw InputError(FileAndLine(path, csv.lines[duplicate->second]) + ": station identical to the one on line " +
         std::to_string(csv.lines[duplicate->first]) + " (within " + ShortNumber(kDuplicateTolerance) +
         ")");
  }
  if (static_cast<int>(stations.size()) < kMinimumStations) {
    throw InputError(FileAndLine(path, csv.last_line) + ": end of file after " + std::to_string(stations.size()) +
         " station(s); at least " + std::to_string(kMinimumStations) + " are needed");
  }
  return stations;
}

std::vector<Eigen::Isometry3d> ReadRobotPosesCsv(const std::string& path) {
  const PoseCsv csv = ReadPoseCsv(path, {"fMe"}, "robot poses");
  std::vector<Eigen::Isometry3d> poses;
  for (const std::vector<Eigen::Isometry3d>& row : csv.rows) poses.push_back(row[0]);
  if (const auto duplicate = FindDuplicatePoses(poses)) {
    throw InputError(FileAndLine(path, csv.lines[duplicate->second]) + ": robot pose identical to the one on line " +
         std::to_string(csv.lines[duplicate->first]) + " (within " + ShortNumber(kDuplicateTolerance) +
         "): no motion between them");
  }
  if (static_cast<int>(poses.size()) < kMinimumStations) {
    throw InputError(FileAndLine(path, csv.last_line) + ": end of file after " + std::to_string(poses.size()) +
         " robot pose(s); at least " + std::to_string(kMinimumStations) + " are needed");
  }
  return poses;
}

void WriteStationsCsv(const std::string& path, const std::vector<calib::Station>& stations) {
  std::string content = std::string(kStationsCsvHeader) + "\n";
  for (size_t i = 0; i < stations.size(); ++i) {
    const std::string where = path + ": station " + std::to_string(i);
    ValidatePose(stations[i].fMe, where + " fMe");
    ValidatePose(stations[i].cMo, where + " cMo");
    AppendCsvPose(stations[i].fMe, &content);
    content += ",";
    AppendCsvPose(stations[i].cMo, &content);
    content += "\n";
  }
  WriteFileAtomically(path, content);
}

void WriteRobotPosesCsv(const std::string& path, const std::vector<Eigen::Isometry3d>& fMe) {
  std::string content = std::string(kRobotPosesCsvHeader) + "\n";
  for (size_t i = 0; i < fMe.size(); ++i) {
    ValidatePose(fMe[i], path + ": robot pose " + std::to_string(i) + " fMe");
    AppendCsvPose(fMe[i], &content);
    content += "\n";
  }
  WriteFileAtomically(path, content);
}

}  // namespace eyeloop::io
