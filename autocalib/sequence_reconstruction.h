// Camera poses and scene points from a sequence of images of an unknown, static scene, known up to
// one scale: the camera motions of target-free hand-eye calibration (Andreff et al., RR-3507, ch.
// 4).
//
// Frames: c_i is the camera frame at image i. A reconstruction is made of segments of images
// chained together; segment s has its own world frame w_s, the camera frame of its first image,
// and its own length unit, the distance between the centres of its first two cameras. cMw[i]
// is the pose of w_s in c_i (ViSP aMb: maps w_s-coordinates to c_i-coordinates), its
// translation in that unit. Metric length = lambda * reconstructed length, for an unknown
// lambda per segment (RR-3507 eq. 4.1).
//
// Method, image pair by image pair (i, i + 1):
//  1. two_view_motion.h on the pair's matches: the model (essential matrix or homography, and
//     why), the motion up to scale, and the matches that agree with it;
//  2. tracks: the agreeing matches linked through the images (a keypoint matched forwards and
//     backwards is one scene point); a track that meets an image twice is dropped;
//  3. a segment starts at the pair of unplaced images whose motion shows its translation best
//     (essential or plane homography, the largest rotation-compensated parallax: a small
//     baseline would leave the segment with the first pair's bas-relief ambiguity): its two
//     cameras, its points triangulated; every following image is placed by
//     PnP (OpenCV's RANSAC, then Levenberg-Marquardt) on the points it sees, new points are
//     triangulated, and the whole segment is bundle adjusted (bundle_adjustment.h), dropping
//     observations that stay far out. A pure-rotation pair needs no translation: PnP places it
//     as any other, and the images before the start are placed backwards the same way. When an
//     image sees too few reconstructed points, the chain breaks there, and a new segment starts
//     at the best remaining pair.
// Every image's chaining is reported, so that one broken link is seen and said.
#pragma once

#include "autocalib/bundle_adjustment.h"
#include "autocalib/features.h"
#include "autocalib/triangulation.h"
#include "autocalib/two_view_motion.h"
#include "core/progress.h"
#include "vision/feature_sequence.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace eyeloop::autocalib {


struct ReconstructionOptions {
  /// Per pair. Its focal_px is also the pixel scale of every threshold below; set it to the
  /// camera's focal length.
  TwoViewOptions two_view;
  /// Points are triangulated from rays at least 0.5 deg apart (triangulation.h's default is
  /// 1.5): the bundle adjustment refines such points, and they hold together a sequence of
  /// small baselines, such as the lever arm's few centimetres under pure robot rotations.
  TriangulationOptions triangulation = [] {
    TriangulationOptions options;
    options.min_parallax_rad = 0.5 * 3.14159265358979323846 / 180.0;
    return options;
  }();
  BundleAdjustmentOptions bundle;
  /// An image is placed when at least this many reconstructed points agree with its PnP pose.
  int min_pnp_inliers = 30;
  double pnp_threshold_px = 2.0;  ///< PnP RANSAC inlier threshold, pixels
  /// Observations whose residual stays above this after bundle adjustment are dropped, pixels.
  double max_residual_px = 3.0;
  /// Called per pair ("two-view motions"), per image placed ("placement"), and per iteration of
  /// each bundle adjustment ("bundle adjustment", of its max_iterations); may be empty.
  ProgressCallback progress;
};

/// What happened to one consecutive image pair.
struct PairReport {
  int from = 0;
  int to = 0;
  int matches = 0;       ///< candidate matches
  TwoViewMotion motion;  ///< the model and why (motion.reason); its inliers index the matches
  /// Whether images `from` and `to` ended in one segment (their motion shares its scale).
  bool chained = false;
};

/// What happened to one image.
struct ImageReport {
  int segment = -1;      ///< its segment, -1 when it could not be placed
  int observations = 0;  ///< its observations of reconstructed points, after outlier removal
  std::string how;       ///< "first camera", "pair 3-4 motion", "PnP on 412 points", or why not
};

struct SceneReconstruction {
  /// Pose of the segment's world frame in camera i; empty when image i could not be placed.
  std::vector<std::optional<Eigen::Isometry3d>> cMw;
  std::vector<ImageReport> images;
  std::vector<PairReport> pairs;
  int segment_count = 0;
  /// segment_origin[s]: the image whose camera frame is segment s's world frame w.
  std::vector<int> segment_origin;
  /// Reconstructed points, in the frame w of their segment (point_segment).
  std::vector<Eigen::Vector3d> points;
  std::vector<int> point_segment;
  /// RMS reprojection error (px, per coordinate) of the final bundle adjustments.
  double rms_px = 0.0;

  /// The uncertainty of one segment's camera poses from its final bundle adjustment.
  struct CameraCovariance {
    std::vector<int> images;  ///< the image of each camera block, in block order
    /// 6n x 6n covariance of the pose perturbations of bundle_adjustment.h (cMw <- Exp(delta)
    /// cMw, delta = (v, w) in the camera frame), cross terms included, in the segment's gauge
    /// (its first camera fixed, its first baseline held), for a keypoint noise of at least
    /// two_view.noise_sigma_px (the adjustment's own estimate when larger): empty when not
    /// computed.
    Eigen::MatrixXd covariance;
  };
  std::vector<CameraCovariance> camera_covariances;  ///< one per segment

  /// True when every image was placed in one segment: all motions share one scale.
  bool IsOneSegment() const;
  int PlacedImages() const;
};

/// Reconstructs the sequence (file comment). Never throws for images that cannot be chained:
/// the reports say why.
/// @throws InputError when the sizes disagree (names and keypoints per image, matches per
///         pair), a match index is out of range, or a keypoint is not finite.
SceneReconstruction ReconstructSequence(const vision::FeatureSequence& sequence,
                                        const ReconstructionOptions& options = {});

}  // namespace eyeloop::autocalib
