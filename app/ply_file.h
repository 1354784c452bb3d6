// Scene points as a PLY file (ASCII, Stanford's polygon format), which MeshLab, CloudCompare
// and Open3D read.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace eyeloop::app {

/// Writes `points` as the vertices of an ASCII PLY file, with `comment` lines (frame, unit) in
/// its header; one "segment" property per vertex when `segments` is not empty. Replaces `path`
/// atomically.
/// @throws InputError "<path>: cannot write ..." or when `segments` has another size.
void WritePointsPly(const std::string& path, const std::vector<Eigen::Vector3d>& points,
                    const std::vector<int>& segments, const std::vector<std::string>& comments);

}  // namespace eyeloop::app
