#include "io/visp_pose_yaml.h"

#include "core/file_io.h"
#include "core/pose.h"
#include "core/text.h"
#include "io/station_checks.h"

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoseVector.h>

#include <algorithm>
#include <charconv>
#include <exception>
#include <filesystem>
#include <map>
#include <sstream>
#include <string_view>
#include <system_error>

namespace eyeloop::io {
namespace {

namespace fs = std::filesystem;

constexpr int kPoseVectorSize = 6;

// "rows: 6" -> 6; mirrors loadYAML's "key then number" reading, but strictly.
int ParseDimension(const std::string& line, const std::string& key, const std::string& where) {
  std::istringstream stream(line);
  std::string token, number, extra;
  stream >> token >> number;
  int value = -1;
  const char* end = number.data() + number.size();
  const std::from_chars_result result = std::from_chars(number.data(), end, value);
  if (token != key || number.empty() || result.ec != std::errc() || result.ptr != end ||
      value < 0 || (stream >> extra)) {
    throw InputError(where + ": expected '" + key + " <count>', found " + Quote(line));
  }
  return value;
}

struct PoseFileValue {
  int line = 0;
  std::string text;
  double value = 0.0;
};

// Checks that `path` is laid out exactly as vpPoseVector::saveYAML writes it, which is what
// vpPoseVector::loadYAML reads correctly, and returns its 6 values with their lines.
std::vector<PoseFileValue> CheckPoseFileLayout(const std::string& path) {
  // Read whole (ReadFileText bounds the size), so that no line of an endless input can grow
  // without bound.
  const std::string text = ReadFileText(path);
  if (text.compare(0, kUtf8ByteOrderMark.size(), kUtf8ByteOrderMark) == 0) {
    throw InputError(FileAndLine(path, 1) +
                     ": the file starts with a UTF-8 byte-order mark, which ViSP's "
                     "vpPoseVector::loadYAML cannot read; save it without one");
  }
  std::istringstream file(text);
  int rows = -1, cols = -1, rows_line = 0;
  bool in_data = false;
  size_t bracket_column = std::string::npos;
  std::vector<PoseFileValue> values;
  std::string line;
  int line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    StripCarriageReturn(line);
    const std::string where = FileAndLine(path, line_number);
    if (!in_data) {
      // As in loadYAML, only lines starting with "rows:", "cols:" or "data:" count; others are
      // header lines that saveYAML may have written.
      if (line.compare(0, 5, "rows:") == 0) {
        if (rows >= 0) throw InputError(where + ": a second 'rows:' line");
        rows = ParseDimension(line, "rows:", where);
        rows_line = line_number;
      } else if (line.compare(0, 5, "cols:") == 0) {
        if (cols >= 0) throw InputError(where + ": a second 'cols:' line");
        cols = ParseDimension(line, "cols:", where);
        if (rows_line == 0) rows_line = line_number;
      } else if (line.compare(0, 5, "data:") == 0) {
        if (!Trim(std::string_view(line).substr(5)).empty()) {
          throw InputError(where + ": expected 'data:' alone on its line, the values on the lines below");
        }
        if (rows < 0 || cols < 0) {
          throw InputError(where + ": 'data:' before the 'rows:' and 'cols:' lines; not a vpPoseVector file");
        }
        if (rows != kPoseVectorSize || cols != 1) {
          throw InputError(FileAndLine(path, rows_line) + ": rows: " + std::to_string(rows) +
               ", cols: " + std::to_string(cols) + "; a vpPoseVector file has rows: 6, cols: 1");
        }
        in_data = true;
      }
      continue;
    }
    // A data line: "<indent>- [<value>]".
    if (Trim(line).empty()) {
      throw InputError(where + ": blank line in the data block (ViSP's loadYAML cannot read it)");
    }
    if (values.size() == kPoseVectorSize) {
      throw InputError(where + ": more than 6 data lines; a vpPoseVector holds tx, ty, tz, tux, tuy, tuz");
    }
    const size_t dash = line.find_first_not_of(' ');
    const size_t open = line.find('[');
    const size_t close = line.find(']');
    const bool well_formed = line[dash] == '-' && open != std::string::npos && open > dash &&
                             line.find_first_not_of(' ', dash + 1) == open &&
                             close != std::string::npos && close > open &&
                             Trim(std::string_view(line).substr(close + 1)).empty();
    if (!well_formed) throw InputError(where + ": expected a data line '  - [<number>]', found " + Quote(line));
    if (bracket_column == std::string::npos) bracket_column = open;
    if (open != bracket_column) {
      // loadYAML takes the value's column from the first data line for all of them.
      throw InputError(where + ": '[' in column " + std::to_string(open + 1) + " but in column " +
           std::to_string(bracket_column + 1) +
           " on the first data line (ViSP's loadYAML would misread it)");
    }
    const std::string_view inside = Trim(std::string_view(line).substr(open + 1, close - open - 1));
    if (inside.find(',') != std::string_view::npos) {
      throw InputError(where + ": " + Quote(inside) + ": more than one value on a line (cols: 1)");
    }
    PoseFileValue value;
    value.line = line_number;
    value.text = std::string(inside);
    value.value = ParseFiniteNumber(inside, where, "value");
    static const char* const kTranslationNames[] = {"tx", "ty", "tz"};
    if (values.size() < 3) {
      CheckTranslationBound(value.value, where + ": value " + kTranslationNames[values.size()]);
    }
    values.push_back(value);
  }
  if (!in_data) {
    throw InputError(FileAndLine(path, std::max(line_number, 1)) +
         ": end of file without a 'data:' line; not a vpPoseVector YAML file");
  }
  if (values.size() != kPoseVectorSize) {
    throw InputError(FileAndLine(path, line_number) + ": " + std::to_string(values.size()) +
         " data values, expected 6 (tx, ty, tz, tux, tuy, tuz)");
  }
  return values;
}

struct PoseFileName {
  std::string kind;  // "fPe", "rPe" or "cPo"
  long index = 0;
};

// "pose_fPe_12.yaml" -> {fPe, 12}; none for other names. Throws for an index too long to be one.
std::optional<PoseFileName> ParsePoseFileName(const std::string& name, const std::string& path) {
  const std::string prefix = "pose_", suffix = ".yaml";
  if (name.size() <= prefix.size() + 4 + suffix.size() || name.compare(0, 5, prefix) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0 || name[8] != '_') {
    return std::nullopt;
  }
  PoseFileName parsed;
  parsed.kind = name.substr(5, 3);
  if (parsed.kind != "fPe" && parsed.kind != "rPe" && parsed.kind != "cPo") return std::nullopt;
  const std::string digits = name.substr(9, name.size() - 9 - suffix.size());
  if (digits.empty() ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  const std::from_chars_result result =
      std::from_chars(digits.data(), digits.data() + digits.size(), parsed.index);
  if (result.ec != std::errc() || parsed.index > 1000000000L) {
    throw InputError(path + ": index " + digits + " is too large");
  }
  return parsed;
}

std::string PoseFileNameFor(const std::string& kind, long index) {
  return "pose_" + kind + "_" + std::to_string(index) + ".yaml";
}

// The ViSP pose files of `folder`: kind ("fPe", "rPe", "cPo") -> index -> file name, indices
// in numeric order.
using PoseFiles = std::map<std::string, std::map<long, std::string>>;

PoseFiles ListPoseFiles(const std::string& folder) {
  const fs::path directory(folder);
  std::error_code error;
  const fs::file_status status = fs::status(directory, error);
  if (status.type() == fs::file_type::not_found) throw InputError(folder + ": folder does not exist");
  if (error) throw InputError(folder + ": cannot access the folder: " + error.message());
  if (!fs::is_directory(status)) throw InputError(folder + ": not a folder");

  PoseFiles files;
  fs::directory_iterator entries(directory, error);
  if (error) throw InputError(folder + ": cannot list the folder: " + error.message());
  for (const fs::directory_entry& entry : entries) {
    const std::string name = entry.path().filename().string();
    const std::string path = (directory / name).string();
    const std::optional<PoseFileName> parsed = ParsePoseFileName(name, path);
    if (!parsed) continue;
    std::error_code ignored;
    if (!entry.is_regular_file(ignored)) throw InputError(path + ": not a regular file");
    std::map<long, std::string>& kind_files = files[parsed->kind];
    const auto [existing, inserted] = kind_files.emplace(parsed->index, name);
    if (!inserted) {
      const std::string first = std::min(existing->second, name);
      const std::string second = std::max(existing->second, name);
      throw InputError(folder + ": " + first + " and " + second + " both give index " +
           std::to_string(parsed->index));
    }
  }
  return files;
}

// The robot pose files: pose_fPe_<i>.yaml or pose_rPe_<i>.yaml, never both.
struct RobotPoseFiles {
  std::string kind;  // "fPe" or "rPe"
  std::map<long, std::string> files;
};

RobotPoseFiles RobotFiles(const std::string& folder, PoseFiles& files) {
  const std::map<long, std::string>& f_files = files["fPe"];
  const std::map<long, std::string>& r_files = files["rPe"];
  if (!f_files.empty() && !r_files.empty()) {
    throw InputError(folder + ": both pose_fPe_<i>.yaml (" + std::to_string(f_files.size()) +
         " files) and pose_rPe_<i>.yaml (" + std::to_string(r_files.size()) +
         " files) are present; ambiguous which are the robot poses");
  }
  return r_files.empty() ? RobotPoseFiles{"fPe", f_files} : RobotPoseFiles{"rPe", r_files};
}

}  // namespace

Eigen::Isometry3d ReadVispPose(const std::string& path) {
  const std::vector<PoseFileValue> values = CheckPoseFileLayout(path);
  vpPoseVector pose_vector;
  bool loaded = false;
  try {
    loaded = vpPoseVector::loadYAML(path, pose_vector);
  } catch (const std::exception& error) {
    throw InputError(path + ": ViSP's vpPoseVector::loadYAML failed: " + error.what());
  }
  if (!loaded || pose_vector.getRows() != kPoseVectorSize || pose_vector.getCols() != 1) {
    throw InputError(path + ": ViSP's vpPoseVector::loadYAML cannot read it");
  }
  for (int i = 0; i < kPoseVectorSize; ++i) {
    // loadYAML reads with atof, which follows the C locale's decimal separator.
    if (pose_vector[static_cast<unsigned>(i)] != values[i].value) {
      throw InputError(FileAndLine(path, values[i].line) + ": ViSP's loadYAML reads " +
           RoundTripNumber(pose_vector[static_cast<unsigned>(i)]) + " where the file says " + values[i].text +
           " (is the C locale's decimal separator not '.'?)");
    }
  }
  const vpHomogeneousMatrix visp_aMb(pose_vector);
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 4; ++c) aMb.matrix()(r, c) = visp_aMb[r][c];
  }
  ValidatePose(aMb, path);
  return aMb;
}

