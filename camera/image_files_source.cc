// The frame source of a list of image files (a folder, a glob or one file).
#include "camera/frame_source.h"

#include "core/input_error.h"

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>

#include <fnmatch.h>

namespace eyeloop::camera {
namespace {

bool HasWildcard(const std::string& text) { return text.find_first_of("*?[") != std::string::npos; }

class ImageFilesSource : public FrameSource {
 public:
  ImageFilesSource(std::string pattern, std::vector<std::string> paths)
      : pattern_(std::move(pattern)), paths_(std::move(paths)) {}

  ReadResult Read() override {
    ReadResult result;
    if (next_ >= paths_.size()) {
      result.status = ReadStatus::kEnd;
      result.problem = pattern_ + ": the last of " + std::to_string(paths_.size()) + " files read";
      return result;
    }
    const std::string& path = paths_[next_++];
    try {
      result.image = vision::ReadGrayImage(path);
      result.status = ReadStatus::kFrame;
    } catch (const InputError& error) {
      result.status = ReadStatus::kBadFrame;
      result.problem = error.what();
    }
    return result;
  }
  std::string Description() const override {
    return pattern_ + " (" + std::to_string(paths_.size()) + " files)";
  }
  double NominalRateHz() const override { return 0.0; }
  bool Live() const override { return false; }

 private:
  std::string pattern_;
  std::vector<std::string> paths_;
  std::size_t next_ = 0;
};

}  // namespace

std::vector<std::string> ImageFilesOf(const std::string& pattern) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::path folder;
  std::string name_pattern = "*";
  if (fs::is_directory(pattern, error)) {
    folder = pattern;
  } else if (HasWildcard(fs::path(pattern).parent_path().string()) && !fs::exists(pattern, error)) {
    throw InputError("--images '" + pattern +
                     "': wildcards only in the file name, not in the folder");
  } else if (HasWildcard(fs::path(pattern).filename().string())) {
    folder = fs::path(pattern).parent_path();
    if (folder.empty()) folder = ".";
    name_pattern = fs::path(pattern).filename().string();
    if (!fs::is_directory(folder, error)) {
      throw InputError("--images '" + pattern + "': no folder " + folder.string());
    }
  } else if (fs::is_regular_file(pattern, error)) {
    return {pattern};
  } else {
    throw InputError("--images '" + pattern + "': no such file or folder");
  }
  std::vector<std::string> paths;
  for (fs::directory_iterator entry(folder, error), end; !error && entry != end;
       entry.increment(error)) {
    if (!entry->is_regular_file(error)) continue;
    const std::string name = entry->path().filename().string();
    if (name.empty() || name[0] == '.') continue;  // hidden files, as a shell's glob
    if (::fnmatch(name_pattern.c_str(), name.c_str(), FNM_PERIOD) == 0) {
      paths.push_back(entry->path().string());
    }
  }
  if (error) throw InputError("--images '" + pattern + "': " + error.message());
  if (paths.empty()) throw InputError("--images '" + pattern + "': no file matches");
  std::sort(paths.begin(), paths.end());
  return paths;
}

std::unique_ptr<FrameSource> OpenImageFiles(const std::string& description,
                                            std::vector<std::string> paths) {
  return std::make_unique<ImageFilesSource>(description, std::move(paths));
}

}  // namespace eyeloop::camera
