// Camera models of Lingrand (RR-3682) (Lingrand, "Approximations de la projection perspective :
// modèle combiné et étude des singularités homographiques", INRIA RR-3682, 1999), sections 2-3:
// the perspective projection (eq. 1) and its approximations, para-perspective (eqs. 2-4),
// ortho-perspective (section 3.3) and orthographic or weak perspective (eq. 5), with the combined
// model of eq. 6, its modal parameters (lambda, mu) and the table of intrinsic parameters.
//
// Frames: camera frame c, x right, y down, z along the optical axis, origin at the optical centre
// (RR-3682's R'); world frame w. A camera's pose is cMw, ViSP's aMb convention: the pose of w in
// c, mapping w-coordinates to c-coordinates (c_X = cMw * w_X). Image points (u, v) are pixels,
// u to the right and v down from the top-left corner (RR-3682's R_i).
//
// Units: metres for scene points; pixels for u, v, u0, v0. The perspective alpha_u, alpha_v and
// gamma are pixels (focal length times pixel density); the hatted (para-perspective and
// orthographic) alpha_u, alpha_v, gamma, beta_u, beta_v are pixels per metre, being the
// perspective ones divided by the mean depth Z0.
//
// Every model is a 3x4 projection matrix P acting on homogeneous points: kappa * (u, v, 1)^T =
// P * (X, Y, Z, 1)^T. For the perspective model kappa = Z; for para-perspective and orthographic
// projection the last row of P is (0, 0, 0, 1), so kappa = 1 (affine cameras). The ortho-
// perspective projection is not an instance of eq. 6, but it too is a 3x4 matrix (the
// composition of an affine orthogonal projection onto a plane and a perspective projection),
// whose denominator is the first-degree polynomial RR-3682 prints in section 3.3.
#pragma once

#include "core/input_error.h"

#include <Eigen/Geometry>

#include <string>