std::vector<calib::Station> ReadVispPoseFolder(const std::string& folder,
                                               std::vector<long>* station_indices) {
  PoseFiles files = ListPoseFiles(folder);
  const RobotPoseFiles robot = RobotFiles(folder, files);
  const std::map<long, std::string>& camera_files = files["cPo"];
  if (robot.files.empty() && camera_files.empty()) {
    throw InputError(folder + ": no ViSP pose files (pose_fPe_<i>.yaml or pose_rPe_<i>.yaml, with " +
         "pose_cPo_<i>.yaml)");
  }
  const std::string& robot_kind = robot.kind;
  const std::map<long, std::string>& robot_files = robot.files;

  std::vector<std::string> unmatched;
  for (const auto& [index, name] : robot_files) {
    if (camera_files.count(index) == 0) {
      unmatched.push_back("index " + std::to_string(index) + ": " + name + " has no " +
                          PoseFileNameFor("cPo", index));
    }
  }
  for (const auto& [index, name] : camera_files) {
    if (robot_files.count(index) == 0) {
      unmatched.push_back(
          "index " + std::to_string(index) + ": " + name + " has no " +
          PoseFileNameFor(robot_kind, index) +
          (robot_files.empty() ? " (or " + PoseFileNameFor("rPe", index) + ")" : std::string()));
    }
  }
  if (!unmatched.empty()) {
    std::string message = folder + ": ";
    if (robot_files.size() != camera_files.size()) {
      message += "unequal numbers of robot and camera poses (" +
                 std::to_string(robot_files.size()) + " robot, " +
                 std::to_string(camera_files.size()) + " camera)";
    } else {
      message += "robot and camera poses do not pair up by index";
    }
    constexpr size_t kMaxListed = 10;
    for (size_t i = 0; i < unmatched.size() && i < kMaxListed; ++i) {
      message += (i == 0 ? ": " : "; ") + unmatched[i];
    }
    if (unmatched.size() > kMaxListed) {
      message += "; and " + std::to_string(unmatched.size() - kMaxListed) + " more";
    }
    throw InputError(message);
  }

  std::vector<calib::Station> stations;
  std::vector<long> indices;
  for (const auto& [index, robot_name] : robot_files) {
    calib::Station station;
    station.fMe = ReadVispPose((fs::path(folder) / robot_name).string());
    station.cMo = ReadVispPose((fs::path(folder) / camera_files.at(index)).string());
    stations.push_back(station);
    indices.push_back(index);
  }
  if (const auto duplicate = FindDuplicateStations(stations)) {
    const long earlier = indices[duplicate->first], later = indices[duplicate->second];
    throw InputError(folder + ": station " + std::to_string(later) + " (" + PoseFileNameFor(robot_kind, later) +
         ", " + PoseFileNameFor("cPo", later) + ") is identical to station " +
         std::to_string(earlier) + " (" + PoseFileNameFor(robot_kind, earlier) + ", " +
         PoseFileNameFor("cPo", earlier) + ") within " + ShortNumber(kDuplicateTolerance));
  }
  if (static_cast<int>(stations.size()) < kMinimumStations) {
    throw InputError(folder + ": " + std::to_string(stations.size()) + " station(s); at least " +
         std::to_string(kMinimumStations) + " are needed");
  }
  if (station_indices) *station_indices = indices;
  return stations;
}

