// Keypoints of an image sequence and the candidate matches between consecutive images: what
// target-free calibration (autocalib/) reconstructs the camera motions from, whether the
// keypoints come from SIFT on real images (autocalib/features.h) or from a simulator
// (sim/feature_simulator.h).
#pragma once

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace eyeloop::vision {

/// A match: index of the keypoint in the first image, index in the second.
using FeatureMatch = std::pair<int, int>;

/// Every image's keypoints in undistorted normalized coordinates (x = X / Z, y = Y / Z;
/// vision::PixelToNormalized of the keypoint's pixel) and the candidate matches of each
/// consecutive pair, which may include wrong ones.
struct FeatureSequence {
  std::vector<std::string> image_names;                  ///< for messages; one per image
  std::vector<std::vector<Eigen::Vector2d>> normalized;  ///< keypoints of image i
  /// matches[i]: keypoint of image i, keypoint of image i + 1; size = images - 1.
  std::vector<std::vector<FeatureMatch>> matches;
};

}  // namespace eyeloop::vision
