#include "vision/camera_xml_scan.h"

#include "core/input_error.h"
#include "core/text.h"

#include <algorithm>
#include <cmath>
#include <string_view>

namespace eyeloop::vision {
namespace {

constexpr const char* kRealElements[] = {"px", "py", "u0", "v0", "kud", "kdu"};
constexpr const char* kSizeElements[] = {"image_width", "image_height", "subsampling_width",
                                         "subsampling_height"};

std::string_view TrimXmlSpace(std::string_view text) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  return text;
}

bool IsOneOf(std::string_view name, const char* const* names, size_t count) {
  return std::any_of(names, names + count, [&](const char* known) { return name == known; });
}

}  // namespace

std::vector<CameraXmlEntry> ScanCameraXml(const std::string& text, const std::string& path) {
  std::vector<CameraXmlEntry> cameras;
  bool in_camera = false;
  int line = 1;
  size_t counted_to = 0;  // `line` is the line of byte counted_to
  const auto line_at = [&](size_t position) {
    line += static_cast<int>(std::count(text.begin() + static_cast<std::ptrdiff_t>(counted_to),
                                         text.begin() + static_cast<std::ptrdiff_t>(position),
                                         '\n'));
    counted_to = position;
    return line;
  };
  for (size_t open = text.find('<'); open != std::string::npos; open = text.find('<', open + 1)) {
    if (text.compare(open, 4, "<!--") == 0) {
      const size_t end = text.find("-->", open + 4);
      if (end == std::string::npos) break;  // ViSP's parser reports the broken comment
      open = end + 2;
      continue;
    }
    const size_t close = text.find('>', open);
    if (close == std::string::npos) break;
    std::string_view tag(text.data() + open + 1, close - open - 1);
    const bool closing = !tag.empty() && tag.front() == '/';
    if (closing) tag.remove_prefix(1);
    const std::string_view name = tag.substr(0, tag.find_first_of(" \t\r\n/"));
    if (name == "camera") {
      in_camera = !closing && tag.back() != '/';
      if (in_camera) {
        cameras.emplace_back();
        cameras.back().line = line_at(open);
      }
      continue;
    }
    if (closing || tag.empty() || tag.back() == '/') continue;
    const size_t content_end = text.find('<', close + 1);
    if (content_end == std::string::npos) break;
    const std::string_view content =
        TrimXmlSpace(std::string_view(text).substr(close + 1, content_end - close - 1));
    const auto where = [&] {
      return FileAndLine(path, line_at(open)) + ": <" + std::string(name) + ">: " +
             Quote(content);
    };
    if (IsOneOf(name, kRealElements, std::size(kRealElements))) {
      double value = 0.0;
      if (ParseDouble(content, &value) != NumberStatus::kOk || !std::isfinite(value)) {
        throw InputError(where() + " is not a number");
      }
      if (in_camera && (name == "px" || name == "py")) {
        cameras.back().focal_lengths.push_back({std::string(name), value, line_at(open)});
      }
    } else if (IsOneOf(name, kSizeElements, std::size(kSizeElements))) {
      long long value = 0;
      if (ParseInteger(content, &value) != NumberStatus::kOk || value < 0 ||
          value > 1000000) {
        throw InputError(where() + " is not a non-negative integer (at most 1000000)");
      }
    } else if (in_camera && name == "name" && cameras.back().name.empty()) {
      cameras.back().name = std::string(content);
    } else if (in_camera && name == "type") {
      cameras.back().model_types.emplace_back(content);
    }
  }
  return cameras;
}

}  // namespace eyeloop::vision
