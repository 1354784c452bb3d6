#include "calib/station_io.h"

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoseVector.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

namespace eyeloop::calib {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& message) { throw InputError(message); }

std::string ErrnoText(int error) { return std::generic_category().message(error); }

// Numbers in messages: short, %g.
std::string Short(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

// Numbers in files: %.17g (every double round-trips), independent of the C locale.
std::string Full(double value) {
  char buffer[32];
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 17);
  return std::string(buffer, result.ptr);
}

std::string At(const std::string& path, int line) { return path + ":" + std::to_string(line); }

// A piece of the user's file for a message, quoted and cut short if long.
std::string Quote(std::string_view text) {
  constexpr size_t kMaxLength = 120;
  if (text.size() <= kMaxLength) return "'" + std::string(text) + "'";
  return "'" + std::string(text.substr(0, kMaxLength)) + "...'";
}

std::string_view Trim(std::string_view text) {
  const auto is_blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!text.empty() && is_blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank(text.back())) text.remove_suffix(1);
  return text;
}

void StripCarriageReturn(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

enum class NumberStatus { kOk, kNotANumber, kOutOfRange };

// The whole of `text` as a double; std::from_chars, so the C locale's decimal separator cannot
// change the value. A leading '+' is accepted (from_chars refuses it). NaN and Inf parse: the
// callers reject them with their own message.
NumberStatus ParseDouble(std::string_view text, double* value) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
      return NumberStatus::kNotANumber;
    }
  }
  if (text.empty()) return NumberStatus::kNotANumber;
  const char* end = text.data() + text.size();
  const std::from_chars_result result = std::from_chars(text.data(), end, *value);
  if (result.ec == std::errc::result_out_of_range && result.ptr == end) {
    return NumberStatus::kOutOfRange;
  }
  if (result.ec != std::errc() || result.ptr != end) return NumberStatus::kNotANumber;
  return NumberStatus::kOk;
}

// Parses `text` as a finite double or throws "<where>: <what> <problem>".
double ParseFiniteNumber(std::string_view text, const std::string& where, const std::string& what) {
  double value = 0.0;
  if (text.empty()) Fail(where + ": " + what + " is empty");
  switch (ParseDouble(text, &value)) {
    case NumberStatus::kNotANumber:
      Fail(where + ": " + what + ": " + Quote(text) + " is not a number");
    case NumberStatus::kOutOfRange:
      Fail(where + ": " + what + ": " + Quote(text) + " is out of the range of a double");
    case NumberStatus::kOk:
      break;
  }
  if (!std::isfinite(value)) Fail(where + ": " + what + " is " + Quote(text) + ", not finite");
  return value;
}

bool StationsEqual(const Station& a, const Station& b) {
  return (a.fMe.matrix() - b.fMe.matrix()).cwiseAbs().maxCoeff() <= kDuplicateTolerance &&
         (a.cMo.matrix() - b.cMo.matrix()).cwiseAbs().maxCoeff() <= kDuplicateTolerance;
}

// The duplicate pair (earlier, later) with the smallest later index, then the smallest earlier
// index; none if all stations differ. Sorting by one coordinate keeps this near O(N log N).
std::optional<std::pair<size_t, size_t>> FindDuplicate(const std::vector<Station>& stations) {
  std::vector<size_t> order(stations.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto key = [&](size_t i) { return stations[i].fMe.translation().x(); };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key(a) < key(b); });
  std::optional<std::pair<size_t, size_t>> best;
  for (size_t a = 0; a < order.size(); ++a) {
    for (size_t b = a + 1; b < order.size() && key(order[b]) - key(order[a]) <= kDuplicateTolerance;
         ++b) {
      if (!StationsEqual(stations[order[a]], stations[order[b]])) continue;
      const std::pair<size_t, size_t> pair(std::min(order[a], order[b]),
                                           std::max(order[a], order[b]));
      if (!best || pair.second < best->second ||
          (pair.second == best->second && pair.first < best->first)) {
        best = pair;
      }
    }
  }
  return best;
}

