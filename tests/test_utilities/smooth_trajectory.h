// A smooth robot trajectory for the time-offset tests: the end-effector pose fMe(t) (base frame
// f, metres) rotating about three axes (up to 0.4 rad) and moving (up to 0.1 m), with periods of
// 2-3.3 s, so that every time offset shows in the stations.
#pragma once

#include "core/rotation.h"
#include "test_utilities/random_poses.h"

#include <Eigen/Geometry>

#include <cmath>

namespace eyeloop::test {

/// fMe at time t (seconds).
inline Eigen::Isometry3d SmoothTrajectoryfMe(double t) {
  const Eigen::Vector3d angles(0.3 * std::sin(2.0 * M_PI * t / 2.0),
                               0.3 * std::sin(2.0 * M_PI * t / 2.6 + 1.0),
                               0.4 * std::sin(2.0 * M_PI * t / 3.3 + 2.0));
  const Eigen::Vector3d position(0.5 + 0.1 * std::sin(2.0 * M_PI * t / 2.9),
                                 0.1 * std::cos(2.0 * M_PI * t / 2.3), 0.4);
  return Pose(Rot(M_PI, {1, 0, 0}) * RotationExp(angles), position);
}

}  // namespace eyeloop::test
