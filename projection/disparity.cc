#include "projection/disparity.h"

#include "projection/homography_conditions.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace eyeloop::projection {
namespace {

bool IsAffine(ProjectionModel model) {
  return model == ProjectionModel::kParaPerspective || model == ProjectionModel::kOrthographic;
}

}  // namespace

Eigen::Vector2d Disparity(const Camera& camera1, const Camera& camera2,
                          const Eigen::Vector3d& w_point) {
  return Project(camera2, w_point) - Project(camera1, w_point);
}

AffineDisparityFit FitAffineDisparity(const std::vector<Eigen::Vector2d>& points1,
                                      const std::vector<Eigen::Vector2d>& points2) {
  if (points1.size() != points2.size()) {
    throw InputError("affine disparity fit: " + std::to_string(points1.size()) +
                     " points in image 1 but " + std::to_string(points2.size()) + " in image 2");
  }
  if (points1.size() < 3) {
    throw InputError("affine disparity fit: " + std::to_string(points1.size()) +
                     " correspondences, at least 3 are needed");
  }
  for (size_t i = 0; i < points1.size(); ++i) {
    if (!points1[i].allFinite() || !points2[i].allFinite()) {
      throw InputError("affine disparity fit: correspondence " + std::to_string(i) +
                       " (0-based) is not finite");
    }
  }
  const Eigen::Index n = static_cast<Eigen::Index>(points1.size());
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points1) centroid += p;
  centroid /= static_cast<double>(n);
  double spread = 0.0;
  for (const Eigen::Vector2d& p : points1) spread = std::max(spread, (p - centroid).norm());
  const double scale = spread > 0.0 ? 1.0 / spread : 1.0;
  // (u1, v1, 1) = T^-1 (x, y, 1) with (x, y) = scale * ((u1, v1) - centroid).
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T(0, 0) = T(1, 1) = scale;
  T.block<2, 1>(0, 2) = -scale * centroid;

  Eigen::MatrixXd design(n, 3);
  Eigen::MatrixXd disparities(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const size_t k = static_cast<size_t>(i);
    design.row(i) = (T * points1[k].homogeneous()).transpose();
    disparities.row(i) = (points2[k] - points1[k]).transpose();
  }
  AffineDisparityFit fit;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(design, Eigen::ComputeThinU | Eigen::ComputeThinV);
  if (!(svd.singularValues()(2) > 1e-10 * svd.singularValues()(0))) {
    fit.message = "the points of image 1 are collinear or coincident: no affine map is determined";
    return fit;
  }
  const Eigen::Matrix<double, 3, 2> normalised_D_transposed = svd.solve(disparities);
  fit.D = normalised_D_transposed.transpose() * T;
  fit.determined = true;
  double sum_squares = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const size_t k = static_cast<size_t>(i);
    const double residual = (points2[k] - points1[k] - fit.D * points1[k].homogeneous()).norm();
    sum_squares += residual * residual;
    fit.max_residual = std::max(fit.max_residual, residual);
  }
  fit.rms_residual = std::sqrt(sum_squares / static_cast<double>(n));
  return fit;
}

AffineDisparityCoefficients AffineDisparityOfPlane(const Camera& camera1, const Camera& camera2,
                                                   const Eigen::Hyperplane<double, 3>& w_plane) {
  if (!IsAffine(camera1.model) || !IsAffine(camera2.model)) {
    throw InputError("affine disparity: the cameras are " + ModelName(camera1.model) + " and " +
                     ModelName(camera2.model) +
                     "; the closed form needs para-perspective or orthographic cameras");
  }
  Eigen::Matrix3d H =
      PlaneInducedHomography(ProjectionMatrix(camera1), ProjectionMatrix(camera2), w_plane);
  // Both matrices end in the row (0, 0, 0, 1), so H ends in (0, 0, h22) with h22 != 0.
  H /= H(2, 2);
  AffineDisparityCoefficients D = H.topRows<2>();
  D(0, 0) -= 1.0;
  D(1, 1) -= 1.0;
  return D;
}

}  // namespace eyeloop::projection
