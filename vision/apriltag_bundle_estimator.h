// The pose of a bundle of AprilTag 36h11 tags laid out on one plane in any way (tags of several
// sizes, anywhere, turned: a page of tags placed by hand, apriltag_ros's bundles of planar
// layout) in an image: one pose from every corner of every tag of the bundle seen. A grid of tags
// (vision/apriltag_grid_estimator.h) is the bundle of its regular layout.
#pragma once

#include "vision/apriltag_estimator.h"
#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"
#include "vision/target_observation.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace eyeloop::vision {

/// One tag of a bundle, in the bundle's frame o: all tags lie in its plane z = 0, each upright
/// when angle_rad is 0 (its own x and y along o's), its frame (vision/apriltag_estimator.h)
/// turned by angle_rad about z and centred at centre_m.
struct AprilTagBundleTag {
  int id = 0;                                          ///< 36h11 id, 0..586, once per bundle
  double size_m = 0.0;                                 ///< black border edge, metres
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();  ///< metres, frame o
  double angle_rad = 0.0;                              ///< about o's z axis
};

/// Target frame o: the frame the tags' centres and angles are given in (x and y in the tags'
/// plane, z = x cross y, out of the printed face as for one tag). The model points
/// (TargetObservation::model_points_o) are the four corners of each tag seen (AprilTagCorners'
/// order, turned and placed), by increasing id.
struct AprilTagBundleOptions {
  std::vector<AprilTagBundleTag> tags;  ///< at least 2, ids distinct
  /// The fewest tags a pose is estimated from; >= 1 (2 by default: one tag alone has a mirror
  /// ambiguity at a distance).
  int min_tags = 2;
  float quad_decimate = 1.0f;            ///< as AprilTagOptions
  float quad_sigma = 0.8f;               ///< as AprilTagOptions
  bool refine_corners = true;            ///< as AprilTagOptions
  std::string name = "AprilTag bundle";  ///< in messages: "3 tags of the <name> found, ..."
};

/// @throws InputError naming the tag: fewer than 2 tags, an id outside 0..586 or given twice, a
///         size outside kMinAprilTagSizeM..kMaxAprilTagSizeM, a centre or angle not finite or a
///         centre beyond 100 m, two tags' centres closer than the mean of their sizes (their
///         squares overlap whatever their angles), a min_tags not in 1..the number of tags.
void CheckAprilTagBundleOptions(const AprilTagBundleOptions& options);

/// EstimateAprilTagPose's detector and corners, for a bundle: every tag of the bundle seen (other
/// ids ignored, an id seen twice left out), and cMo from all their corners
/// (EstimatePlanarTargetPose: OpenCV's solvePnP through the lens model, with outlier rejection).
/// Builds ViSP's detector once (about 120 ms). Not thread-safe: one estimator per thread.
class AprilTagBundleEstimator {
 public:
  /// @throws InputError as CheckAprilTagBundleOptions.
  explicit AprilTagBundleEstimator(const AprilTagBundleOptions& options);

  /// Not detected (with the reason) when fewer than min_tags of the bundle's tags are found, or
  /// no pose fits.
  /// @throws InputError as EstimateAprilTagPose for the image and intrinsics.
  TargetObservation Estimate(const GrayImage& image, const CameraIntrinsics& intrinsics);

 private:
  AprilTagBundleOptions options_;
  AprilTagEstimator detector_;
};

}  // namespace eyeloop::vision