std::vector<Eigen::Isometry3d> ReadVispRobotPoseFolder(const std::string& folder) {
  PoseFiles files = ListPoseFiles(folder);
  const RobotPoseFiles robot = RobotFiles(folder, files);
  if (robot.files.empty()) {
    throw InputError(folder + ": no robot pose files (pose_fPe_<i>.yaml or pose_rPe_<i>.yaml)");
  }
  std::vector<Eigen::Isometry3d> poses;
  std::vector<long> indices;
  for (const auto& [index, name] : robot.files) {
    poses.push_back(ReadVispPose((fs::path(folder) / name).string()));
    indices.push_back(index);
  }
  if (const auto duplicate = FindDuplicatePoses(poses)) {
    throw InputError(folder + ": " + PoseFileNameFor(robot.kind, indices[duplicate->second]) +
         " is identical to " + PoseFileNameFor(robot.kind, indices[duplicate->first]) + " within " +
         ShortNumber(kDuplicateTolerance) + ": no motion between them");
  }
  if (static_cast<int>(poses.size()) < kMinimumStations) {
    throw InputError(folder + ": " + std::to_string(poses.size()) + " robot pose(s); at least " +
         std::to_string(kMinimumStations) + " are needed");
  }
  return poses;
}

void WriteVispPose(const std::string& path, const Eigen::Isometry3d& aMb) {
  ValidatePose(aMb, path);
  // Theta-u through Eigen's quaternion: accurate for every angle up to pi.
  const Eigen::AngleAxisd rotation(Eigen::Quaterniond(aMb.linear()).normalized());
  const Eigen::Vector3d theta_u = rotation.axis() * rotation.angle();
  const Eigen::Vector3d& translation = aMb.translation();
  const std::array<double, kPoseVectorSize> values = {
      translation.x(), translation.y(), translation.z(), theta_u.x(), theta_u.y(), theta_u.z()};
  // Exactly vpArray2D::saveYAML's layout for a 6x1 array without a header.
  std::string content = "rows: 6\ncols: 1\ndata: \n";
  for (double value : values) content += "  - [" + RoundTripNumber(value + 0.0) + "]\n";
  WriteFileAtomically(path, content);
}

}  // namespace eyeloop::io
