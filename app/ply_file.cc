#include "app/ply_file.h"

#include "core/file_io.h"
#include "core/input_error.h"

#include <cstdio>

namespace eyeloop::app {

void WritePointsPly(const std::string& path, const std::vector<Eigen::Vector3d>& points,
                    const std::vector<int>& segments, const std::vector<std::string>& comments) {
  if (!segments.empty() && segments.size() != points.size()) {
    throw InputError(path + ": " + std::to_string(segments.size()) + " segment ids for " +
                     std::to_string(points.size()) + " points");
  }
  std::string content = "ply\nformat ascii 1.0\n";
  for (const std::string& comment : comments) content += "comment " + comment + "\n";
  content += "element vertex " + std::to_string(points.size()) +
             "\nproperty double x\nproperty double y\nproperty double z\n";
  if (!segments.empty()) content += "property int segment\n";
  content += "end_header\n";
  char line[160];
  for (size_t i = 0; i < points.size(); ++i) {
    std::snprintf(line, sizeof(line), "%.9g %.9g %.9g", points[i].x(), points[i].y(),
                  points[i].z());
    content += line;
    if (!segments.empty()) content += " " + std::to_string(segments[i]);
    content += "\n";
  }
  eyeloop::WriteFileAtomically(path, content);
}

}  // namespace eyeloop::app
