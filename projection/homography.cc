#include "projection/homography.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>

namespace eyeloop::projection {
namespace {

void ValidateCorrespondences(const std::vector<Eigen::Vector2d>& points1,
                             const std::vector<Eigen::Vector2d>& points2, const char* where) {
  if (points1.size() != points2.size()) {
    throw InputError(std::string(where) + ": " + std::to_string(points1.size()) +
                     " points in image 1 but " + std::to_string(points2.size()) + " in image 2");
  }
  for (size_t i = 0; i < points1.size(); ++i) {
    if (!points1[i].allFinite() || !points2[i].allFinite()) {
      throw InputError(std::string(where) + ": correspondence " + std::to_string(i) +
                       " (0-based) is not finite");
    }
  }
}

// The similarity taking the points to centroid 0 and mean distance sqrt(2) (the identity for
// coincident points, which the DLT then reports as undetermined).
Eigen::Matrix3d NormalisingTransform(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  double mean_distance = 0.0;
  for (const Eigen::Vector2d& p : points) mean_distance += (p - centroid).norm();
  mean_distance /= static_cast<double>(points.size());
  const double scale = mean_distance > 0.0 ? std::sqrt(2.0) / mean_distance : 1.0;
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T(0, 0) = T(1, 1) = scale;
  T.block<2, 1>(0, 2) = -scale * centroid;
  return T;
}

}  // namespace

std::vector<double> TransferErrors(const Eigen::Matrix3d& H,
                                   const std::vector<Eigen::Vector2d>& points1,
                                   const std::vector<Eigen::Vector2d>& points2) {
  ValidateCorrespondences(points1, points2, "homography transfer errors");
  std::vector<double> errors;
  errors.reserve(points1.size());
  for (size_t i = 0; i < points1.size(); ++i) {
    const Eigen::Vector3d mapped = H * points1[i].homogeneous();
    errors.push_back(std::abs(mapped.z()) > 0.0 ? (mapped.hnormalized() - points2[i]).norm()
                                                : std::numeric_limits<double>::infinity());
  }
  return errors;
}

HomographyFit FitHomography(const std::vector<Eigen::Vector2d>& points1,
                            const std::vector<Eigen::Vector2d>& points2) {
  ValidateCorrespondences(points1, points2, "homography fit");
  if (points1.size() < 4) {
    throw InputError("homography fit: " + std::to_string(points1.size()) +
                     " correspondences, at least 4 are needed");
  }
  const Eigen::Matrix3d T1 = NormalisingTransform(points1);
  const Eigen::Matrix3d T2 = NormalisingTransform(points2);
  const Eigen::Index n = static_cast<Eigen::Index>(points1.size());
  // Rows of m2 x (H m1) = 0 for h = (row 1, row 2, row 3 of H): two independent ones per point.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 9);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d m1 = T1 * points1[static_cast<size_t>(i)].homogeneous();
    const Eigen::Vector3d m2 = T2 * points2[static_cast<size_t>(i)].homogeneous();
    A.block<1, 3>(2 * i, 3) = -m2.z() * m1.transpose();
    A.block<1, 3>(2 * i, 6) = m2.y() * m1.transpose();
    A.block<1, 3>(2 * i + 1, 0) = m2.z() * m1.transpose();
    A.block<1, 3>(2 * i + 1, 6) = -m2.x() * m1.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  HomographyFit fit;
  // With 4 points A is 8 x 9 and sigma has 8 entries; the ninth singular value is 0.
  const double second_smallest = sigma.size() >= 9 ? sigma(7) : sigma(sigma.size() - 1);
  if (!(second_smallest > 1e-10 * sigma(0))) {
    fit.message =
        "the correspondences do not determine a homography (points of an image on a line, or "
        "coincident)";
    return fit;
  }
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d normalised_H;
  normalised_H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  fit.H = T2.inverse() * normalised_H * T1;
  fit.H /= fit.H.norm();
  fit.determined = true;
  const std::vector<double> errors = TransferErrors(fit.H, points1, points2);
  double sum_squares = 0.0;
  for (double error : errors) {
    sum_squares += error * error;
    fit.max_transfer_error = std::max(fit.max_transfer_error, error);
  }
  fit.rms_transfer_error = std::sqrt(sum_squares / static_cast<double>(errors.size()));
  return fit;
}

}  // namespace eyeloop::projection
