#include "autocalib/triangulation.h"

#include "core/input_error.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <cmath>
#include <limits>
#include <sstream>

namespace eyeloop::autocalib {
namespace {

constexpr double kRadiansToDegrees = 180.0 / 3.14159265358979323846;

void CheckPose(const Eigen::Isometry3d& cMw, size_t index) {
  if (!cMw.matrix().allFinite()) {
    throw InputError("triangulation: view " + std::to_string(index) +
                     ": pose cMw has non-finite entries");
  }
  const Eigen::Matrix3d R = cMw.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      R.determinant() < 0.0) {
    throw InputError("triangulation: view " + std::to_string(index) +
                     ": rotation of cMw is not a rotation matrix");
  }
}

// Sum of squared reprojection errors (normalized units); +inf when the point lies in the plane
// Z = 0 of a view, where the projection is undefined.
double SquaredError(const std::vector<Eigen::Isometry3d>& cMw,
                    const std::vector<Eigen::Vector2d>& observations, const Eigen::Vector3d& w_p) {
  double sum = 0.0;
  for (size_t i = 0; i < cMw.size(); ++i) {
    const Eigen::Vector3d c_p = cMw[i] * w_p;
    if (c_p.z() == 0.0) return std::numeric_limits<double>::infinity();
    sum += (c_p.head<2>() / c_p.z() - observations[i]).squaredNorm();
  }
  return sum;
}

std::string Format(double value) {
  std::ostringstream stream;
  stream.precision(3);
  stream << value;
  return stream.str();
}

}  // namespace

double MaxParallaxAngle(const std::vector<Eigen::Isometry3d>& cMw,
                        const std::vector<Eigen::Vector2d>& observations) {
  if (cMw.size() != observations.size()) {
    throw InputError("parallax: " + std::to_string(cMw.size()) + " poses but " +
                     std::to_string(observations.size()) + " observations");
  }
  std::vector<Eigen::Vector3d> rays(cMw.size());
  for (size_t i = 0; i < cMw.size(); ++i) {
    rays[i] = cMw[i].linear().transpose() * observations[i].homogeneous();
  }
  double largest = 0.0;
  for (size_t i = 0; i < rays.size(); ++i) {
    for (size_t j = i + 1; j < rays.size(); ++j) {
      // atan2 keeps small angles accurate, where acos of the dot product loses half the digits.
      largest = std::max(largest, std::atan2(rays[i].cross(rays[j]).norm(), rays[i].dot(rays[j])));
    }
  }
  return largest;
}

