// Interaction matrices of the servo's visual features: s_dot = L * c_twist, where c_twist = (v, w)
// is the camera's velocity twist expressed in the camera frame c (m/s, rad/s) and the target o is
// fixed. This is the matrix RR-3507 paper (Andreff, Espiau, Horaud, INRIA RR-3507, introduction)
// builds from the intrinsic parameters, and ViSP's vpBasicFeature::interaction() convention.
//
// Two kinds of features:
// - image-based (IBVS): the pixels (u1, v1, u2, v2, ...) of points whose 3-D position in c is
//   known (the servo gets the depths from the tag pose);
// - position-based (PBVS): s = (c_t_o, theta-u of cdRc), regulated to s* = (cd_t_o, 0).
//
// Camera frame c: x right, y down, z along the optical axis; points in front have Z > 0.
#pragma once

#include "servo/twist_transform.h"
#include "vision/camera_intrinsics.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <vector>

namespace eyeloop::servo {

/// The pinhole camera with skewed pixel axes (RR-3507's model, after Faugeras), in pixels.
///
/// A point c_p = (X, Y, Z) of the camera frame c (metres) has normalized coordinates
/// (x, y) = (X / Z, Y / Z) and pixel
///
///     u = u0 + alpha_u x - alpha_u cot(theta) y
///     v = v0 + (alpha_v / sin(theta)) y
///
/// theta is the angle between the u and v pixel axes: a pixel step along v moves the ray by
/// (cos(theta), sin(theta)) / alpha_v in the normalized plane. theta = pi/2 is ViSP's model
/// without distortion (px = alpha_u, py = alpha_v). There is no distortion term: the servo takes
/// undistorted pixels (vision::PixelToNormalized, then u0 + px x, v0 + py y).
struct PixelIntrinsics {
  double alpha_u = 0.0;     ///< focal length over pixel width, pixels (> 0)
  double alpha_v = 0.0;     ///< focal length over pixel height, pixels (> 0)
  double u0 = 0.0;          ///< principal point column, pixels
  double v0 = 0.0;          ///< principal point row, pixels
  double theta = M_PI / 2;  ///< angle between the u and v pixel axes, rad, in (0, pi)
};

/// The undistorted model of `intrinsics`: alpha_u = px, alpha_v = py, theta = pi/2. The distortion
/// coefficients are dropped on purpose: pixels reach the servo already undistorted.
/// @throws InputError when the intrinsics are not usable (px, py <= 0, not finite).
PixelIntrinsics FromCameraIntrinsics(const vision::CameraIntrinsics& intrinsics);

/// Checks alpha_u, alpha_v > 0, theta in (0, pi), all finite; returns `intrinsics`.
/// @throws InputError saying which value is wrong; `where` prefixes the message.
const PixelIntrinsics& ValidatePixelIntrinsics(const PixelIntrinsics& intrinsics,
                                               const std::string& where);

/// The pixel (u, v) of point c_p (metres, camera frame c).
/// @throws InputError when Z <= 0 or c_p is not finite, or the intrinsics are invalid.
Eigen::Vector2d ProjectPoint(const PixelIntrinsics& intrinsics, const Eigen::Vector3d& c_p);

/// The pixels of each point of `c_points` (metres, frame c), in order.
/// @throws InputError as ProjectPoint, naming the point's index.
std::vector<Eigen::Vector2d> ProjectPoints(const PixelIntrinsics& intrinsics,
                                           const std::vector<Eigen::Vector3d>& c_points);

/// d(u, v) / d(x, y), pixels per unit of normalized coordinate (constant: the model is affine):
///
///     [ alpha_u   -alpha_u cot(theta) ]
///     [ 0          alpha_v / sin(theta) ]
///
/// @throws InputError when the intrinsics are invalid.
Eigen::Matrix2d PixelFromNormalizedJacobian(const PixelIntrinsics& intrinsics);

/// The interaction matrix of the normalized image point (x, y) at depth Z (metres, > 0) of a
/// fixed point, for the camera twist (v, w) expressed in frame c: (x_dot, y_dot) = L * c_twist,
/// ViSP's vpFeaturePoint::interaction():
///
///     [ -1/Z   0     x/Z   x y      -(1 + x^2)   y ]
///     [  0    -1/Z   y/Z   1 + y^2  -x y        -x ]
///
/// Units: rows are 1/m in the linear columns and 1/rad (dimensionless) in the angular ones.
/// @throws InputError when Z <= 0 or a value is not finite.
Eigen::Matrix<double, 2, 6> NormalizedPointInteraction(double x, double y, double Z);

/// The 2n x 6 interaction matrix of the pixel features (u1, v1, u2, v2, ...) of the fixed points
/// c_points (metres, current camera frame c), for the camera twist in frame c (pixels per metre
/// and pixels per radian): block i is PixelFromNormalizedJacobian * NormalizedPointInteraction(
/// X_i / Z_i, Y_i / Z_i, Z_i). An empty list gives a 0 x 6 matrix.
/// @throws InputError naming the point when its Z <= 0 or it is not finite, or when the
///         intrinsics are invalid.
Eigen::MatrixXd PointsInteraction(const PixelIntrinsics& intrinsics,
                                  const std::vector<Eigen::Vector3d>& c_points);

/// The image-based error e = s - s* = (u1 - u1*, v1 - v1*, u2 - u2*, ...), pixels.
/// @throws InputError when the lists differ in size or hold non-finite pixels.
Eigen::VectorXd PointsError(const std::vector<Eigen::Vector2d>& current_pixels,
                            const std::vector<Eigen::Vector2d>& desired_pixels);

/// The position-based features of a camera c looking at target o, to be brought to the desired
/// camera pose cd, and their interaction matrix.
///
/// Features s = (c_t_o, theta-u of cdRc) (m, rad) and desired features s* = (cd_t_o, 0), so the
/// error is e = (c_t_o - cd_t_o, thetau(cdRc)), with cdRc = cdRo * cRo^T the rotation of the
/// current camera in the desired camera frame and thetau the rotation vector (axis times angle,
/// angle in [0, pi]). These are ViSP's vpFeatureTranslation(vpFeatureTranslation::cMo) with desired
/// feature built from cdMo, and vpFeatureThetaU(vpFeatureThetaU::cdRc) built from cdMc.
///
/// For a fixed target, e_dot = L * c_twist with (c twist in frame c)
///
///     L = [ -I3   [c_t_o]x ]        L_thetau = I3 + (theta / 2) [u]x
///         [  0    L_thetau ]                   + (1 - sinc(theta) / sinc^2(theta / 2)) [u]x^2
///
/// where theta u = thetau(cdRc). L is invertible for theta < 2 pi (always here), so the task
/// function law c_twist = -lambda L^-1 e gives e_dot = -lambda e exactly in continuous time: each
/// component of the error decays as exp(-lambda t), and the target's origin moves along a straight
/// line in the camera frame (from c_t_o to cd_t_o), which helps keep the target in view.
struct PoseFeatures {
  Vector6d error;        ///< e = (c_t_o - cd_t_o, thetau(cdRc)), m and rad
  Matrix6d interaction;  ///< L above
};

/// The error and interaction matrix above for the current pose cMo and the desired pose cdMo
/// (target o expressed in the current camera c and in the desired camera cd, metres).
PoseFeatures ComputePoseFeatures(const Eigen::Isometry3d& cMo, const Eigen::Isometry3d& cdMo);

/// e = (c_t_o - cd_t_o, thetau(cdRc)), m and rad; see PoseFeatures.
Vector6d PoseError(const Eigen::Isometry3d& cMo, const Eigen::Isometry3d& cdMo);

/// L = [[-I3, [c_t_o]x], [0, L_thetau(cdRc)]]; see PoseFeatures.
Matrix6d PoseInteraction(const Eigen::Isometry3d& cMo, const Eigen::Isometry3d& cdMo);

/// L_thetau: d(thetau(cdRc)) / dt = L_thetau * w for the camera's angular velocity w in frame c,
/// ViSP's vpFeatureThetaU(cdRc) interaction (its angular block). `thetau` is the rotation vector
/// of cdRc (rad); accurate to machine precision at and near zero rotation.
Eigen::Matrix3d ThetaUInteraction(const Eigen::Vector3d& thetau);

}  // namespace eyeloop::servo
