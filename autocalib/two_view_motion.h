// The relative motion of a camera between two images of an unknown, static scene, from matched
// points: robust model selection between epipolar geometry and a homography, then the motion.
//
// Frames: c1 and c2 are the camera frames at images 1 and 2 (x right, y down, z along the
// optical axis). The result is c1Mc2, the pose of camera 2 in camera 1: it maps c2-coordinates to
// c1-coordinates, c1_X = c1Rc2 * c2_X + c1tc2. Lingrand (RR-3682, section 6)
// writes the motion the other way, M2 = R M1 + t: its R is c2Rc1 = c1Rc2^T and its t is
// c2tc1 = -c1Rc2^T c1tc2; its plane n^T M1 = d is expressed in c1, as plane_normal_c1 here.
// Units: inputs are normalized image coordinates (x = X / Z, y = Y / Z, no unit); thresholds are
// in pixels and converted with TwoViewOptions::focal_px; the translation has no unit (two views
// fix a motion only up to scale): it has norm 1 when it is known and is zero for a rotation.
//
// The models (RR-3682 6.1): a homography relates two perspective images exactly when the camera
// does not translate (H = c2Rc1) or the scene is a plane (H = c2Rc1 + c2tc1 n^T / d); any other
// motion of a general scene gives epipolar geometry, the essential matrix E = [c2tc1]x c2Rc1
// with x2^T E x1 = 0. All three are fitted (OpenCV's USAC for E and H, then Gauss-Newton with
// Levenberg-Marquardt damping on the Sampson errors of the inliers) and compared by Torr's
// geometric robust information criterion (GRIC), which weighs each model's residuals against its
// dimension and number of parameters.
#pragma once

#include "core/input_error.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace eyeloop::autocalib {

/// Which relation between the two images explains the correspondences.
enum class TwoViewModel {
  /// Epipolar geometry of a translating camera and a general scene: rotation and translation
  /// direction are both known.
  kEssential,
  /// A homography with no translation (RR-3682 6.1, t = 0): the rotation is known, the translation
  /// is zero, or too small to be seen in the images.
  kHomographyRotation,
  /// A homography induced by a scene plane (RR-3682 6.1, H = R + t n^T / d): rotation, translation
  /// direction and the plane are known, up to the two-fold ambiguity of the decomposition.
  kHomographyPlane,
  /// Too few correspondences, or no model could be fitted: see TwoViewMotion::reason.
  kUnusable,
};

/// The readable name of a model: "essential", "homography-rotation", "homography-plane",
/// "unusable".
const char* TwoViewModelName(TwoViewModel model);

/// Settings of EstimateTwoViewMotion.
struct TwoViewOptions {
  /// A correspondence is an inlier of a model when its Sampson distance (the first-order
  /// distance, in the joint space of both images, to the model) is at most this, in pixels.
  /// Must be > 0. About 3 times noise_sigma_px: at 2 times, a homography (whose distance has two
  /// degrees of freedom) already loses 14 % of its true inliers, and the motions are 10 to 25 %
  /// less accurate than at 3 times (0.5 px noise, tests/autocalib/two_view_motion_test.cc).
  double inlier_threshold_px = 1.5;
  /// The standard deviation of the image-point noise, per coordinate, in pixels, which the GRIC
  /// scores residuals against. Must be > 0.
  double noise_sigma_px = 0.5;
  /// Converts pixels to normalized coordinates: a normalized distance is pixels / focal_px.
  /// Use the camera's focal length in pixels. Must be > 0.
  double focal_px = 600.0;
  /// RANSAC's confidence that one drawn sample is outlier-free. Must be in (0, 1).
  double ransac_confidence = 0.9999;
  /// The largest number of RANSAC draws per model. Must be >= 1.
  int ransac_iterations = 2000;
  /// The fewest inliers a usable model may have, and so the fewest correspondences the input
  /// may have. Must be >= 8.
  int min_inliers = 30;
  /// When the median rotation-compensated parallax (TwoViewMotion::median_parallax_px) of the
  /// selected model's inliers is below this, in pixels, the translation is deemed not seen and
  /// the motion is reported as a rotation, whatever GRIC said. Noise alone gives a median of
  /// about 1.7 noise_sigma_px, so values below that change nothing. Must be >= 0.
  double min_parallax_px = 1.0;
  /// The seed of the robust estimation's random draws; a given seed gives a given answer.
  std::uint32_t seed = 1;
  /// When false, the motion is OpenCV's robust estimate as it comes (cv::recoverPose for E, the
  /// nearest rotation or cv::decomposeHomographyMat for H), for comparison and diagnostics;
  /// inliers, errors and GRIC are then those of the unrefined models.
  bool refine = true;
};

/// One physically possible reading of a plane-induced homography.
struct PlaneSolution {
  /// Pose of camera 2 in camera 1; the translation c1tc2 has norm 1.
  Eigen::Isometry3d c1Mc2 = Eigen::Isometry3d::Identity();
  /// Unit normal of the plane in c1, pointing away from camera 1: every point X on the plane
  /// (c1-coordinates) has plane_normal_c1.dot(X) = plane_distance.
  Eigen::Vector3d plane_normal_c1 = Eigen::Vector3d::Zero();
  /// Distance of the plane from camera 1's centre, in units of the translation |c1tc2| (> 0).
  double plane_distance = 0.0;
};