TriangulatedPoint TriangulatePoint(const std::vector<Eigen::Isometry3d>& cMw,
                                   const std::vector<Eigen::Vector2d>& observations,
                                   const TriangulationOptions& options) {
  const size_t n = cMw.size();
  if (n != observations.size()) {
    throw InputError("triangulation: " + std::to_string(n) + " poses but " +
                     std::to_string(observations.size()) + " observations");
  }
  if (n < 2) {
    throw InputError("triangulation needs at least 2 views, got " + std::to_string(n));
  }
  for (size_t i = 0; i < n; ++i) {
    CheckPose(cMw[i], i);
    if (!observations[i].allFinite()) {
      throw InputError("triangulation: view " + std::to_string(i) + ": observation is not finite");
    }
  }

  TriangulatedPoint result;
  result.max_parallax_rad = MaxParallaxAngle(cMw, observations);

  // The linear system is solved in a frame centred on the camera centres and scaled to unit
  // mean distance from them, so that its conditioning does not depend on where w lies or on
  // the unit of the reconstruction: w_p = centre + p' / scale.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Isometry3d& pose : cMw) {
    centre -= pose.linear().transpose() * pose.translation();
  }
  centre /= static_cast<double>(n);
  double spread = 0.0;
  for (const Eigen::Isometry3d& pose : cMw) {
    spread += (-pose.linear().transpose() * pose.translation() - centre).norm();
  }
  spread /= static_cast<double>(n);
  const double scale = spread > 0.0 ? 1.0 / spread : 1.0;

  // The normal matrix A^T A of the stacked DLT rows (each unit norm, so that every view weighs
  // the same), and its singular vector of the smallest singular value. A 4x4 fixed-size problem:
  // the precision the normal equations lose is won back by Gauss-Newton below.
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  for (size_t i = 0; i < n; ++i) {
    Eigen::Matrix<double, 3, 4> P;
    P.leftCols<3>() = cMw[i].linear();
    P.col(3) = scale * (cMw[i].linear() * centre + cMw[i].translation());
    for (int row = 0; row < 2; ++row) {
      Eigen::RowVector4d equation = observations[i](row) * P.row(2) - P.row(row);
      const double norm = equation.norm();
      if (norm > 0.0) equation /= norm;
      normal.noalias() += equation.transpose() * equation;
    }
  }
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(normal, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (!h.allFinite() || !(std::abs(h(3)) > 1e-12 * h.head<3>().norm())) {
    result.status = TriangulationStatus::kDegenerate;
    result.message = "the rays meet at infinity (parallel rays or no baseline)";
    return result;
  }
  Eigen::Vector3d w_p = centre + h.head<3>() / (h(3) * scale);

  double error = SquaredError(cMw, observations, w_p);
  for (int iteration = 0; iteration < options.max_iterations && std::isfinite(error); ++iteration) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d c_p = cMw[i] * w_p;
      const double inverse_depth = 1.0 / c_p.z();
      const Eigen::Vector2d projection = c_p.head<2>() * inverse_depth;
      Eigen::Matrix<double, 2, 3> d_projection;
      d_projection << inverse_depth, 0.0, -projection.x() * inverse_depth, 0.0, inverse_depth,
          -projection.y() * inverse_depth;
      const Eigen::Matrix<double, 2, 3> J = d_projection * cMw[i].linear();
      H.noalias() += J.transpose() * J;
      g.noalias() += J.transpose() * (projection - observations[i]);
    }
    const Eigen::LLT<Eigen::Matrix3d> llt(H);
    if (llt.info() != Eigen::Success) break;
    const Eigen::Vector3d step = -llt.solve(g);
    if (!step.allFinite()) break;
    const Eigen::Vector3d candidate = w_p + step;
    const double candidate_error = SquaredError(cMw, observations, candidate);
    if (!(candidate_error < error)) break;  // at the minimum to numerical precision
    w_p = candidate;
    error = candidate_error;
    ++result.iterations;
    if (step.norm() <= 1e-14 * ((w_p - centre).norm() + spread)) break;
  }

  result.w_p = w_p;
  result.rms_reprojection_error = std::sqrt(error / (2.0 * static_cast<double>(n)));
  result.in_front_of_all_cameras = true;
  int behind = -1;
  for (size_t i = 0; i < n; ++i) {
    if (!((cMw[i] * w_p).z() > 0.0)) {
      result.in_front_of_all_cameras = false;
      if (behind < 0) behind = static_cast<int>(i);
    }
  }

  if (!w_p.allFinite() || !std::isfinite(error)) {
    result.status = TriangulationStatus::kDegenerate;
    result.message = "the point lies in the focal plane of a view (undefined projection)";
  } else if (!result.in_front_of_all_cameras) {
    result.status = TriangulationStatus::kBehindCamera;
    result.message = "the point is behind view " + std::to_string(behind);
  } else if (result.max_parallax_rad < options.min_parallax_rad) {
    result.status = TriangulationStatus::kLowParallax;
    result.message = "largest parallax " + Format(result.max_parallax_rad * kRadiansToDegrees) +
                     " deg is below " + Format(options.min_parallax_rad * kRadiansToDegrees) +
                     " deg";
  } else if (result.rms_reprojection_error > options.max_rms_error) {
    result.status = TriangulationStatus::kLargeError;
    result.message = "RMS reprojection error " + Format(result.rms_reprojection_error) +
                     " is above " + Format(options.max_rms_error) + " (normalized units)";
  } else {
    result.status = TriangulationStatus::kOk;
  }
  return result;
}

}  // namespace eyeloop::autocalib