// The first duplicate pair of robot poses, as FindDuplicate finds duplicate stations.
std::optional<std::pair<size_t, size_t>> FindDuplicatePose(
    const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<Station> stations(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) stations[i].fMe = poses[i];
  return FindDuplicate(stations);
}

// Writes `content` to a new temporary file next to `path`, flushes it to disk, then renames it
// over `path`: readers see the old file or the new one, never a part.
void WriteFileAtomicallyImpl(const std::string& path, const std::string& content) {
  const fs::path target(path);
  if (!target.has_filename()) Fail(path + ": cannot write: not a file name");
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  static std::atomic<unsigned> counter{0};
  std::string temporary;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    temporary = (folder / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) +
                           "-" + std::to_string(counter++)))
                    .string();
    fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) {
      Fail(path + ": cannot write: cannot create a temporary file in " + folder.string() + ": " +
           ErrnoText(errno));
    }
  }
  if (fd < 0) Fail(path + ": cannot write: no free temporary file name in " + folder.string());

  const auto give_up = [&](const std::string& step, int error) {
    ::close(fd);
    ::unlink(temporary.c_str());
    Fail(path + ": cannot write: " + step + ": " + ErrnoText(error));
  };
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      give_up("write", errno);
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) give_up("fsync", errno);
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    Fail(path + ": cannot write: close: " + ErrnoText(error));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    Fail(path + ": cannot write: rename: " + ErrnoText(error));
  }
}

// Opens `path` for reading or throws "<path>: cannot open file: <reason>".
std::ifstream OpenForReading(const std::string& path) {
  std::error_code ignored;
  if (fs::is_directory(path, ignored)) Fail(path + ": cannot open file: it is a folder");
  errno = 0;
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    Fail(path + ": cannot open file" + (errno != 0 ? ": " + ErrnoText(errno) : std::string()));
  }
  return file;
}

// ---- CSV ----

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

std::vector<std::string_view> SplitCommas(std::string_view text) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(text.substr(start));
      return fields;
    }
    fields.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
}

bool LooksLikeDataLine(std::string_view content, size_t column_count) {
  const std::vector<std::string_view> fields = SplitCommas(content);
  if (fields.size() != column_count) return false;
  double value = 0.0;
  for (std::string_view field : fields) {
    if (ParseDouble(Trim(field), &value) != NumberStatus::kOk) return false;
  }
  return true;
}

// " (column 11 is 'cMo_qW', expected 'cMo_qw')": where a wrong header first departs from ours.
std::string HeaderDifference(std::string_view found, const std::vector<std::string>& columns) {
  const std::vector<std::string_view> fields = SplitCommas(found);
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
    Fail(where + ": " + name + " quaternion has norm " + Short(norm) + " (expected 1 within " +
         Short(kQuaternionNormTolerance) + ")");
  }
  return PoseFromTranslationQuaternion(translation, wxyz);
}

void AppendCsvPose(const Eigen::Isometry3d& pose, std::string* out) {
  const Eigen::Vector3d& t = pose.translation();
  const Eigen::Vector4d q = QuaternionWxyz(pose.linear());
  for (int i = 0; i < 3; ++i) *out += Full(t[i]) + ",";
  for (int i = 0; i < 4; ++i) *out += Full(q[i]) + (i < 3 ? "," : "");
}

