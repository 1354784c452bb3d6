// The pose of an AprilTag 36h11 in an image, with ViSP's detector (vpDetectorAprilTag).
#pragma once

#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"
#include "vision/target_observation.h"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <utility>
#include <vector>

namespace eyeloop::vision {

/// Target frame o of a tag (ViSP's default tag frame, vpDetectorAprilTag with
/// setZAlignedWithCameraAxis(false)): origin at the centre of the tag; x towards the right edge
/// and y towards the top edge of the tag as printed (as apriltag_to_image draws it, row 0 at the
/// top); z = x cross y, out of the printed face towards a camera that sees it. A camera looking
/// straight at an upright tag thus has cRo = diag(1, -1, -1).
/// The model points (TargetObservation::model_points_o) are the four outer corners of the black
/// border, in the order bottom-left, bottom-right, top-right, top-left, at z = 0.
struct AprilTagOptions {
  /// Edge length of the tag's black border (ViSP's tag size), metres; within
  /// kMinAprilTagSizeM..kMaxAprilTagSizeM.
  double tag_size_m = 0.0;
  /// The tag to use. Empty: the image must show a single tag.
  std::optional<int> tag_id;
  /// AprilTag's quad_decimate: 1 detects quads at full resolution (most accurate). Finite,
  /// >= 1, and small enough for each image to keep kMinDecimatedImageSidePx (see
  /// DecimatedImageSize).
  float quad_decimate = 1.0f;
  /// AprilTag's quad_sigma: the standard deviation (pixels of the decimated image) of a Gaussian
  /// blur applied before looking for quads; 0: none. Without it, pixel noise of 2 grey levels
  /// makes AprilTag's adaptive threshold cut flat areas into speckle, which is slow to segment:
  /// on 640x480 images with that noise (docs/benchmarks/servo_loop.md), 0.8 detects in about 2 ms instead
  /// of 10-12 ms at quad_decimate 2 and 6 ms instead of 43 ms at quad_decimate 1, and finds as
  /// many tags as without blur down to 19 px wide (1.0 is faster but misses a third of the tags
  /// 24 px wide); on a noiseless image the blur costs 0.3 ms. Only the quads come from the blurred
  /// image: with quad_decimate > 1 AprilTag decodes the tag and fits its edges on the input image;
  /// with quad_decimate 1, AprilTag 3.1 blurs its input in place, so on the blurred image. The
  /// corner refinement reads the caller's image. Finite, within 0..kMaxQuadSigmaPx, and its
  /// kernel (see BlurKernelSizePx) no wider than the decimated image.
  float quad_sigma = 0.8f;
  /// Refine AprilTag's corners by fitting lines to sub-pixel points on the outer edges of the
  /// black border (see EstimateAprilTagPose); false keeps the corners ViSP reports.
  bool refine_corners = true;
};

/// The number of tags in the 36h11 family: ids 0..586.
constexpr int kTag36h11Count = 587;

/// The preconditions of the AprilTag 3.1 that ViSP 3.5 bundles, which segfaults or aborts on an
/// assertion outside them instead of failing (checked before every call; see
/// tests/vision/apriltag_preconditions_test.cc):
/// - a tag size of 1e300 or 1e-300 m aborts its pose estimate (matd.cpp); 1e-4 and 100 m do not.
constexpr double kMinAprilTagSizeM = 1e-4;
constexpr double kMaxAprilTagSizeM = 100.0;
/// - an image of 4 rows or less segfaults it, whatever its width, after decimation too
///   (quad_decimate 240 on 640x480 images); 8 px is also the least in which the 8 cells across a
///   36h11 tag's black border can be told apart.
constexpr int kMinDecimatedImageSidePx = 8;
/// - a Gaussian kernel wider than the image writes outside it (its convolve), and the kernel's
///   width is 4 quad_sigma: quad_sigma 1000 aborts on a 640x480 image.
constexpr float kMaxQuadSigmaPx = 10.0f;

/// The four corners of a tag of black-border edge `tag_size_m` in its frame o, in the order of
/// TargetObservation::model_points_o above.
std::vector<Eigen::Vector3d> AprilTagCorners(double tag_size_m);

/// One tag found in an image: its id and its four corners (pixels, this project's convention,
/// refined when the options say so), in the order of AprilTagCorners.
struct DetectedTag {
  int id = 0;
  std::vector<Eigen::Vector2d> corners_px;
};

/// The size (width, height) of the image AprilTag 3.1 finds quads in, for an image of
/// `width` x `height` and `quad_decimate`: (width / 3 * 2, height / 3 * 2) for 1.5, else
/// width / floor(quad_decimate) (integer division, the smaller of the formulas of AprilTag's
/// versions, 1 + (width - 1) / factor and width / factor). Precondition: quad_decimate >= 1.
std::pair<int, int> DecimatedImageSize(int width, int height, float quad_decimate);

/// The width of AprilTag 3.1's blur kernel for quad_sigma, pixels of the decimated image:
/// floor(4 sigma), made odd; no blur (1) below 0.25.
int BlurKernelSizePx(float quad_sigma);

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
/// asks ViSP's getPose for both (AprilTag's homography pose and its second solution), refines
/// each once by ViSP's virtual visual servoing (vpPose::VIRTUAL_VS) on the corners, undistorted
/// by inverting the kud model, and keeps the one with the lower RMS reprojection error; the
/// other, when distinct, is TargetObservation::alternative_cMo.
///
/// Not detected (with the reason) when no tag is found, the chosen tag is not among those found
/// or is found twice, or no pose fits.
/// @throws InputError when tag_size_m is not in kMinAprilTagSizeM..kMaxAprilTagSizeM, tag_id is
///         not in 0..586, quad_decimate is not finite or < 1, quad_sigma is not in
///         0..kMaxQuadSigmaPx, the intrinsics are invalid for the image
///         (ValidateIntrinsicsForImage), the image is empty or its size differs from the
///         intrinsics' one, the decimated image has a side below kMinDecimatedImageSidePx or is
///         narrower than the blur kernel, or several tags are seen and no tag_id is given (the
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

  /// Every AprilTag 36h11 in `image` (options().tag_id not applied), in the detector's order,
  /// its corners as EstimateAprilTagPose finds and refines them (4 of them but for a faulty
  /// detection); empty when there is none.
  /// @throws InputError as EstimateAprilTagPose for the image and intrinsics.
  std::vector<DetectedTag> DetectTags(const GrayImage& image, const CameraIntrinsics& intrinsics);

 private:
  struct Detector;
  // The tags found, their corners as AprilTag gives them (moved to this project's convention).
  std::vector<DetectedTag> DetectUnrefined(const GrayImage& image,
                                           const CameraIntrinsics& intrinsics);
  // The tag's corners refined on its edges when the options say so and an edge allows.
  void Refine(const GrayImage& image, const CameraIntrinsics& intrinsics, DetectedTag* tag) const;
  AprilTagOptions options_;
  std::unique_ptr<Detector> detector_;
};

}  // namespace eyeloop::vision
