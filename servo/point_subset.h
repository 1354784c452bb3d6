// The points an image-based servo uses of a target with many (a board): the four that span the
// part of the target in view, so that the interaction matrix stays small and well conditioned
// whatever the board, and the features change only when the view's extremes do.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace eyeloop::servo {

/// The indices (ascending) of the points of `model_points_o` (target frame o, metres; a planar
/// target in its z = 0 plane) extreme along the plane's two diagonals: the largest and smallest
/// x + y and x - y, each index once. All of them when there are at most four.
std::vector<int> SpanningPoints(const std::vector<Eigen::Vector3d>& model_points_o);

}  // namespace eyeloop::servo
