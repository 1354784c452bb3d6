// When a homography relates the two images of a scene, per projection model (Lingrand, RR-3682,
// section 6 and its final table):
//
//   projection        motion condition                  geometric condition
//   perspective       no translation                    any plane (*)
//   para-perspective  rotation axis along the viewing   plane Z = a (X - X0) + b (Y - Y0) + Z0,
//                     direction                         not through the optical centre
//   orthographic      rotation axis along the optical   plane Z = a X + b Y + Z0
//                     axis
//
// All rows are one statement about the cameras' centres (the null vectors of their 3x4
// matrices): the images are related by a homography for every scene when the two centres
// coincide, and for a planar scene when the plane contains neither centre. The perspective centre
// is the optical centre; the centre of a para-perspective camera is the point at infinity in its
// direction of parallel projection, the ray to its centroid (RR-3682 3.2.1), and that of an
// orthographic camera the point at infinity of its optical axis. Hence:
//  - perspective: the optical centres coincide, i.e. c2Mc1 has no translation (RR-3682 6.1);
//  - para-perspective: the two directions of projection are parallel in the scene, i.e. the
//    RR-3682's K of eq. 17 vanishes. With the same viewing direction g in both camera frames (the
//    RR-3682's assumption, one (X0, Y0, Z0) for both images) this is c2Rc1 g = +-g: the rotation
//    axis is along the viewing direction and the translation is free (RR-3682 6.2.2). For two
//    cameras looking at the same scene point it means the second centre lies on the first one's
//    ray to that point, whatever the rotation;
//  - orthographic: the optical axes are parallel, c2Rc1 z = +-z: the rotation axis is along the
//    optical axis, the translation free (RR-3682 6.3.1, K' = 0);
//  - planes: for a perspective pair a plane through neither optical centre (*: RR-3682 says
//    "any plane"; one through a centre images to a line); for an affine pair a plane parallel to
//    neither direction of projection, det B != 0 in RR-3682 6.2.1, which for a plane through the
//    centroid is the table's footnote Z0 != a X0 + b Y0 (the plane misses the optical centre).
// The ortho-perspective camera, which section 6 leaves out, has its centre at infinity along
// the ray to its centroid too, and is handled like the para-perspective one.
//
// Frames: cameras carry cMw (camera_model.h); the plane is given in the world frame w by Eigen's
// Hyperplane n . w_X + offset = 0 (metres). Units: distances in metres, angles in radians, H
// maps pixels of image 1 to pixels of image 2.
#pragma once

#include "projection/camera_model.h"

#include <Eigen/Geometry>

#include <optional>
#include <string>

namespace eyeloop::projection {

/// Tolerances of CheckHomographyConditions.
struct HomographyConditionOptions {
  /// Perspective cameras: centres closer than this are the same, and a plane closer than this
  /// to a centre contains it (metres). Must be >= 0.
  double distance_tolerance = 1e-9;
  /// Other models: directions of projection closer than this are parallel, and a plane at a
  /// smaller angle to a direction of projection contains it (radians). Must be >= 0.
  double angle_tolerance = 1e-9;
};

/// Which of RR-3682's conditions hold for two cameras and, if one does, the homography.
struct HomographyConditions {
  /// RR-3682's "condition sur le mouvement": the two centres coincide, so a homography relates
  /// the images of every scene.
  bool motion = false;
  /// RR-3682's "condition géométrique": a plane was given and contains neither centre, so a
  /// homography relates the images of the points of that plane.
  bool scene_plane = false;
  bool HomographyExists() const { return motion || scene_plane; }
  /// The condition that holds, in the words of RR-3682's table for the cameras' model (the
  /// motion condition first when both hold), or which condition fails and by how much.
  std::string description;
  /// Distance between the perspective centres (metres), or angle between the directions of
  /// projection of the other models (radians, in [0, pi/2]: opposite directions are one centre).
  double centre_separation = 0.0;
  /// Without a plane: NaN. With one: the smaller over the two cameras of the distance from the
  /// centre to the plane (perspective, metres) or of the angle between the direction of
  /// projection and the plane (other models, radians).
  double plane_clearance = 0.0;
  /// m2 ~ H m1 (pixels), unit Frobenius norm: CommonCentreHomography when `motion`, else
  /// PlaneInducedHomography when `scene_plane`, else zero.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
};

/// Checks RR-3682's conditions (section 6) for two cameras of one model and an optional scene
/// plane (frame w).
/// @throws InputError if the cameras' models differ, a camera is invalid (see
///         ProjectionMatrix), the plane's normal is zero or not finite, or a tolerance is < 0.
HomographyConditions CheckHomographyConditions(
    const Camera& camera1, const Camera& camera2,
    const std::optional<Eigen::Hyperplane<double, 3>>& w_plane = std::nullopt,
    const HomographyConditionOptions& options = {});

/// The homography of two cameras with the same centre C (P1 C = P2 C = 0): H = P2 P1^+ with
/// P1^+ = P1^T (P1 P1^T)^-1, since P1^+ P1 = I - C C^T / |C|^2 and P2 C = 0 give H P1 = P2
/// (RR-3682 6.1: H_inf = A2 R A1^-1; 6.2.2: H_inf_para; 6.3.1: H_inf_ortho). Unit Frobenius norm.
/// Meaningless when the centres differ; CheckHomographyConditions says whether they do.
Eigen::Matrix3d CommonCentreHomography(const Matrix34d& P1, const Matrix34d& P2);

/// The homography induced by the plane `w_plane` (frame w): with Q the 4x3 matrix of a basis of
/// its homogeneous points, H = (P2 Q) (P1 Q)^-1 (RR-3682 6.1: A2 (R + t n^T / d) A1^-1; 6.2.1 and
/// 6.3.2: H_para, H_ortho). Unit Frobenius norm.
/// @throws InputError if the normal is zero or not finite, or P1 Q is singular (the plane
///         contains camera 1's centre).
Eigen::Matrix3d PlaneInducedHomography(const Matrix34d& P1, const Matrix34d& P2,
                                       const Eigen::Hyperplane<double, 3>& w_plane);

}  // namespace eyeloop::projection
