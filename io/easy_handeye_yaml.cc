#include "io/easy_handeye_yaml.h"

#include "core/file_io.h"
#include "core/input_error.h"
#include "core/pose.h"
#include "core/text.h"

#include <map>
#include <string_view>

namespace eyeloop::io {
namespace {

// One "key: value" line, its indentation and where it is.
struct Entry {
  int line = 0;
  std::string section;  ///< the top-level key it is under, "" at the top level
  std::string key;
  std::string value;  ///< "" for a key opening a map
};

std::vector<Entry> ReadEntries(const std::string& text, const std::string& path) {
  std::vector<Entry> entries;
  std::string section;
  int number = 0;
  for (std::string_view raw : Split(text, '\n')) {
    ++number;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    const std::string_view line = Trim(raw);
    if (line.empty() || line[0] == '#' || line[0] == '%' || line == "---") continue;
    const size_t indent = raw.find_first_not_of(' ');
    const size_t colon = line.find(':');
    if (line[0] == '-' || line[0] == '{' || line[0] == '[' || colon == std::string_view::npos ||
        colon == 0) {
      throw InputError(FileAndLine(path, number) + ": expected 'key: value' or 'key:', got " +
                       Quote(line));
    }
    Entry entry;
    entry.line = number;
    entry.key = std::string(Trim(line.substr(0, colon)));
    std::string_view value = Trim(line.substr(colon + 1));
    if (!value.empty() && value[0] == '#') value = {};
    if (const size_t hash = value.find(" #"); hash != std::string_view::npos) {
      value = Trim(value.substr(0, hash));
    }
    entry.value = std::string(value);
    if (!entry.value.empty() && (entry.value[0] == '{' || entry.value[0] == '[')) {
      throw InputError(FileAndLine(path, number) + ": " + entry.key +
                       ": a flow map or list; easy_handeye writes block style (one key a line)");
    }
    if (indent == 0) {
      section = entry.value.empty() ? entry.key : "";
      entry.section = "";
    } else {
      if (section.empty()) {
        throw InputError(FileAndLine(path, number) + ": indented key " + Quote(entry.key) +
                         " under no map");
      }
      entry.section = section;
    }
    entries.push_back(entry);
  }
  return entries;
}

}  // namespace

bool LooksLikeEasyHandeyeYaml(const std::string& text) {
  for (std::string_view raw : Split(text, '\n')) {
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    if (Trim(raw) == "transformation:" && raw.rfind("transformation:", 0) == 0) return true;
  }
  return false;
}

EasyHandeyeCalibration ReadEasyHandeyeYaml(const std::string& path) {
  const std::vector<Entry> entries = ReadEntries(ReadFileText(path), path);
  std::map<std::string, const Entry*> transformation;
  const Entry* eye_on_hand = nullptr;
  std::map<std::string, int> seen;  // section/key -> line
  for (const Entry& entry : entries) {
    const std::string full = entry.section + "/" + entry.key;
    if (const auto earlier = seen.find(full); earlier != seen.end()) {
      throw InputError(FileAndLine(path, entry.line) + ": " + Quote(entry.key) +
                       " again (first on line " + std::to_string(earlier->second) + ")");
    }
    seen[full] = entry.line;
    if (entry.section == "transformation") transformation[entry.key] = &entry;
    if (entry.key == "eye_on_hand" && (entry.section.empty() || entry.section == "parameters")) {
      eye_on_hand = &entry;
    }
  }
  EasyHandeyeCalibration calibration;
  if (eye_on_hand) {
    const std::string& value = eye_on_hand->value;
    if (value == "true" || value == "True") {
      calibration.eye_on_hand = true;
    } else if (value == "false" || value == "False") {
      calibration.eye_on_hand = false;
    } else {
      throw InputError(FileAndLine(path, eye_on_hand->line) +
                       ": eye_on_hand must be true or "
                       "false, got " +
                       Quote(value));
    }
  }
  double values[7];
  const char* keys[7] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  for (int k = 0; k < 7; ++k) {
    const auto found = transformation.find(keys[k]);
    if (found == transformation.end()) {
      throw InputError(path + ": transformation has no " + keys[k] +
                       " (expected x, y, z, qx, qy, qz, qw)");
    }
    if (ParseDouble(found->second->value, &values[k]) != NumberStatus::kOk) {
      throw InputError(FileAndLine(path, found->second->line) + ": transformation " + keys[k] +
                       ": " + Quote(found->second->value) + " is not a number");
    }
  }
  try {
    calibration.transform = eyeloop::PoseFromTranslationQuaternion(
        Eigen::Vector3d(values[0], values[1], values[2]),
        Eigen::Vector4d(values[3], values[4], values[5], values[6]));
  } catch (const InputError& error) {
    throw InputError(path + ": transformation: " + error.what());
  }
  return calibration;
}

}  // namespace eyeloop::io