// ---- ViSP pose files ----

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
    Fail(where + ": expected '" + key + " <count>', found " + Quote(line));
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
  std::ifstream file = OpenForReading(path);
  int rows = -1, cols = -1, rows_line = 0;
  bool in_data = false;
  size_t bracket_column = std::string::npos;
  std::vector<PoseFileValue> values;
  std::string line;
  int line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    StripCarriageReturn(line);
    const std::string where = At(path, line_number);
    if (!in_data) {
      // As in loadYAML, only lines starting with "rows:", "cols:" or "data:" count; others are
      // header lines that saveYAML may have written.
      if (line.compare(0, 5, "rows:") == 0) {
        if (rows >= 0) Fail(where + ": a second 'rows:' line");
        rows = ParseDimension(line, "rows:", where);
        rows_line = line_number;
      } else if (line.compare(0, 5, "cols:") == 0) {
        if (cols >= 0) Fail(where + ": a second 'cols:' line");
        cols = ParseDimension(line, "cols:", where);
        if (rows_line == 0) rows_line = line_number;
      } else if (line.compare(0, 5, "data:") == 0) {
        if (!Trim(std::string_view(line).substr(5)).empty()) {
          Fail(where + ": expected 'data:' alone on its line, the values on the lines below");
        }
        if (rows < 0 || cols < 0) {
          Fail(where + ": 'data:' before the 'rows:' and 'cols:' lines; not a vpPoseVector file");
        }
        if (rows != kPoseVectorSize || cols != 1) {
          Fail(At(path, rows_line) + ": rows: " + std::to_string(rows) +
               ", cols: " + std::to_string(cols) + "; a vpPoseVector file has rows: 6, cols: 1");
        }
        in_data = true;
      }
      continue;
    }
    // A data line: "<indent>- [<value>]".
    if (Trim(line).empty()) {
      Fail(where + ": blank line in the data block (ViSP's loadYAML cannot read it)");
    }
    if (values.size() == kPoseVectorSize) {
      Fail(where + ": more than 6 data lines; a vpPoseVector holds tx, ty, tz, tux, tuy, tuz");
    }
    const size_t dash = line.find_first_not_of(' ');
    const size_t open = line.find('[');
    const size_t close = line.find(']');
    const bool well_formed = line[dash] == '-' && open != std::string::npos && open > dash &&
                             line.find_first_not_of(' ', dash + 1) == open &&
                             close != std::string::npos && close > open &&
                             Trim(std::string_view(line).substr(close + 1)).empty();
    if (!well_formed) Fail(where + ": expected a data line '  - [<number>]', found " + Quote(line));
    if (bracket_column == std::string::npos) bracket_column = open;
    if (open != bracket_column) {
      // loadYAML takes the value's column from the first data line for all of them.
      Fail(where + ": '[' in column " + std::to_string(open + 1) + " but in column " +
           std::to_string(bracket_column + 1) +
           " on the first data line (ViSP's loadYAML would misread it)");
    }
    const std::string_view inside = Trim(std::string_view(line).substr(open + 1, close - open - 1));
    if (inside.find(',') != std::string_view::npos) {
      Fail(where + ": " + Quote(inside) + ": more than one value on a line (cols: 1)");
    }
    PoseFileValue value;
    value.line = line_number;
    value.text = std::string(inside);
    value.value = ParseFiniteNumber(inside, where, "value");
    values.push_back(value);
  }
  if (file.bad()) Fail(path + ": read error");
  if (!in_data) {
    Fail(At(path, std::max(line_number, 1)) +
         ": end of file without a 'data:' line; not a vpPoseVector YAML file");
  }
  if (values.size() != kPoseVectorSize) {
    Fail(At(path, line_number) + ": " + std::to_string(values.size()) +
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
    Fail(path + ": index " + digits + " is too large");
  }
  return parsed;
}

std::string PoseFileNameFor(const std::string& kind, long index) {
  return "pose_" + kind + "_" + std::to_string(index) + ".yaml";
}

// ---- MoveIt JSON ----

