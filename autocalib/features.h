// Image features for camera motion from an unknown scene: SIFT keypoints and descriptors
// (OpenCV's cv::SIFT), and their matching between two images.
//
// Why SIFT, matched rather than tracked: hand-eye stations are tens of degrees apart (seed
// RR-3507, 3.2: the rotations must be large for the translation to be well conditioned), so a
// frame-to-frame tracker (KLT) has nothing to follow between stations. SIFT is invariant to the
// rotation and scale changes such viewpoints produce, localises to sub-pixel accuracy, and is in
// OpenCV's main features2d module since 4.4 (Debian 12 ships 4.6). ORB is faster but localises
// to the pixel of its pyramid level, which costs accuracy where accuracy is the point.
//
// Units: pixels, in the image's own coordinates (pixel (0, 0) is the centre of the top-left
// pixel, as in vision/camera_intrinsics.h). Nothing here knows the intrinsics.
#pragma once

#include "vision/feature_sequence.h"
#include "vision/gray_image.h"

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace eyeloop::autocalib {

struct FeatureOptions {
  int max_features = 4000;           ///< strongest keypoints kept per image; > 0
  double contrast_threshold = 0.03;  ///< SIFT's, for its 3 layers per octave; > 0
  /// Matching: a match is kept when its descriptor distance is below this fraction of the
  /// second-best one (Lowe's ratio test), and it is the best match in both directions.
  double ratio = 0.8;  ///< in (0, 1]
};

/// The keypoints of one image: pixel positions and 128-float SIFT descriptors.
struct ImageFeatures {
  std::string image_name;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<float> descriptors;  ///< row-major, kDescriptorSize floats per keypoint
  static constexpr int kDescriptorSize = 128;
  int size() const { return static_cast<int>(pixels.size()); }
};

/// Detects SIFT keypoints in `image`. An image without texture gives few or none: the caller
/// decides how many it needs.
/// @throws InputError naming the image when it is malformed, or an option is out of range.
ImageFeatures DetectFeatures(const vision::GrayImage& image, const FeatureOptions& options = {});

/// Mutual nearest neighbours that pass the ratio test, in increasing order of the first index.
/// Geometry is not checked here: the two-view estimation (two_view_motion.h) removes the wrong
/// matches that survive.
std::vector<vision::FeatureMatch> MatchFeatures(const ImageFeatures& first, const ImageFeatures& second,
                                        const FeatureOptions& options = {});

}  // namespace eyeloop::autocalib
