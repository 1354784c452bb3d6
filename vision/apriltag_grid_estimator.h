// The pose of a grid of AprilTag 36h11 tags printed on one plane (a board of tags in rows and
// columns, as Kalibr's aprilgrid or any page of tags laid out evenly) in an image: one pose from
// every corner of every tag of the grid seen.
#pragma once

#include "vision/apriltag_bundle_estimator.h"
#include "vision/apriltag_estimator.h"
#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"
#include "vision/target_observation.h"

namespace eyeloop::vision {

/// `cols` x `rows` tags of `tag_size_m` (black border edge), their centres `spacing_m` apart
/// along rows and columns, numbered from `first_id` row by row from the top left as printed.
///
/// Target frame o: the first tag's own frame (vision/apriltag_estimator.h: origin at its centre,
/// x right and y up on the printed page, z out of it, towards a camera that sees it), so tag
/// (i, j), column i and row j from the top left, has its centre at (i, -j) * spacing_m. The model
/// points (TargetObservation::model_points_o) are the four corners of each tag seen
/// (AprilTagCorners' order), by increasing id. The tags are all different, so frame o is the
/// same physical frame in every image, however the grid is turned, and a partial view still
/// gives a pose.
struct AprilTagGridOptions {
  int cols = 0;             ///< tags along a row, >= 1; cols * rows >= 2
  int rows = 0;             ///< tags along a column, >= 1
  double tag_size_m = 0.0;  ///< within kMinAprilTagSizeM..kMaxAprilTagSizeM
  double spacing_m = 0.0;   ///< centre to centre, > tag_size_m
  int first_id = 0;         ///< id of the top-left tag; the grid's ids stay within 0..586
  /// The fewest tags a pose is estimated from; >= 1. One tag alone has a mirror ambiguity at a
  /// distance (vision/target_observation.h), which the single-tag target resolves and this one
  /// does not: 2 by default.
  int min_tags = 2;
  float quad_decimate = 1.0f;  ///< as AprilTagOptions
  float quad_sigma = 0.8f;     ///< as AprilTagOptions
  bool refine_corners = true;  ///< as AprilTagOptions
};

/// @throws InputError when the options are out of range (see AprilTagGridOptions).
void CheckAprilTagGridOptions(const AprilTagGridOptions& options);

/// The grid as the bundle of its layout: tag (i, j) centred at (i, -j) * spacing_m, upright,
/// with the grid's detector settings.
/// @throws InputError as CheckAprilTagGridOptions.
AprilTagBundleOptions BundleOfGrid(const AprilTagGridOptions& options);

/// The AprilTagBundleEstimator of the grid's layout: every tag of the grid seen (tags of other
/// ids are ignored, an id seen twice is left out), and cMo from all their corners
/// (EstimatePlanarTargetPose: OpenCV's solvePnP through the lens model, with outlier rejection).
/// Builds ViSP's detector once (about 120 ms). Not thread-safe: one estimator per thread.
class AprilTagGridEstimator {
 public:
  /// @throws InputError as CheckAprilTagGridOptions.
  explicit AprilTagGridEstimator(const AprilTagGridOptions& options);

  /// Not detected (with the reason) when fewer than min_tags of the grid's tags are found, or no
  /// pose fits.
  /// @throws InputError as EstimateAprilTagPose for the image and intrinsics.
  TargetObservation Estimate(const GrayImage& image, const CameraIntrinsics& intrinsics);

 private:
  AprilTagBundleEstimator bundle_;
};

}  // namespace eyeloop::vision
