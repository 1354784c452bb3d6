#include "io/pose_stream_csv.h"

#include "core/file_io.h"
#include "core/input_error.h"
#include "core/pose.h"
#include "core/text.h"

#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <string_view>

namespace eyeloop::io {
namespace {

// Where each value is: time, x, y, z, qw, qx, qy, qz, and the time's unit in seconds.
struct Layout {
  std::array<size_t, 8> column{};
  size_t columns = 8;
  double seconds_per_unit = 1.0;
};

constexpr Layout kEthLayout = {{0, 1, 2, 3, 7, 4, 5, 6}, 8, 1.0};

bool IsNumber(std::string_view text) {
  double value = 0.0;
  return ParseDouble(Trim(text), &value) == NumberStatus::kOk;
}

Layout LayoutOfHeader(const std::vector<std::string_view>& fields, const std::string& where) {
  const std::map<std::string, std::pair<int, double>> names = {
      {"t", {0, 1.0}},      {"time", {0, 1.0}},  {"timestamp", {0, 1.0}}, {"t_s", {0, 1.0}},
      {"time_s", {0, 1.0}}, {"t_us", {0, 1e-6}}, {"t_ns", {0, 1e-9}},     {"x", {1, 0}},
      {"tx", {1, 0}},       {"y", {2, 0}},       {"ty", {2, 0}},          {"z", {3, 0}},
      {"tz", {3, 0}},       {"qw", {4, 0}},      {"q_w", {4, 0}},         {"qx", {5, 0}},
      {"q_x", {5, 0}},      {"qy", {6, 0}},      {"q_y", {6, 0}},         {"qz", {7, 0}},
      {"q_z", {7, 0}}};
  Layout layout;
  layout.columns = fields.size();
  std::array<bool, 8> seen{};
  for (size_t k = 0; k < fields.size(); ++k) {
    std::string name(Trim(fields[k]));
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const auto found = names.find(name);
    if (found == names.end()) continue;  // another column: ignored
    const int slot = found->second.first;
    if (seen[static_cast<size_t>(slot)]) {
      throw InputError(where + ": column " + Quote(Trim(fields[k])) +
                       " repeats a time, "
                       "position or quaternion column");
    }
    seen[static_cast<size_t>(slot)] = true;
    layout.column[static_cast<size_t>(slot)] = k;
    if (slot == 0) layout.seconds_per_unit = found->second.second;
  }
  const char* what[8] = {"a time (t_s, t_us or t_ns)", "x", "y", "z", "qw", "qx", "qy", "qz"};
  for (size_t slot = 0; slot < 8; ++slot) {
    if (!seen[slot]) throw InputError(where + ": the header has no column " + what[slot]);
  }
  return layout;
}

}  // namespace

std::vector<calib::TimedPose> ReadPoseStreamCsv(const std::string& path) {
  std::vector<calib::TimedPose> poses;
  std::optional<Layout> layout;
  for (const ContentLine& line : ReadContentLines(path)) {
    const std::string where = FileAndLine(path, line.number);
    const std::vector<std::string_view> fields = Split(line.text, ',');
    if (!layout) {
      if (!IsNumber(fields.front())) {
        layout = LayoutOfHeader(fields, where);
        continue;
      }
      layout = kEthLayout;
    }
    if (fields.size() != layout->columns) {
      throw InputError(where + ": " + std::to_string(fields.size()) + " columns, expected " +
                       std::to_string(layout->columns));
    }
    std::array<double, 8> v{};
    for (size_t slot = 0; slot < 8; ++slot) {
      const std::string_view field = Trim(fields[layout->column[slot]]);
      if (ParseDouble(field, &v[slot]) != NumberStatus::kOk || !std::isfinite(v[slot])) {
        throw InputError(where + ": " + Quote(field) + " is not a finite number");
      }
    }
    calib::TimedPose pose;
    pose.t_s = v[0] * layout->seconds_per_unit;
    try {
      pose.pose = eyeloop::PoseFromTranslationQuaternion(Eigen::Vector3d(v[1], v[2], v[3]),
                                                         Eigen::Vector4d(v[4], v[5], v[6], v[7]));
    } catch (const InputError& error) {
      throw InputError(where + ": " + error.what());
    }
    if (!poses.empty() && !(pose.t_s > poses.back().t_s)) {
      throw InputError(where + ": time " + ShortNumber(v[0]) +
                       " is not after the line before's: a stream must be in time order");
    }
    poses.push_back(pose);
  }
  if (poses.size() < 2) {
    throw InputError(path + ": " + std::to_string(poses.size()) +
                     " pose(s); a stream needs at least 2");
  }
  return poses;
}

}  // namespace eyeloop::io