// A 4x4 row-major homogeneous matrix given as a JSON list of 4 lists of 4 numbers.
Eigen::Isometry3d ReadJsonPose(const nlohmann::json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 4) {
    Fail(where + ": expected a 4x4 matrix as a list of 4 rows, found " +
         (value.is_array() ? "a list of " + std::to_string(value.size()) : value.type_name()));
  }
  Eigen::Matrix4d matrix;
  for (int r = 0; r < 4; ++r) {
    const nlohmann::json& row = value[static_cast<size_t>(r)];
    if (!row.is_array() || row.size() != 4) {
      Fail(where + ": row " + std::to_string(r) + " is not a list of 4 numbers");
    }
    for (int c = 0; c < 4; ++c) {
      const nlohmann::json& element = row[static_cast<size_t>(c)];
      const std::string element_where =
          where + ": element (" + std::to_string(r) + ", " + std::to_string(c) + ")";
      if (!element.is_number()) Fail(element_where + " is not a number: " + element.dump());
      matrix(r, c) = element.get<double>();
      if (!std::isfinite(matrix(r, c))) Fail(element_where + " is not finite");
    }
  }
  const Eigen::RowVector4d expected_bottom(0.0, 0.0, 0.0, 1.0);
  if ((matrix.row(3) - expected_bottom).cwiseAbs().maxCoeff() > 1e-9) {
    Fail(where + ": bottom row is [" + Short(matrix(3, 0)) + ", " + Short(matrix(3, 1)) + ", " +
         Short(matrix(3, 2)) + ", " + Short(matrix(3, 3)) + "], expected [0, 0, 0, 1]");
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = matrix.topLeftCorner<3, 3>();
  pose.translation() = matrix.topRightCorner<3, 1>();
  ValidatePose(pose, where);
  return pose;
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& content) {
  WriteFileAtomicallyImpl(path, content);
}

// ---- Pose checks and conversions ----

void ValidatePose(const Eigen::Isometry3d& pose, const std::string& where) {
  const std::string prefix = where.empty() ? std::string() : where + ": ";
  const Eigen::Matrix4d& matrix = pose.matrix();
  if (!matrix.allFinite()) Fail(prefix + "pose has a non-finite element (NaN or Inf)");
  if (matrix.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
    Fail(prefix + "bottom row of the 4x4 matrix is [" + Short(matrix(3, 0)) + ", " +
         Short(matrix(3, 1)) + ", " + Short(matrix(3, 2)) + ", " + Short(matrix(3, 3)) +
         "], expected [0, 0, 0, 1]");
  }
  const Eigen::Matrix3d aRb = matrix.topLeftCorner<3, 3>();
  const double orthogonality_error =
      (aRb.transpose() * aRb - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality_error > kRotationTolerance) {
    Fail(prefix + "rotation is not orthonormal: max |R^T R - I| = " + Short(orthogonality_error) +
         " > " + Short(kRotationTolerance));
  }
  const double determinant = aRb.determinant();
  if (determinant < 0.0) {
    Fail(prefix + "rotation has determinant " + Short(determinant) +
         " (a reflection, not a rotation)");
  }
}

Eigen::Isometry3d PoseFromTranslationQuaternion(const Eigen::Vector3d& atb,
                                                const Eigen::Vector4d& wxyz) {
  if (!atb.allFinite() || !wxyz.allFinite()) {
    Fail("translation or quaternion has a non-finite element (NaN or Inf)");
  }
  const double norm = wxyz.norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
    Fail("quaternion (w, x, y, z) has norm " + Short(norm) + " (expected 1 within " +
         Short(kQuaternionNormTolerance) + ")");
  }
  const Eigen::Quaterniond aqb(wxyz[0] / norm, wxyz[1] / norm, wxyz[2] / norm, wxyz[3] / norm);
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  aMb.linear() = aqb.toRotationMatrix();
  aMb.translation() = atb;
  return aMb;
}

Eigen::Vector4d QuaternionWxyz(const Eigen::Matrix3d& aRb) {
  const Eigen::Quaterniond aqb = Eigen::Quaterniond(aRb).normalized();
  Eigen::Vector4d wxyz(aqb.w(), aqb.x(), aqb.y(), aqb.z());
  bool flip = wxyz[0] < 0.0;
  if (wxyz[0] == 0.0) {
    for (int i = 1; i < 4; ++i) {
      if (wxyz[i] != 0.0) {
        flip = wxyz[i] < 0.0;
        break;
      }
    }
  }
  if (flip) wxyz = -wxyz;
  wxyz.array() += 0.0;  // -0 -> +0, so that files never show "-0"
  return wxyz;
}

