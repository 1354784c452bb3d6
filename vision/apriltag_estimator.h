// The pose of an AprilTag 36h11 in an image, with ViSP's detector (vpDetectorAprilTag).
#pragma once

#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"
#include "vision/target_observation.h"

#include <memory>
#include <optional>

namespace eyeloop::vision {

/// Target frame o of a tag (ViSP's default tag frame, vpDetectorAprilTag with
/// setZAlignedWithCameraAxis(false)): origin at the centre of the tag; x towards the right edge
/// and y towards the top edge of the tag as printed (as apriltag_to_image draws it, row 0 at the
/// top); z = x cross y, out of the printed face towards a camera that sees it. A camera looking
/// straight at an upright tag thus has cRo = diag(1, -1, -1).
/// The model points (TargetObservation::model_points_o) are the four outer corners of the black
/// border, in the order bottom-left, bottom-right, top-right, top-left, at z = 0.
struct AprilTagOptions {
  /// Edge length of the tag's black border (ViSP's tag size), metres; must be > 0.
  double tag_size_m = 0.0;
  /// The tag to use. Empty: the image must show a single tag.
  std::optional<int> tag_id;
  /// AprilTag's quad_decimate: 1 detects quads at full resolution (most accurate).
  float quad_decimate = 1.0f;
  /// Refine AprilTag's corners by fitting lines to sub-pixel points on the outer edges of the
  /// black border (see EstimateAprilTagPose); false keeps the corners ViSP reports.
  bool refine_corners = true;
};

/// Detects AprilTag 36h11 tags in `image` and estimates the pose cMo of the chosen tag.
///
/// Corners: ViSP reports AprilTag's corners, in which the centre of the top-left pixel is at
/// (0.5, 0.5); they are moved by -0.5 px to this project's convention (CameraIntrinsics). With
/// `refine_corners` they are then refined: sub-pixel points along the four outer edges of the
/// black border, undistorted, one line fitted per edge, corners where adjacent lines meet
/// (AprilTag's own corners are off by up to 0.2 px on edges aligned with the pixel grid, which
/// tilts a frontal tag by up to a degree). If an edge yields too few points, AprilTag's corners
/// are kept.
///
/// Pose: a planar square has two poses that fit its corners almost equally well. The estimator
/// asks ViSP's getPose for both (homography + virtual visual servoing, and AprilTag's second
/// solution), refines each by ViSP's virtual visual servoing (vpPose::VIRTUAL_VS) on the
/// corners, undistorted by inverting the kud model, and keeps the one with the lower RMS
/// reprojection error; the other, when distinct, is TargetObservation::alternative_cMo.
///
/// Not detected (with the reason) when no tag is found, the chosen tag is not among those found
/// or is found twice, or no pose fits.
/// @throws InputError when tag_size_m <= 0 or not finite, tag_id is not in 0..586,
///         quad_decimate < 1, the intrinsics are invalid, the image is empty or its size differs
///         from the intrinsics' one, or several tags are seen and no tag_id is given (the
///         message names the image and the ids seen).
TargetObservation EstimateAprilTagPose(const GrayImage& image, const CameraIntrinsics& intrinsics,
                                       const AprilTagOptions& options);

/// EstimateAprilTagPose for a stream of images: builds ViSP's detector once (building it takes
/// about 120 ms, AprilTag's 36h11 decoding tables, against a few ms for a detection).
/// Not thread-safe: one estimator per thread.
class AprilTagEstimator {
 public:
  /// @throws InputError as EstimateAprilTagPose for invalid options.
  explicit AprilTagEstimator(const AprilTagOptions& options);
  ~AprilTagEstimator();
  AprilTagEstimator(const AprilTagEstimator&) = delete;
  AprilTagEstimator& operator=(const AprilTagEstimator&) = delete;

  const AprilTagOptions& options() const { return options_; }

  /// As EstimateAprilTagPose(image, intrinsics, options()).
  TargetObservation Estimate(const GrayImage& image, const CameraIntrinsics& intrinsics);

 private:
  struct Detector;
  AprilTagOptions options_;
  std::unique_ptr<Detector> detector_;
};

}  // namespace eyeloop::vision
