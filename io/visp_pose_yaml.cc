#include "io/visp_pose_yaml.h"

#include "core/file_io.h"
#include "core/pose.h"
#include "core/text.h"
#include "io/pose_file_pattern.h"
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
#include <tuple>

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

// The file of `pattern` for `index`, for messages.
std::string NameFor(const PoseFilePattern& pattern, long index) { return pattern.NameFor(index); }

// The series of `kinds` in `folder` to read: `given` (a pattern, `option`'s value), or the only
// one found, or among several the one whose prefix is `preferred_prefix`.
std::optional<PoseFilePattern> ChooseSeries(const std::string& folder, const std::string& given,
                                            const std::vector<std::string>& kinds,
                                            const std::string& option,
                                            const std::string& preferred_prefix = "") {
  if (!given.empty()) return PoseFilePattern::Parse(given, option);
  const std::map<std::string, int> series = FindPoseFileSeries(folder, kinds);
  if (series.empty()) return std::nullopt;
  if (series.size() == 1) return PoseFilePattern::Parse(series.begin()->first, option);
  std::optional<std::string> preferred;
  int preferred_count = 0;
  std::string listed;
  for (const auto& [text, count] : series) {
    listed += (listed.empty() ? "" : ", ") + text + " (" + std::to_string(count) + " files)";
    if (!preferred_prefix.empty() && text.rfind(preferred_prefix + "pose_", 0) == 0) {
      preferred = text;
      ++preferred_count;
    }
  }
  if (preferred && preferred_count == 1) return PoseFilePattern::Parse(*preferred, option);
  throw InputError(folder + ": " + listed + " are present; ambiguous which to read: give " +
                   option + " PATTERN");
}

// The prefix of a detected or given ViSP-style pattern ("franka_" of
// "franka_pose_rPe_%d.yaml"), "" when it has none or is not one.
std::string PrefixOf(const PoseFilePattern& pattern) {
  const size_t at = pattern.text().rfind("pose_");
  return at == std::string::npos ? "" : pattern.text().substr(0, at);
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
                                               std::vector<long>* station_indices,
                                               const PoseFolderPatterns& patterns) {
  const std::optional<PoseFilePattern> robot =
      ChooseSeries(folder, patterns.robot, {"fPe", "rPe"}, "--robot-pattern");
  const std::optional<PoseFilePattern> camera = ChooseSeries(
      folder, patterns.camera, {"cPo"}, "--camera-pattern", robot ? PrefixOf(*robot) : "");
  if (!robot && !camera) {
    throw InputError(folder +
                     ": no ViSP pose files (pose_fPe_%d.yaml or pose_rPe_%d.yaml, with "
                     "pose_cPo_%d.yaml, any prefix; or give --robot-pattern and "
                     "--camera-pattern); its files: " +
                     ListFolderFiles(folder));
  }
  const std::map<long, std::string> robot_files =
      robot ? FilesOfPattern(folder, *robot) : std::map<long, std::string>();
  const std::map<long, std::string> camera_files =
      camera ? FilesOfPattern(folder, *camera) : std::map<long, std::string>();
  for (const auto& [pattern, files, option] :
       {std::make_tuple(robot, &robot_files, "--robot-pattern"),
        std::make_tuple(camera, &camera_files, "--camera-pattern")}) {
    if (pattern && files->empty()) {
      throw InputError(folder + ": no file matches " + option + " " + Quote(pattern->text()) +
                       "; its files: " + ListFolderFiles(folder));
    }
  }
  const PoseFilePattern robot_names =
      robot.value_or(PoseFilePattern::Parse("pose_fPe_%d.yaml", "--robot-pattern"));
  const PoseFilePattern camera_names =
      camera.value_or(PoseFilePattern::Parse("pose_cPo_%d.yaml", "--camera-pattern"));

  std::vector<std::string> unmatched;
  for (const auto& [index, name] : robot_files) {
    if (camera_files.count(index) == 0) {
      unmatched.push_back("index " + std::to_string(index) + ": " + name + " has no " +
                          NameFor(camera_names, index));
    }
  }
  for (const auto& [index, name] : camera_files) {
    if (robot_files.count(index) == 0) {
      unmatched.push_back(
          "index " + std::to_string(index) + ": " + name + " has no " +
          NameFor(robot_names, index) +
          (robot ? std::string() : " (or pose_rPe_" + std::to_string(index) + ".yaml)"));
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
    throw InputError(folder + ": station " + std::to_string(later) + " (" +
                     NameFor(robot_names, later) + ", " + NameFor(camera_names, later) +
                     ") is identical to station " + std::to_string(earlier) + " (" +
                     NameFor(robot_names, earlier) + ", " + NameFor(camera_names, earlier) +
                     ") within " + ShortNumber(kDuplicateTolerance));
  }
  if (static_cast<int>(stations.size()) < kMinimumStations) {
    throw InputError(folder + ": " + std::to_string(stations.size()) + " station(s); at least " +
                     std::to_string(kMinimumStations) + " are needed");
  }
  if (station_indices) *station_indices = indices;
  return stations;
}

std::vector<Eigen::Isometry3d> ReadVispRobotPoseFolder(const std::string& folder,
                                                       const std::string& robot_pattern) {
  const std::optional<PoseFilePattern> robot =
      ChooseSeries(folder, robot_pattern, {"fPe", "rPe"}, "--robot-pattern");
  if (!robot) {
    throw InputError(folder +
                     ": no robot pose files (pose_fPe_%d.yaml or pose_rPe_%d.yaml, any "
                     "prefix; or give --robot-pattern); its files: " +
                     ListFolderFiles(folder));
  }
  const std::map<long, std::string> files = FilesOfPattern(folder, *robot);
  if (files.empty()) {
    throw InputError(folder + ": no file matches --robot-pattern " + Quote(robot->text()) +
                     "; its files: " + ListFolderFiles(folder));
  }
  std::vector<Eigen::Isometry3d> poses;
  std::vector<long> indices;
  for (const auto& [index, name] : files) {
    poses.push_back(ReadVispPose((fs::path(folder) / name).string()));
    indices.push_back(index);
  }
  if (const auto duplicate = FindDuplicatePoses(poses)) {
    throw InputError(folder + ": " + NameFor(*robot, indices[duplicate->second]) +
                     " is identical to " + NameFor(*robot, indices[duplicate->first]) + " within " +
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
