// Seeded random poses and simulated calibration stations for tests.
#pragma once

#include "calib/station.h"

#include <Eigen/Geometry>

#include <random>
#include <vector>

namespace eyeloop::test {

/// The pose (R, t).
inline Eigen::Isometry3d Pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = R;
  pose.translation() = t;
  return pose;
}

/// A rotation of `angle` rad about `axis` (normalised here).
inline Eigen::Matrix3d Rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

/// A rotation of `angle` rad about a uniformly random axis.
inline Eigen::Matrix3d RandomRotation(std::mt19937& rng, double angle) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d axis{normal(rng), normal(rng), normal(rng)};
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

/// A pose with a random rotation of up to `max_angle` rad and a translation of norm up to
/// `max_distance` m.
inline Eigen::Isometry3d RandomPose(std::mt19937& rng, double max_angle, double max_distance) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = RandomRotation(rng, max_angle * unit(rng));
  const Eigen::Vector3d direction{normal(rng), normal(rng), normal(rng)};
  pose.translation() = direction.normalized() * max_distance * unit(rng);
  return pose;
}

/// Exact eye-in-hand stations: fMe_i given, cMo_i = inv(eMc) * inv(fMe_i) * fMo.
inline std::vector<calib::Station> StationsFromRobotPoses(const std::vector<Eigen::Isometry3d>& fMe,
                                                          const Eigen::Isometry3d& eMc,
                                                          const Eigen::Isometry3d& fMo) {
  std::vector<calib::Station> stations;
  for (const Eigen::Isometry3d& pose : fMe) {
    calib::Station station;
    station.fMe = pose;
    station.cMo = eMc.inverse() * pose.inverse() * fMo;
    stations.push_back(station);
  }
  return stations;
}

}  // namespace eyeloop::test
