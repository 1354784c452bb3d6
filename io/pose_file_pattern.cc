#include "io/pose_file_pattern.h"

#include "core/input_error.h"
#include "core/text.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <system_error>

namespace eyeloop::io {
namespace {

namespace fs = std::filesystem;

constexpr long kMaxIndex = 1000000000L;

// The regular files' names of `folder`, sorted.
std::vector<std::string> FileNames(const std::string& folder) {
  const fs::path directory(folder);
  std::error_code error;
  const fs::file_status status = fs::status(directory, error);
  if (status.type() == fs::file_type::not_found) {
    throw InputError(folder + ": folder does not exist");
  }
  if (error) throw InputError(folder + ": cannot access the folder: " + error.message());
  if (!fs::is_directory(status)) throw InputError(folder + ": not a folder");
  fs::directory_iterator entries(directory, error);
  if (error) throw InputError(folder + ": cannot list the folder: " + error.message());
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : entries) {
    std::error_code ignored;
    if (entry.is_regular_file(ignored)) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool AllDigits(const std::string& text) {
  return !text.empty() &&
         std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

PoseFilePattern PoseFilePattern::Parse(const std::string& text, const std::string& option) {
  const size_t at = text.find("%d");
  if (at == std::string::npos || text.find('%', at + 2) != std::string::npos ||
      text.find('%') != at || text.find('/') != std::string::npos) {
    throw InputError(option +
                     ": expected a file name with one %d for the index, e.g. "
                     "'franka_pose_rPe_%d.yaml', got " +
                     Quote(text));
  }
  PoseFilePattern pattern;
  pattern.text_ = text;
  pattern.prefix_ = text.substr(0, at);
  pattern.suffix_ = text.substr(at + 2);
  return pattern;
}

std::optional<long> PoseFilePattern::Index(const std::string& name) const {
  if (name.size() <= prefix_.size() + suffix_.size() || name.compare(0, prefix_.size(), prefix_) ||
      name.compare(name.size() - suffix_.size(), suffix_.size(), suffix_)) {
    return std::nullopt;
  }
  const std::string digits =
      name.substr(prefix_.size(), name.size() - prefix_.size() - suffix_.size());
  if (!AllDigits(digits)) return std::nullopt;
  long index = 0;
  const std::from_chars_result result =
      std::from_chars(digits.data(), digits.data() + digits.size(), index);
  if (result.ec != std::errc() || index > kMaxIndex) {
    throw InputError(name + ": index " + digits + " is too large");
  }
  return index;
}

std::string PoseFilePattern::NameFor(long index) const {
  return prefix_ + std::to_string(index) + suffix_;
}

std::map<long, std::string> FilesOfPattern(const std::string& folder,
                                           const PoseFilePattern& pattern) {
  std::map<long, std::string> files;
  for (const std::string& name : FileNames(folder)) {
    const std::optional<long> index = pattern.Index(name);
    if (!index) continue;
    const auto [existing, inserted] = files.emplace(*index, name);
    if (!inserted) {
      throw InputError(folder + ": " + std::min(existing->second, name) + " and " +
                       std::max(existing->second, name) + " both give index " +
                       std::to_string(*index));
    }
  }
  return files;
}

std::map<std::string, int> FindPoseFileSeries(const std::string& folder,
                                              const std::vector<std::string>& kinds) {
  std::map<std::string, int> series;
  for (const std::string& name : FileNames(folder)) {
    for (const std::string& kind : kinds) {
      const std::string marker = "pose_" + kind + "_";
      const size_t at = name.rfind(marker);
      if (at == std::string::npos || name.size() < 5 ||
          name.compare(name.size() - 5, 5, ".yaml") != 0) {
        continue;
      }
      const size_t digits_at = at + marker.size();
      if (digits_at >= name.size() - 5 ||
          !AllDigits(name.substr(digits_at, name.size() - 5 - digits_at))) {
        continue;
      }
      ++series[name.substr(0, at) + marker + "%d.yaml"];
    }
  }
  return series;
}

std::string ListFolderFiles(const std::string& folder) {
  const std::vector<std::string> names = FileNames(folder);
  if (names.empty()) return "none";
  constexpr size_t kMaxListed = 12;
  std::string text;
  for (size_t i = 0; i < names.size() && i < kMaxListed; ++i) {
    text += (i ? ", " : "") + Printable(names[i]);
  }
  if (names.size() > kMaxListed) {
    text += " and " + std::to_string(names.size() - kMaxListed) + " more";
  }
  return text;
}

}  // namespace eyeloop::io