// ---- Interchange CSV ----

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
  std::ifstream file = OpenForReading(path);
  const std::vector<std::string> columns = PoseColumnNames(pose_names);
  const std::string header = JoinCommas(columns);
  PoseCsv csv;
  bool have_header = false;
  std::string line;
  int line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    StripCarriageReturn(line);
    const std::string_view content = Trim(line);
    if (content.empty() || content.front() == '#') continue;
    const std::string where = At(path, line_number);
    if (!have_header) {
      if (content != header) {
        if (LooksLikeDataLine(content, columns.size())) {
          Fail(where + ": missing header line; expected '" + header + "' before the " + what);
        }
        Fail(where + ": wrong header; expected '" + header + "', found " + Quote(content) +
             HeaderDifference(content, columns));
      }
      have_header = true;
      continue;
    }
    const std::vector<std::string_view> fields = SplitCommas(content);
    if (fields.size() != columns.size()) {
      Fail(where + ": " + std::to_string(fields.size()) + " columns, expected " +
           std::to_string(columns.size()) + " (" + header + ")");
    }
    std::vector<double> values(columns.size());
    for (size_t k = 0; k < columns.size(); ++k) {
      values[k] = ParseFiniteNumber(Trim(fields[k]), where, "column " + columns[k]);
    }
    std::vector<Eigen::Isometry3d> poses;
    for (size_t p = 0; p < pose_names.size(); ++p) {
      poses.push_back(CsvPose(values.data() + 7 * p, where, pose_names[p]));
    }
    csv.rows.push_back(poses);
    csv.lines.push_back(line_number);
  }
  if (file.bad()) Fail(path + ": read error");
  if (!have_header) {
    Fail(At(path, std::max(line_number, 1)) + ": no header line (the file is empty or all " +
         "comments); expected '" + header + "'");
  }
  csv.last_line = std::max(line_number, 1);
  return csv;
}

std::vector<Station> ReadStationsCsv(const std::string& path) {
  const PoseCsv csv = ReadPoseCsv(path, {"fMe", "cMo"}, "stations");
  std::vector<Station> stations;
  for (const std::vector<Eigen::Isometry3d>& row : csv.rows) {
    Station station;
    station.fMe = row[0];
    station.cMo = row[1];
    stations.push_back(station);
  }
  if (const auto duplicate = FindDuplicate(stations)) {
    Fail(At(path, csv.lines[duplicate->second]) + ": station identical to the one on line " +
         std::to_string(csv.lines[duplicate->first]) + " (within " + Short(kDuplicateTolerance) +
         ")");
  }
  if (static_cast<int>(stations.size()) < kMinimumStations) {
    Fail(At(path, csv.last_line) + ": end of file after " + std::to_string(stations.size()) +
         " station(s); at least " + std::to_string(kMinimumStations) + " are needed");
  }
  return stations;
}

std::vector<Eigen::Isometry3d> ReadRobotPosesCsv(const std::string& path) {
  const PoseCsv csv = ReadPoseCsv(path, {"fMe"}, "robot poses");
  std::vector<Eigen::Isometry3d> poses;
  for (const std::vector<Eigen::Isometry3d>& row : csv.rows) poses.push_back(row[0]);
  if (const auto duplicate = FindDuplicatePose(poses)) {
    Fail(At(path, csv.lines[duplicate->second]) + ": robot pose identical to the one on line " +
         std::to_string(csv.lines[duplicate->first]) + " (within " + Short(kDuplicateTolerance) +
         "): no motion between them");
  }
  if (static_cast<int>(poses.size()) < kMinimumStations) {
    Fail(At(path, csv.last_line) + ": end of file after " + std::to_string(poses.size()) +
         " robot pose(s); at least " + std::to_string(kMinimumStations) + " are needed");
  }
  return poses;
}

void WriteStationsCsv(const std::string& path, const std::vector<Station>& stations) {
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
  WriteFileAtomicallyImpl(path, content);
}