/// The motion between two images, the model it was read from, and why that model.
struct TwoViewMotion {
  TwoViewModel model = TwoViewModel::kUnusable;
  /// False for kUnusable, when no other field but `reason` and the GRIC scores means anything.
  bool usable() const { return model != TwoViewModel::kUnusable; }

  /// Pose of camera 2 in camera 1 (maps c2-coordinates to c1-coordinates). The translation has
  /// norm 1 for kEssential and kHomographyPlane (its scale cannot be seen in two images) and is
  /// zero for kHomographyRotation. Identity for kUnusable.
  Eigen::Isometry3d c1Mc2 = Eigen::Isometry3d::Identity();
  /// Indices into the input correspondences of the inliers of the selected model: Sampson
  /// distance at most inlier_threshold_px and, for kEssential and kHomographyPlane, in front of
  /// both cameras. Sorted increasingly.
  std::vector<int> inliers;

  /// kHomographyPlane only (zero otherwise): the chosen solution's plane, as in PlaneSolution.
  Eigen::Vector3d plane_normal_c1 = Eigen::Vector3d::Zero();
  double plane_distance = 0.0;
  /// kHomographyPlane only: the other solution of the decomposition when it too puts every
  /// inlier in front of both cameras. The two images cannot tell it from the chosen one (the
  /// choice is a preference, see EstimateTwoViewMotion); a third view can. Empty otherwise.
  std::vector<PlaneSolution> plane_alternatives;

  /// Root mean square Sampson distance of the inliers to the selected model, pixels.
  double rms_px = 0.0;
  /// Median over the inliers of the selected model (before any parallax override) of
  /// |x2 - proj(c2Rc1 x1)|, pixels, with c2Rc1 the rotation that best explains those inliers on
  /// its own (least squares): the image motion that no rotation explains, which is what makes a
  /// translation visible. Under pure rotation it is noise only, ~1.7 noise_sigma_px.
  double median_parallax_px = 0.0;

  /// Torr's GRIC of each fitted model (lower is better), computed with noise_sigma_px over the
  /// correspondences that are inliers of at least one model; +infinity when that model could
  /// not be fitted. Essential: d = 3, k = 5; homography: d = 2, k = 8; rotation (a homography
  /// H = R): d = 2, k = 3.
  double gric_essential = std::numeric_limits<double>::infinity();
  double gric_homography = std::numeric_limits<double>::infinity();
  double gric_rotation = std::numeric_limits<double>::infinity();

  /// Why this model, in words and numbers (GRIC scores, inlier counts, errors, parallax, the
  /// plane ambiguity), or why the pair is unusable.
  std::string reason;
};

/// The motion of the camera between two images, from matched points that may include outliers.
///
/// `x1[i]` and `x2[i]` are the undistorted normalized coordinates (x = X / Z, y = Y / Z) of one
/// scene point in image 1 and image 2.
///
/// Method: OpenCV's USAC (uniform sampling, MSAC score, local optimisation; seeded with
/// options.seed) fits an essential matrix and a homography; each is refined by Levenberg-Marquardt
/// on the Sampson distances of its inliers, alternating with inlier re-selection: E as (c2Rc1,
/// c2tc1) with the translation on the unit sphere, H as a 3x3 matrix of unit norm. A pure
/// rotation is fitted from the nearest rotation to H (scaled to det 1) and refined likewise. The
/// model with the lowest GRIC (Torr, "An assessment of information criteria for motion model
/// selection", 1997), GRIC = sum_i min(e_i^2 / sigma^2, 2 (4 - d)) + ln(4) d n + ln(4 n) k,
/// wins. The sum runs over the n correspondences that some model explains (an inlier of E, H or
/// the rotation), not over all: Torr's cap charges a gross outlier 0.6 more under H than under
/// E, so 20 % outliers, which say nothing about the scene, would hand planes to E. RR-3682 6.1's
/// two homography cases are told apart the same way, the rotation being the
/// homography with 3 parameters instead of 8, i.e. "H is a rotation within the noise". Then, if
/// the median rotation-compensated parallax is below options.min_parallax_px, the translation
/// is not seen and the motion is reported as a rotation.
///
/// Plane: cv::decomposeHomographyMat gives four solutions; those that put the inliers in front
/// of both cameras survive (cv::filterHomographyDecompByVisibleRefpoints, then a check of the
/// depths in both cameras). When two survive, as they usually do, the preferred one is the
/// plane that faces both cameras more squarely: the larger min(n_c1 . z, n_c2 . z), where z is
/// the optical axis. The wrong solution of a camera that moves sideways in front of a plane
/// tilts the plane towards the translation, so it loses; when the translation is along the
/// optical axis the preference is weak, and `reason` gives both scores. The other solution is
/// returned in plane_alternatives.
///
/// Never throws for data that no model fits: the result is then kUnusable with the reason.
/// @throws InputError if x1 and x2 differ in size, a coordinate is not finite, or an option is
///         out of its range.
TwoViewMotion EstimateTwoViewMotion(const std::vector<Eigen::Vector2d>& x1,
                                    const std::vector<Eigen::Vector2d>& x2,
                                    const TwoViewOptions& options = {});

}  // namespace eyeloop::autocalib
