#include "io/target_detections.h"

#include "core/file_io.h"
#include "core/input_error.h"
#include "core/text.h"

#include <cmath>
#include <set>
#include <string_view>

namespace eyeloop::io {
namespace {

constexpr long long kMaxCount = 1000000000;

long long WholeNumber(std::string_view field, long long low, const std::string& where,
                      const char* column) {
  long long value = 0;
  if (ParseInteger(Trim(field), &value) != NumberStatus::kOk || value < low || value > kMaxCount) {
    throw InputError(where + ": column " + column + ": " + Quote(Trim(field)) +
                     " is not a whole number in " + std::to_string(low) + ".." +
                     std::to_string(kMaxCount));
  }
  return value;
}

}  // namespace

std::string TargetDetectionsCsv(const std::vector<TargetDetection>& detections) {
  std::string text = std::string(kTargetDetectionsHeader) + "\n";
  for (const TargetDetection& detection : detections) {
    text += std::to_string(detection.index) + "," + std::to_string(detection.points) + "," +
            std::to_string(detection.rejected_points) + "," +
            RoundTripNumber(detection.reprojection_rms_px) + "," + detection.image + "\n";
  }
  return text;
}

std::vector<TargetDetection> ReadTargetDetections(const std::string& path) {
  std::vector<TargetDetection> detections;
  std::set<long> indices;
  bool have_header = false;
  int last_line = 0;
  for (const ContentLine& line : ReadContentLines(path, &last_line)) {
    const std::string_view content = line.text;
    const std::string where = FileAndLine(path, line.number);
    if (!have_header) {
      if (content != kTargetDetectionsHeader) {
        throw InputError(where + ": wrong header; expected '" + kTargetDetectionsHeader +
                         "', found " + Quote(content));
      }
      have_header = true;
      continue;
    }
    const std::vector<std::string_view> fields = Split(content, ',');
    if (fields.size() < 5) {
      throw InputError(where + ": " + std::to_string(fields.size()) + " columns, expected 5 (" +
                       kTargetDetectionsHeader + ")");
    }
    TargetDetection detection;
    detection.index = static_cast<long>(WholeNumber(fields[0], 0, where, "index"));
    detection.points = static_cast<int>(WholeNumber(fields[1], 1, where, "points"));
    detection.rejected_points =
        static_cast<int>(WholeNumber(fields[2], 0, where, "rejected_points"));
    detection.reprojection_rms_px =
        ParseFiniteNumber(Trim(fields[3]), where, "column reprojection_rms_px");
    if (!(detection.reprojection_rms_px >= 0.0)) {
      throw InputError(where + ": column reprojection_rms_px: " + Quote(Trim(fields[3])) +
                       " is negative");
    }
    // The image: the rest of the line, commas and all.
    size_t start = 0;
    for (int comma = 0; comma < 4; ++comma) start = content.find(',', start) + 1;
    detection.image = std::string(Trim(content.substr(start)));
    if (detection.image.empty()) throw InputError(where + ": column image is empty");
    if (!indices.insert(detection.index).second) {
      throw InputError(where + ": index " + std::to_string(detection.index) + " is given twice");
    }
    detections.push_back(std::move(detection));
  }
  if (!have_header) {
    throw InputError(FileAndLine(path, last_line) +
                     ": no header line (the file is empty or all comments); expected '" +
                     kTargetDetectionsHeader + "'");
  }
  return detections;
}

}  // namespace eyeloop::io
