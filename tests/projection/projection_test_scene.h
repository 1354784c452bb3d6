// Seeded scenes, cameras and rotations for the tests of projection/.
#pragma once

#include "projection/camera_model.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace eyeloop::projection::test {

/// A camera of 800 x 780 px focal lengths with a small skew.
inline PinholeIntrinsics SkewedIntrinsics() { return {800.0, 780.0, 1.5, 320.0, 240.0}; }

/// The same without skew (RR-3682's closed forms assume gamma = 0).
inline PinholeIntrinsics ZeroSkewIntrinsics() { return {800.0, 780.0, 0.0, 320.0, 240.0}; }

/// The scene centroid in the world frame, which is camera 1's frame in most tests (metres).
inline Eigen::Vector3d SceneCentroid() { return {0.3, -0.2, 4.0}; }

inline Eigen::Isometry3d Pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = R;
  pose.translation() = t;
  return pose;
}

inline Eigen::Matrix3d Rotation(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

/// A unit vector uniform on the sphere.
inline Eigen::Vector3d RandomDirection(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Eigen::Vector3d{normal(rng), normal(rng), normal(rng)}.normalized();
}

/// A rigid motion: a rotation of `angle` rad about a random axis, then a translation of
/// `distance` m in a random direction (drawn in that order).
inline Eigen::Isometry3d RandomMotion(std::mt19937& rng, double angle, double distance) {
  const Eigen::Matrix3d R = Rotation(angle, RandomDirection(rng));
  return Pose(R, distance * RandomDirection(rng));
}

/// The Cayley (Rodrigues-Gibbs) rotation of vector r, in which RR-3682's closed forms of
/// sections 4.4 and 5.2 are written: (4 + |r|^2) R = (4 - |r|^2) I + 2 r r^T + 4 [r]x.
inline Eigen::Matrix3d CayleyRotation(const Eigen::Vector3d& r) {
  Eigen::Matrix3d skew;
  skew << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  const double n2 = r.squaredNorm();
  return ((4.0 - n2) * Eigen::Matrix3d::Identity() + 2.0 * r * r.transpose() + 4.0 * skew) /
         (4.0 + n2);
}

/// `count` points uniform in the box centre +- half_extent (metres).
inline std::vector<Eigen::Vector3d> RandomPoints(std::mt19937& rng, const Eigen::Vector3d& centre,
                                                 double half_extent, int count) {
  std::uniform_real_distribution<double> offset(-half_extent, half_extent);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    points.push_back(centre + Eigen::Vector3d{offset(rng), offset(rng), offset(rng)});
  }
  return points;
}

/// `count` points of the plane Z = a X + b Y + c with X, Y uniform in centre.xy +- half_extent.
inline std::vector<Eigen::Vector3d> RandomPlanePoints(std::mt19937& rng, double a, double b,
                                                      double c, const Eigen::Vector3d& centre,
                                                      double half_extent, int count) {
  std::uniform_real_distribution<double> offset(-half_extent, half_extent);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double X = centre.x() + offset(rng);
    const double Y = centre.y() + offset(rng);
    points.emplace_back(X, Y, a * X + b * Y + c);
  }
  return points;
}

/// The plane Z = a X + b Y + c as Eigen's n . X + offset = 0.
inline Eigen::Hyperplane<double, 3> PlaneZ(double a, double b, double c) {
  return Eigen::Hyperplane<double, 3>(Eigen::Vector3d(a, b, -1.0), c);
}

inline std::vector<Eigen::Vector2d> ProjectAll(const Camera& camera,
                                               const std::vector<Eigen::Vector3d>& w_points) {
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& w_point : w_points) pixels.push_back(Project(camera, w_point));
  return pixels;
}

/// The 3x3 intrinsic matrix of eq. 1.
inline Eigen::Matrix3d PinholeMatrix(const PinholeIntrinsics& k) {
  Eigen::Matrix3d K;
  K << k.alpha_u, k.gamma, k.u0, 0.0, k.alpha_v, k.v0, 0.0, 0.0, 1.0;
  return K;
}

/// Two matrices equal up to a non-zero scale (either sign): |a/|a| -+ b/|b|| <= tolerance.
inline double ProjectiveDistance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::MatrixXd na = a / a.norm();
  const Eigen::MatrixXd nb = b / b.norm();
  return std::min((na - nb).norm(), (na + nb).norm());
}

/// A figure for RecordProperty, in %g style (std::to_string prints 1e-12 as 0.000000).
inline std::string Figure(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

}  // namespace eyeloop::projection::test
