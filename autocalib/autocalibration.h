// Hand-eye calibration without a calibration target (Andreff et al., RR-3507, chapter 4): the
// camera's motions come from images of an unknown static scene, reconstructed up to scale
// (sequence_reconstruction.h), and the hand-eye transform and the scale come out together from
// calib's scale-aware solver.
//
// Frames and units: f robot base, e end-effector, c camera, w the reconstruction's world frame
// (the camera frame of the image where the first segment started, segment_origin[0]). fMe_i is the
// robot pose at image i, in metres. The answer is eMc (metres) and the scale lambda: metric camera
// translation = lambda * reconstructed translation (RR-3507 eq. 4.1), i.e. lambda is the length, in
// metres, of the reconstruction's unit.
//
// Which scale model (RR-3507 4.3 / 4.4):
//  - the whole sequence chains into one segment (images that could not be placed are left out
//    and reported): every motion shares one scale; the stations (fMe_i, c_iMw) go to
//    calib::Calibrate with ScaleModel::kCommon (linear, robust, maximum likelihood with the
//    scale). When the robot only rotates, lambda is unobservable (RR-3507 4.2) and calib says so.
//    eMc's covariance is then propagated from the bundle adjustment's camera covariance (its
//    poses share their errors, which calib's per-station noise model does not know);
//  - the chain breaks into several segments: each consecutive motion gets its own scale (the
//    motions inside a segment from its poses, a link between segments from its pair's
//    two-view motion); the linear per-motion solver (4.4) answers. Pure-rotation links carry no
//    translation and so no scale equation: they are left out.
#pragma once

#include "autocalib/determination.h"
#include "autocalib/features.h"
#include "autocalib/sequence_reconstruction.h"
#include "calib/handeye_estimate.h"
#include "calib/kronecker.h"
#include "calib/pipeline.h"
#include "core/progress.h"
#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"

#include <Eigen/Geometry>

#include <string>
#include <utility>
#include <vector>

namespace eyeloop::autocalib {

struct AutocalibrationOptions {
  FeatureOptions features;
  /// An image with fewer keypoints than this cannot be placed reliably: refused, named.
  int min_keypoints = 100;
  /// Its two_view.focal_px is replaced by the camera's px when calibrating from images.
  ReconstructionOptions reconstruction;
  /// Its scale model is chosen here (file comment); the rest is passed to calib::Calibrate.
  calib::PipelineOptions calibration;
  /// How well the camera's principal point is known, pixels (>= 0). Its error turns every
  /// camera pose by the same small rotation about the camera's x and y axes, which AX = XB takes
  /// into eMc without a trace in any residual: eMc's rotation covariance gets
  /// (sigma / focal_px)^2 about those two axes. A calibrated lens is good to about half a pixel.
  double principal_point_sigma_px = 0.5;
  DeterminationOptions determination;
  /// Called per image ("features"), per pair ("matching"), then by the reconstruction
  /// (ReconstructionOptions::progress); may be empty.
  ProgressCallback progress;
};

struct AutocalibrationResult {
  calib::HandEyeEstimate estimate;  ///< eMc, lambda (scale / scales), verdict, covariance
  calib::ScaleModel scale_model = calib::ScaleModel::kCommon;
  SceneReconstruction reconstruction;
  std::vector<int> keypoints;  ///< per image (image input only)
  /// The images whose stations the estimate used (0-based, input order); calib's inliers and
  /// outliers in `estimate` are image indices too.
  std::vector<int> images_used;
  /// ScaleModel::kPerMotion: the (from, to) images of each motion, in the order of
  /// estimate.scales.
  std::vector<std::pair<int, int>> scaled_motions;
  /// The verdict per component, from the covariance (DeterminationOptions). `estimate` agrees:
  /// a rotation not determined makes it kUnobservable, a translation not determined
  /// kRotationOnly (translation zeroed), lambda not determined leaves no `scale`; its
  /// covariance is set whenever the rotation is determined.
  ComponentVerdict rotation;
  ComponentVerdict translation;
  ComponentVerdict scale;
  /// The camera motions left out because they break the rigidity invariants against the
  /// robot's motion (each: "image a -> image b: why").
  std::vector<std::string> rejected_motions;
  /// Why some images or motions were left out, in words; empty when none was.
  std::string notes;
};

/// Autocalibrates from keypoints and matches already in normalized coordinates (e.g. tracked by
/// the caller, or synthetic ones in a benchmark).
/// @throws InputError when fMe and the sequence disagree in size, a pose is not a rigid
///         transform, or the sequence is malformed (see ReconstructSequence).
AutocalibrationResult AutocalibrateFromFeatures(const std::vector<Eigen::Isometry3d>& fMe,
                                                const vision::FeatureSequence& sequence,
                                                const AutocalibrationOptions& options = {});

/// Autocalibrates from the images taken at robot poses fMe: SIFT keypoints (features.h),
/// undistorted with the intrinsics, matched between consecutive images, then as
/// AutocalibrateFromFeatures.
/// @throws InputError when the numbers of images and poses differ, an image is malformed or of
///         another size than the intrinsics state, or an image has fewer than min_keypoints
///         keypoints (named, with the count).
AutocalibrationResult Autocalibrate(const std::vector<Eigen::Isometry3d>& fMe,
                                    const std::vector<vision::GrayImage>& images,
                                    const vision::CameraIntrinsics& intrinsics,
                                    const AutocalibrationOptions& options = {});

}  // namespace eyeloop::autocalib