namespace eyeloop::projection {

/// A 3x4 projection matrix (pixels from homogeneous metres).
using Matrix34d = Eigen::Matrix<double, 3, 4>;

/// The projection models of RR-3682.
enum class ProjectionModel {
  kPerspective,       ///< RR-3682 eq. 1, the pinhole camera
  kParaPerspective,   ///< RR-3682 3.2, eqs. 2-4: parallel projection along the ray to the centroid
  kOrthoPerspective,  ///< RR-3682 3.3: orthogonal projection onto the plane normal to that ray
  kOrthographic,      ///< RR-3682 3.4, eq. 5: weak perspective (scaled orthographic)
};

/// "perspective", "para-perspective", "ortho-perspective" or "orthographic".
std::string ModelName(ProjectionModel model);

/// The physical intrinsic parameters of eq. 1, all in pixels: alpha_u = f k_u, alpha_v = f k_v,
/// gamma (skew), (u0, v0) the principal point.
struct PinholeIntrinsics {
  double alpha_u = 1.0;
  double alpha_v = 1.0;
  double gamma = 0.0;
  double u0 = 0.0;
  double v0 = 0.0;
};

/// The intrinsic parameters of the combined model (eq. 6), RR-3682's hatted values: pixels
/// per metre for the linear ones (pixels for the perspective model), pixels for u0, v0.
struct CombinedIntrinsics {
  double alpha_u = 1.0;
  double alpha_v = 1.0;
  double gamma = 0.0;
  double beta_u = 0.0;
  double beta_v = 0.0;
  double u0 = 0.0;
  double v0 = 0.0;
};

/// The modal parameters of eq. 6, each 0 or 1 (RR-3682 3.5): perspective (1, 1), para-perspective
/// (1, 0), orthographic (0, 0).
struct ModalParameters {
  int lambda = 1;
  int mu = 1;
};

/// The modal parameters of `model` (RR-3682 3.5, first table).
/// @throws InputError for kOrthoPerspective, which eq. 6 does not cover.
ModalParameters ModalParametersOf(ProjectionModel model);

/// The model whose modal parameters are (lambda, mu).
/// @throws InputError unless (lambda, mu) is one of the table's (1, 1), (1, 0), (0, 0).
ProjectionModel ModelOfModalParameters(const ModalParameters& modal);

/// RR-3682's second table (3.5): the hatted intrinsics of `model` from the physical intrinsics
/// and the scene centroid M0 = (X0, Y0, Z0) in the camera frame (metres).
///  - perspective: alpha, gamma, u0, v0 unchanged, beta = 0 (the centroid is unused);
///  - para-perspective: eq. 2, alpha / Z0, gamma / Z0, beta_u = -(alpha_u X0 + gamma Y0) / Z0^2,
///    beta_v = -alpha_v Y0 / Z0^2, u0 + (alpha_u X0 + gamma Y0) / Z0, v0 + alpha_v Y0 / Z0;
///  - orthographic: alpha / Z0, gamma / Z0, beta = 0, u0, v0 unchanged (only Z0 is used).
/// @throws InputError for kOrthoPerspective, for invalid intrinsics (see ValidateIntrinsics) or
///         when the model needs a centroid and Z0 is not > 0.
CombinedIntrinsics CombinedIntrinsicsOf(ProjectionModel model, const PinholeIntrinsics& intrinsics,
                                        const Eigen::Vector3d& c_centroid);

/// Eq. 2 from left to right: the para-perspective intrinsics; the same as
/// CombinedIntrinsicsOf(kParaPerspective, intrinsics, c_centroid).
CombinedIntrinsics ParaPerspectiveFromPinhole(const PinholeIntrinsics& intrinsics,
                                              const Eigen::Vector3d& c_centroid);

/// The physical parameters recovered from para-perspective ones by eq. 2.
struct PinholeAndCentroid {
  PinholeIntrinsics intrinsics;
  Eigen::Vector3d c_centroid = Eigen::Vector3d::Zero();  ///< (X0, Y0, Z0), metres, frame c
};

/// Eq. 2 from right to left: the physical intrinsics and the centroid from the para-perspective
/// intrinsics and the mean depth Z0 (metres), which RR-3682 calls a scale factor: the seven
/// para-perspective values fix the five intrinsics and the viewing direction (X0/Z0, Y0/Z0), not
/// Z0. Note: RR-3682 prints u0 = u0_para - beta_u Z0 and v0 = v0_para - beta_v Z0; the forward
/// half of eq. 2 gives u0 = u0_para + beta_u Z0, v0 = v0_para + beta_v Z0, used here.
/// @throws InputError unless `para` has alpha_u, alpha_v > 0, finite values, and Z0 > 0.
PinholeAndCentroid PinholeFromParaPerspective(const CombinedIntrinsics& para, double Z0);

/// Eq. 6: the combined projection matrix
///   [ alpha_u  gamma    lambda beta_u + mu u0   (1 - mu) u0 ]
///   [ 0        alpha_v  lambda beta_v + mu v0   (1 - mu) v0 ]
///   [ 0        0        mu                      1 - mu      ]
/// with the hatted `intrinsics`. (Eq. 6 writes the unhatted u0, v0 in the third column; there
/// they are multiplied by mu, which is 1 only in the perspective model, where both agree.)
/// @throws InputError unless (lambda, mu) is in the table (see ModelOfModalParameters).
Matrix34d CombinedProjectionMatrix(const ModalParameters& modal,
                                   const CombinedIntrinsics& intrinsics);

/// The 3x4 projection matrix of `model` in the camera frame: eq. 1, 4 or 5 (through eq. 6 and
/// the table) or, for the ortho-perspective model, K [I - g g^T / |g|^2 | g] with K the 3x3
/// upper-triangular intrinsic matrix of eq. 1 and g = c_centroid: the orthogonal projection onto
/// the plane through M0 normal to g, followed by the perspective projection (RR-3682 3.3).
/// @throws InputError as CombinedIntrinsicsOf; for kOrthoPerspective when Z0 is not > 0.
Matrix34d CameraFrameProjectionMatrix(ProjectionModel model, const PinholeIntrinsics& intrinsics,
                                      const Eigen::Vector3d& c_centroid);

/// @throws InputError naming the field, unless alpha_u, alpha_v > 0 and every value is finite.
void ValidateIntrinsics(const PinholeIntrinsics& intrinsics);

/// A camera of one of RR-3682's models at a pose.
struct Camera {
  ProjectionModel model = ProjectionModel::kPerspective;
  PinholeIntrinsics intrinsics;
  /// The scene centroid M0 = (X0, Y0, Z0) in this camera's frame c (metres), which the
  /// approximations linearise about: its direction is the viewing direction of a
  /// para-perspective or ortho-perspective camera, Z0 > 0 its mean depth. Unused by the
  /// perspective model; only Z0 is used by the orthographic one.
  Eigen::Vector3d c_centroid = Eigen::Vector3d(0.0, 0.0, 1.0);
  Eigen::Isometry3d cMw = Eigen::Isometry3d::Identity();  ///< pose of the world w in c
};

/// A camera of `model` at pose cMw whose centroid is the world point `w_centroid` (metres),
/// i.e. c_centroid = cMw * w_centroid: the camera linearises about the scene point it looks at.
Camera CameraLookingAt(ProjectionModel model, const PinholeIntrinsics& intrinsics,
                       const Eigen::Isometry3d& cMw, const Eigen::Vector3d& w_centroid);

/// The 3x4 matrix mapping homogeneous world points to homogeneous pixels:
/// CameraFrameProjectionMatrix(...) * cMw.
/// @throws InputError as CameraFrameProjectionMatrix.
Matrix34d ProjectionMatrix(const Camera& camera);

/// The optical centre of a camera: the point of the scene (possibly at infinity) whose image is
/// undefined, i.e. the null vector of ProjectionMatrix(camera).
struct CameraCentre {
  /// False: the perspective centre, a finite point. True: a direction, the centre of an affine
  /// (para-perspective, orthographic) or ortho-perspective camera being at infinity in the
  /// direction of parallel projection.
  bool at_infinity = false;
  /// The centre (metres, frame w) or the unit direction of projection (frame w; sign arbitrary).
  Eigen::Vector3d w_point_or_direction = Eigen::Vector3d::Zero();
};

/// The centre of `camera`: w_C = inv(cMw) * (0, 0, 0) for the perspective model; the world
/// direction of the centroid ray, wRc * g / |g| with wRc = cRw^T, for para- and ortho-perspective
/// cameras; the optical axis wRc * (0, 0, 1) for the orthographic one.
/// @throws InputError as ProjectionMatrix.
CameraCentre CentreOf(const Camera& camera);

/// The pixel (u, v) of the world point `w_point` (metres).
/// @throws InputError as ProjectionMatrix, or if the point has no image (a perspective point in
///         the focal plane, Z = 0).
Eigen::Vector2d Project(const Camera& camera, const Eigen::Vector3d& w_point);

}  // namespace eyeloop::projection
