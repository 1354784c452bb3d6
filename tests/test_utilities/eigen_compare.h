// Matrix and pose comparisons for tests that say which element differed and by how much.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <sstream>

namespace eyeloop::test {

constexpr double kEpsilon = 2.220446049250313e-16;

/// Element-wise |a - b| <= tolerance.
template <typename DerivedA, typename DerivedB>
::testing::AssertionResult MatricesNear(const Eigen::MatrixBase<DerivedA>& a,
                                        const Eigen::MatrixBase<DerivedB>& b, double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "size mismatch: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double difference = std::abs(a(i, j) - b(i, j));
      if (!(difference <= tolerance)) {
        return ::testing::AssertionFailure()
               << "element (" << i << ", " << j << "): " << a(i, j) << " vs " << b(i, j)
               << ", difference " << difference << " > tolerance " << tolerance << "\nfirst:\n"
               << a << "\nsecond:\n"
               << b;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

/// Rotation angle of inv(a) * b in radians.
inline double RotationErrorRad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

/// Poses equal within an angle (rad) and a distance (m).
inline ::testing::AssertionResult PosesNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                                            double angle_tolerance, double distance_tolerance) {
  const double angle = RotationErrorRad(a.linear(), b.linear());
  const double distance = (a.translation() - b.translation()).norm();
  if (angle <= angle_tolerance && distance <= distance_tolerance) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "poses differ by " << angle << " rad (tolerance " << angle_tolerance << ") and "
         << distance << " m (tolerance " << distance_tolerance << ")\nfirst:\n"
         << a.matrix() << "\nsecond:\n"
         << b.matrix();
}

}  // namespace eyeloop::test