void WriteRobotPosesCsv(const std::string& path, const std::vector<Eigen::Isometry3d>& fMe) {
  std::string content = std::string(kRobotPosesCsvHeader) + "\n";
  for (size_t i = 0; i < fMe.size(); ++i) {
    ValidatePose(fMe[i], path + ": robot pose " + std::to_string(i) + " fMe");
    AppendCsvPose(fMe[i], &content);
    content += "\n";
  }
  WriteFileAtomicallyImpl(path, content);
}

// ---- ViSP pose files ----

Eigen::Isometry3d ReadVispPose(const std::string& path) {
  const std::vector<PoseFileValue> values = CheckPoseFileLayout(path);
  vpPoseVector pose_vector;
  bool loaded = false;
  try {
    loaded = vpPoseVector::loadYAML(path, pose_vector);
  } catch (const std::exception& error) {
    Fail(path + ": ViSP's vpPoseVector::loadYAML failed: " + error.what());
  }
  if (!loaded || pose_vector.getRows() != kPoseVectorSize || pose_vector.getCols() != 1) {
    Fail(path + ": ViSP's vpPoseVector::loadYAML cannot read it");
  }
  for (int i = 0; i < kPoseVectorSize; ++i) {
    // loadYAML reads with atof, which follows the C locale's decimal separator.
    if (pose_vector[static_cast<unsigned>(i)] != values[i].value) {
      Fail(At(path, values[i].line) + ": ViSP's loadYAML reads " +
           Full(pose_vector[static_cast<unsigned>(i)]) + " where the file says " + values[i].text +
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

// The ViSP pose files of `folder`: kind ("fPe", "rPe", "cPo") -> index -> file name, indices
// in numeric order.
using PoseFiles = std::map<std::string, std::map<long, std::string>>;

PoseFiles ListPoseFiles(const std::string& folder) {
  const fs::path directory(folder);
  std::error_code error;
  const fs::file_status status = fs::status(directory, error);
  if (status.type() == fs::file_type::not_found) Fail(folder + ": folder does not exist");
  if (error) Fail(folder + ": cannot access the folder: " + error.message());
  if (!fs::is_directory(status)) Fail(folder + ": not a folder");

  PoseFiles files;
  fs::directory_iterator entries(directory, error);
  if (error) Fail(folder + ": cannot list the folder: " + error.message());
  for (const fs::directory_entry& entry : entries) {
    const std::string name = entry.path().filename().string();
    const std::string path = (directory / name).string();
    const std::optional<PoseFileName> parsed = ParsePoseFileName(name, path);
    if (!parsed) continue;
    std::error_code ignored;
    if (!entry.is_regular_file(ignored)) Fail(path + ": not a regular file");
    std::map<long, std::string>& kind_files = files[parsed->kind];
    const auto [existing, inserted] = kind_files.emplace(parsed->index, name);
    if (!inserted) {
      const std::string first = std::min(existing->second, name);
      const std::string second = std::max(existing->second, name);
      Fail(folder + ": " + first + " and " + second + " both give index " +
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
    Fail(folder + ": both pose_fPe_<i>.yaml (" + std::to_string(f_files.size()) +
         " files) and pose_rPe_<i>.yaml (" + std::to_string(r_files.size()) +
         " files) are present; ambiguous which are the robot poses");
  }
  return r_files.empty() ? RobotPoseFiles{"fPe", f_files} : RobotPoseFiles{"rPe", r_files};
}

std::vector<Station> ReadVispPoseFolder(const std::string& folder) {
  PoseFiles files = ListPoseFiles(folder);
  const RobotPoseFiles robot = RobotFiles(folder, files);
  const std::map<long, std::string>& camera_files = files["cPo"];
  if (robot.files.empty() && camera_files.empty()) {
    Fail(folder + ": no ViSP pose files (pose_fPe_<i>.yaml or pose_rPe_<i>.yaml, with " +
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
    Fail(message);
  }

  std::vector<Station> stations;
  std::vector<long> indices;
  for (const auto& [index, robot_name] : robot_files) {
    Station station;
    station.fMe = ReadVispPose((fs::path(folder) / robot_name).string());
    station.cMo = ReadVispPose((fs::path(folder) / camera_files.at(index)).string());
    stations.push_back(station);
    indices.push_back(index);
  }
  if (const auto duplicate = FindDuplicate(stations)) {
    const long earlier = indices[duplicate->first], later = indices[duplicate->second];
    Fail(folder + ": station " + std::to_string(later) + " (" + PoseFileNameFor(robot_kind, later) +
         ", " + PoseFileNameFor("cPo", later) + ") is identical to station " +
         std::to_string(earlier) + " (" + PoseFileNameFor(robot_kind, earlier) + ", " +
         PoseFileNameFor("cPo", earlier) + ") within " + Short(kDuplicateTolerance));
  }
  if (static_cast<int>(stations.size()) < kMinimumStations) {
    Fail(folder + ": " + std::to_string(stations.size()) + " station(s); at least " +
         std::to_string(kMinimumStations) + " are needed");
  }
  return stations;
}

std::vector<Eigen::Isometry3d> ReadVispRobotPoseFolder(const std::string& folder) {
  PoseFiles files = ListPoseFiles(folder);
  const RobotPoseFiles robot = RobotFiles(folder, files);
  if (robot.files.empty()) {
    Fail(folder + ": no robot pose files (pose_fPe_<i>.yaml or pose_rPe_<i>.yaml)");
  }
  std::vector<Eigen::Isometry3d> poses;
  std::vector<long> indices;
  for (const auto& [index, name] : robot.files) {
    poses.push_back(ReadVispPose((fs::path(folder) / name).string()));
    indices.push_back(index);
  }
  if (const auto duplicate = FindDuplicatePose(poses)) {
    Fail(folder + ": " + PoseFileNameFor(robot.kind, indices[duplicate->second]) +
         " is identical to " + PoseFileNameFor(robot.kind, indices[duplicate->first]) + " within " +
         Short(kDuplicateTolerance) + ": no motion between them");
  }
  if (static_cast<int>(poses.size()) < kMinimumStations) {
    Fail(folder + ": " + std::to_string(poses.size()) + " robot pose(s); at least " +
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
  for (double value : values) content += "  - [" + Full(value + 0.0) + "]\n";
  WriteFileAtomicallyImpl(path, content);
}

// ---- MoveIt calibration samples ----

std::vector<Station> ReadMoveItSamples(const std::string& path) {
  std::ifstream file = OpenForReading(path);
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(file);
  } catch (const nlohmann::json::exception& error) {
    Fail(path + ": not valid JSON: " + error.what());
  }
  if (!root.is_array()) {
    Fail(path + ": expected a JSON list of [eef_wrt_world, obj_wrt_sensor] samples, found " +
         std::string(root.type_name()));
  }
  std::vector<Station> stations;
  for (size_t k = 0; k < root.size(); ++k) {
    const nlohmann::json& item = root[k];
    const std::string where = path + ": item [" + std::to_string(k) + "]";
    if (!item.is_array() || item.size() != 2) {
      Fail(where + ": expected [eef_wrt_world, obj_wrt_sensor], found " +
           (item.is_array() ? "a list of " + std::to_string(item.size())
                            : std::string(item.type_name())));
    }
    Station station;
    station.fMe = ReadJsonPose(item[0], where + "[0] (eef_wrt_world)");
    station.cMo = ReadJsonPose(item[1], where + "[1] (obj_wrt_sensor)");
    stations.push_back(station);
  }
  if (const auto duplicate = FindDuplicate(stations)) {
    Fail(path + ": item [" + std::to_string(duplicate->second) + "] is identical to item [" +
         std::to_string(duplicate->first) + "] (within " + Short(kDuplicateTolerance) + ")");
  }
  if (static_cast<int>(stations.size()) < kMinimumStations) {
    Fail(path + ": " + std::to_string(stations.size()) + " sample(s); at least " +
         std::to_string(kMinimumStations) + " are needed");
  }
  return stations;
}

}  // namespace eyeloop::calib
