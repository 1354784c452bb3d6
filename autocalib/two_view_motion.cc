#include "autocalib/two_view_motion.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>
#include <type_traits>
#include <utility>

namespace eyeloop::autocalib {
namespace {

using Points = std::vector<Eigen::Vector2d>;
using Indices = std::vector<int>;

// The fewest inliers a refinement is run on: more than any of the models' parameters (8).
constexpr int kMinimumRefinementInliers = 9;
// Rounds of (refine on the inliers, re-select the inliers) at most.
constexpr int kMaxRefinementRounds = 6;

Eigen::Vector3d Homogeneous(const Eigen::Vector2d& x) { return Eigen::Vector3d(x.x(), x.y(), 1.0); }

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d skew;
  skew << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return skew;
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& rotation_vector) {
  const double angle = rotation_vector.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rotation_vector / angle).toRotationMatrix();
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& matrix) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(matrix, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) correction(2, 2) = -1.0;
  return svd.matrixU() * correction * svd.matrixV().transpose();
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2 == 1) return *middle;
  return 0.5 * (*std::max_element(values.begin(), middle) + *middle);
}

// ---------------------------------------------------------------------------------------------
// Sampson distances: the first-order distance of (x1, x2), in the 4-D joint space of the two
// images, to the set of exact correspondences of a model. Its square is ~ sigma^2 chi^2(4 - d)
// for image noise sigma per coordinate, d being the model's dimension (3 for E, 2 for H), which
// is what GRIC assumes.

// Signed Sampson distance to x2^T E x1 = 0 (one equation).
double EssentialSampson(const Eigen::Matrix3d& E, const Eigen::Vector2d& x1,
                        const Eigen::Vector2d& x2) {
  const Eigen::Vector3d h1 = Homogeneous(x1);
  const Eigen::Vector3d h2 = Homogeneous(x2);
  const Eigen::Vector3d E_h1 = E * h1;
  const Eigen::Vector3d Et_h2 = E.transpose() * h2;
  const double algebraic = h2.dot(E_h1);
  const double gradient_squared = E_h1.head<2>().squaredNorm() + Et_h2.head<2>().squaredNorm();
  return algebraic / std::sqrt(std::max(gradient_squared, 1e-300));
}

// Whitened Sampson residual of x2 ~ H x1 (two equations, the first two rows of h2 x H h1):
// r = L^-1 e with J J^T = L L^T, so |r|^2 is the squared Sampson distance. Scale-invariant in H.
Eigen::Vector2d HomographySampson(const Eigen::Matrix3d& H, const Eigen::Vector2d& x1,
                                  const Eigen::Vector2d& x2) {
  const Eigen::Vector3d y = H * Homogeneous(x1);
  const double u2 = x2.x();
  const double v2 = x2.y();
  const Eigen::Vector2d algebraic(v2 * y.z() - y.y(), y.x() - u2 * y.z());
  // Derivatives of the two equations with respect to (u1, v1, u2, v2).
  Eigen::Matrix<double, 2, 4> jacobian;
  jacobian << v2 * H(2, 0) - H(1, 0), v2 * H(2, 1) - H(1, 1), 0.0, y.z(),  //
      H(0, 0) - u2 * H(2, 0), H(0, 1) - u2 * H(2, 1), -y.z(), 0.0;
  const Eigen::Matrix2d covariance = jacobian * jacobian.transpose();
  const Eigen::LLT<Eigen::Matrix2d> cholesky(covariance);
  if (cholesky.info() != Eigen::Success || !(covariance.determinant() > 1e-300)) {
    return Eigen::Vector2d::Constant(1e3);  // the model is degenerate at this point
  }
  return cholesky.matrixL().solve(algebraic);
}

// ---------------------------------------------------------------------------------------------
// The three models as states for the refinement, each with its residuals and a retraction
// (a small step, in the model's tangent space, that keeps it on its manifold).

struct EssentialState {
  Eigen::Matrix3d c2Rc1 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d c2tc1 = Eigen::Vector3d::UnitX();  // unit norm
  Eigen::Matrix3d Essential() const { return Skew(c2tc1) * c2Rc1; }
};

// Two unit vectors completing `direction` (unit) to an orthonormal basis.
Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& direction) {
  Eigen::Index smallest;
  direction.cwiseAbs().minCoeff(&smallest);
  const Eigen::Vector3d first = direction.cross(Eigen::Vector3d::Unit(smallest)).normalized();
  Eigen::Matrix<double, 3, 2> basis;
  basis << first, direction.cross(first);
  return basis;
}

EssentialState Retract(const EssentialState& state, const Eigen::VectorXd& step) {
  EssentialState moved;
  moved.c2Rc1 = state.c2Rc1 * ExpSO3(step.head<3>());
  moved.c2tc1 = (state.c2tc1 + TangentBasis(state.c2tc1) * step.tail<2>()).normalized();
  return moved;
}

struct HomographyState {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();  // unit Frobenius norm; x2 ~ H x1
};

HomographyState Retract(const HomographyState& state, const Eigen::VectorXd& step) {
  // The 8 directions orthogonal to vec(H): H's scale is no parameter.
  const Eigen::Map<const Eigen::Matrix<double, 9, 1>> h(state.H.data());
  const Eigen::HouseholderQR<Eigen::Matrix<double, 9, 1>> qr(h);
  const Eigen::Matrix<double, 9, 9> q = qr.householderQ();
  Eigen::Matrix<double, 9, 1> moved = h + q.rightCols<8>() * step;
  moved.normalize();
  HomographyState result;
  result.H = Eigen::Map<const Eigen::Matrix3d>(moved.data());
  return result;
}

struct RotationState {
  Eigen::Matrix3d c2Rc1 = Eigen::Matrix3d::Identity();
};

RotationState Retract(const RotationState& state, const Eigen::VectorXd& step) {
  return RotationState{state.c2Rc1 * ExpSO3(step.head<3>())};
}

constexpr int Dimension(const EssentialState*) { return 5; }
constexpr int Dimension(const HomographyState*) { return 8; }
constexpr int Dimension(const RotationState*) { return 3; }

// Residuals of the correspondences `indices`, normalized units; and the squared Sampson
// distances of all correspondences.
class Correspondences {
 public:
  Correspondences(const Points& x1, const Points& x2) : x1_(x1), x2_(x2) {}
  int size() const { return static_cast<int>(x1_.size()); }
  const Points& x1() const { return x1_; }
  const Points& x2() const { return x2_; }

  Eigen::VectorXd Residuals(const EssentialState& state, const Indices& indices) const {
    const Eigen::Matrix3d E = state.Essential();
    Eigen::VectorXd residuals(indices.size());
    for (size_t k = 0; k < indices.size(); ++k) {
      residuals(k) = EssentialSampson(E, x1_[indices[k]], x2_[indices[k]]);
    }
    return residuals;
  }
  Eigen::VectorXd Residuals(const HomographyState& state, const Indices& indices) const {
    return HomographyResiduals(state.H, indices);
  }
  Eigen::VectorXd Residuals(const RotationState& state, const Indices& indices) const {
    return HomographyResiduals(state.c2Rc1, indices);
  }

  template <typename State>
  std::vector<double> SquaredErrors(const State& state) const {
    Indices all(x1_.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    const Eigen::VectorXd residuals = Residuals(state, all);
    const int per_point = residuals.size() / std::max<Eigen::Index>(1, size());
    std::vector<double> squared(x1_.size());
    for (size_t i = 0; i < squared.size(); ++i) {
      squared[i] =
          residuals.segment(static_cast<Eigen::Index>(i) * per_point, per_point).squaredNorm();
    }
    return squared;
  }

 private:
  Eigen::VectorXd HomographyResiduals(const Eigen::Matrix3d& H, const Indices& indices) const {
    Eigen::VectorXd residuals(2 * indices.size());
    for (size_t k = 0; k < indices.size(); ++k) {
      residuals.segment<2>(2 * static_cast<Eigen::Index>(k)) =
          HomographySampson(H, x1_[indices[k]], x2_[indices[k]]);
    }
    return residuals;
  }

  const Points& x1_;
  const Points& x2_;
};

// Levenberg-Marquardt on sum of squared residuals over a fixed set of correspondences, with a
// central-difference Jacobian in the state's tangent space. The Jacobian only steers the steps:
// the fixed point, where the residuals' gradient vanishes, does not depend on its accuracy.
template <typename State>
State Minimize(const Correspondences& data, const Indices& indices, State state) {
  constexpr int kDimension = Dimension(static_cast<const State*>(nullptr));
  constexpr double kStep = 1e-6;
  constexpr int kMaxIterations = 100;
  Eigen::VectorXd residuals = data.Residuals(state, indices);
  double cost = residuals.squaredNorm();
  double damping = 1e-4;
  for (int iteration = 0; iteration < kMaxIterations && cost > 0.0; ++iteration) {
    Eigen::MatrixXd jacobian(residuals.size(), kDimension);
    for (int j = 0; j < kDimension; ++j) {
      Eigen::VectorXd delta = Eigen::VectorXd::Zero(kDimension);
      delta(j) = kStep;
      const Eigen::VectorXd plus = data.Residuals(Retract(state, delta), indices);
      delta(j) = -kStep;
      const Eigen::VectorXd minus = data.Residuals(Retract(state, delta), indices);
      jacobian.col(j) = (plus - minus) / (2.0 * kStep);
    }
    const Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
    const Eigen::VectorXd gradient = jacobian.transpose() * residuals;
    const double scale = std::max(normal.diagonal().mean(), 1e-300);
    bool improved = false;
    Eigen::VectorXd step;
    for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
      const Eigen::MatrixXd damped =
          normal + damping * scale * Eigen::MatrixXd::Identity(kDimension, kDimension);
      step = -damped.ldlt().solve(gradient);
      const State candidate = Retract(state, step);
      const Eigen::VectorXd candidate_residuals = data.Residuals(candidate, indices);
      const double candidate_cost = candidate_residuals.squaredNorm();
      if (std::isfinite(candidate_cost) && candidate_cost <= cost) {
        improved = true;
        const double decrease = cost - candidate_cost;
        state = candidate;
        residuals = candidate_residuals;
        cost = candidate_cost;
        damping = std::max(damping * 0.1, 1e-12);
        if (decrease <= 1e-14 * cost || step.norm() < 1e-13) return state;
      } else {
        damping *= 10.0;
      }
    }
    if (!improved) break;
  }
  return state;
}

Indices BelowThreshold(const std::vector<double>& squared_errors, double threshold) {
  Indices inliers;
  for (size_t i = 0; i < squared_errors.size(); ++i) {
    if (squared_errors[i] <= threshold * threshold) inliers.push_back(static_cast<int>(i));
  }
  return inliers;
}

// Depths of the point seen at x1 and x2 in cameras 1 and 2 (in units of |c2tc1|), from
// lambda1 c2Rc1 h1 + c2tc1 = lambda2 h2 in least squares.
Eigen::Vector2d TriangulatedDepths(const EssentialState& state, const Eigen::Vector2d& x1,
                                   const Eigen::Vector2d& x2) {
  Eigen::Matrix<double, 3, 2> system;
  system << state.c2Rc1 * Homogeneous(x1), -Homogeneous(x2);
  return system.colPivHouseholderQr().solve(-state.c2tc1);
}

Indices InFront(const Correspondences& data, const EssentialState& state, const Indices& indices) {
  Indices in_front;
  for (int i : indices) {
    const Eigen::Vector2d depths = TriangulatedDepths(state, data.x1()[i], data.x2()[i]);
    if (depths.x() > 0.0 && depths.y() > 0.0) in_front.push_back(i);
  }
  return in_front;
}

// The E inliers: below the threshold and in front of both cameras. Flips the translation when
// more points are in front with -t (E and -E have the same residuals).
Indices EssentialInliers(const Correspondences& data, EssentialState& state, double threshold) {
  const Indices close = BelowThreshold(data.SquaredErrors(state), threshold);
  Indices in_front = InFront(data, state, close);
  EssentialState flipped = state;
  flipped.c2tc1 = -state.c2tc1;
  Indices in_front_flipped = InFront(data, flipped, close);
  if (in_front_flipped.size() > in_front.size()) {
    state = flipped;
    return in_front_flipped;
  }
  return in_front;
}

template <typename State>
Indices ModelInliers(const Correspondences& data, State& state, double threshold) {
  if constexpr (std::is_same_v<State, EssentialState>) {
    return EssentialInliers(data, state, threshold);
  } else {
    return BelowThreshold(data.SquaredErrors(state), threshold);
  }
}

// Alternates refinement on the inliers with their re-selection until the set is stable.
template <typename State>
State RefineModel(const Correspondences& data, State state, Indices inliers, double threshold,
                  bool refine, Indices& final_inliers) {
  if (refine) {
    for (int round = 0; round < kMaxRefinementRounds; ++round) {
      if (static_cast<int>(inliers.size()) < kMinimumRefinementInliers) break;
      state = Minimize(data, inliers, state);
      Indices reselected = ModelInliers(data, state, threshold);
      if (reselected == inliers) break;
      inliers = std::move(reselected);
    }
  }
  final_inliers = ModelInliers(data, state, threshold);
  return state;
}

// Torr's GRIC with r = 4 (two image points), lambda1 = ln 4, lambda2 = ln(4 n), lambda3 = 2,
// over the correspondences `compared`.
double Gric(const std::vector<double>& squared_errors, const Indices& compared, double sigma,
            int dimension, int parameters) {
  const double n = static_cast<double>(compared.size());
  const double cap = 2.0 * (4.0 - dimension);
  double sum = 0.0;
  for (int i : compared) sum += std::min(squared_errors[i] / (sigma * sigma), cap);
  return sum + std::log(4.0) * dimension * n + std::log(4.0 * n) * parameters;
}

double RmsPixels(const std::vector<double>& squared_errors, const Indices& inliers,
                 double focal_px) {
  if (inliers.empty()) return 0.0;
  double sum = 0.0;
  for (int i : inliers) sum += squared_errors[i];
  return focal_px * std::sqrt(sum / static_cast<double>(inliers.size()));
}

// Median over `indices` of |x2 - proj(c2Rc1 h1)|, pixels.
double MedianParallaxPixels(const Correspondences& data, const Eigen::Matrix3d& c2Rc1,
                            const Indices& indices, double focal_px) {
  std::vector<double> parallax;
  for (int i : indices) {
    const Eigen::Vector3d rotated = c2Rc1 * Homogeneous(data.x1()[i]);
    parallax.push_back(focal_px * (data.x2()[i] - rotated.hnormalized()).norm());
  }
  return Median(std::move(parallax));
}

std::vector<cv::Point2d> ToCv(const Points& points) {
  std::vector<cv::Point2d> converted;
  converted.reserve(points.size());
  for (const Eigen::Vector2d& point : points) converted.emplace_back(point.x(), point.y());
  return converted;
}

Indices MaskToIndices(const cv::Mat& mask) {
  Indices indices;
  for (int i = 0; i < static_cast<int>(mask.total()); ++i) {
    if (mask.at<unsigned char>(i) != 0) indices.push_back(i);
  }
  return indices;
}

Eigen::Matrix3d ToEigen(const cv::Mat& matrix) {
  Eigen::Matrix3d converted;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) converted(r, c) = matrix.at<double>(r, c);
  }
  return converted;
}

cv::Mat ToCv(const Eigen::Matrix3d& matrix) {
  cv::Mat converted(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) converted.at<double>(r, c) = matrix(r, c);
  }
  return converted;
}

cv::UsacParams UsacSettings(const TwoViewOptions& options, double threshold) {
  cv::UsacParams params;
  params.confidence = options.ransac_confidence;
  params.isParallel = false;
  params.loMethod = cv::LOCAL_OPTIM_INNER_LO;
  params.maxIterations = options.ransac_iterations;
  params.randomGeneratorState = static_cast<int>(options.seed & 0x7fffffffu);
  params.sampler = cv::SAMPLING_UNIFORM;
  params.score = cv::SCORE_METHOD_MSAC;
  params.threshold = threshold;
  return params;
}

struct RobustEssential {
  EssentialState state;
  Indices inliers;
};

// OpenCV's robust essential matrix and its cheirality-checked decomposition. The USAC threshold
// is twice ours: the refinement re-selects the inliers with our own Sampson distance.
std::optional<RobustEssential> FindEssential(const std::vector<cv::Point2d>& p1,
                                             const std::vector<cv::Point2d>& p2,
                                             const TwoViewOptions& options, double threshold,
                                             std::string& failure) {
  try {
    const cv::Mat identity = cv::Mat::eye(3, 3, CV_64F);
    cv::Mat mask;
    const cv::Mat E = cv::findEssentialMat(p1, p2, identity, identity, cv::noArray(), cv::noArray(),
                                           mask, UsacSettings(options, 2.0 * threshold));
    if (E.rows < 3 || E.cols != 3 || mask.empty()) {
      failure = "essential matrix: RANSAC found no model";
      return std::nullopt;
    }
    cv::Mat c2Rc1;
    cv::Mat c2tc1;
    const cv::Mat first = E.rowRange(0, 3).clone();
    // recoverPose drops points farther than distanceThresh (its default, 50, is in units of the
    // unit translation), which would drop every point of a scene 50 baselines away.
    const double kNoDistanceLimit = 1e12;
    const int ransac_inliers = cv::countNonZero(mask);
    const int in_front =
        cv::recoverPose(first, p1, p2, identity, c2Rc1, c2tc1, kNoDistanceLimit, mask);
    if (in_front < 5) {
      failure = "essential matrix: of its " + std::to_string(ransac_inliers) +
                " RANSAC inliers only " + std::to_string(in_front) +
                " are in front of both cameras";
      return std::nullopt;
    }
    RobustEssential result;
    result.state.c2Rc1 = ToEigen(c2Rc1);
    result.state.c2tc1 =
        Eigen::Vector3d(c2tc1.at<double>(0), c2tc1.at<double>(1), c2tc1.at<double>(2)).normalized();
    result.inliers = MaskToIndices(mask);
    return result;
  } catch (const cv::Exception& error) {
    failure = std::string("essential matrix: OpenCV failed: ") + error.what();
    return std::nullopt;
  }
}

struct RobustHomography {
  HomographyState state;
  Indices inliers;
};

std::optional<RobustHomography> FindHomography(const std::vector<cv::Point2d>& p1,
                                               const std::vector<cv::Point2d>& p2,
                                               const TwoViewOptions& options, double threshold,
                                               std::string& failure) {
  try {
    cv::Mat mask;
    const cv::Mat H = cv::findHomography(p1, p2, mask, UsacSettings(options, 2.0 * threshold));
    if (H.rows != 3 || H.cols != 3 || mask.empty()) {
      failure = "homography: RANSAC found no model";
      return std::nullopt;
    }
    RobustHomography result;
    result.state.H = ToEigen(H);
    if (!result.state.H.allFinite() || result.state.H.norm() == 0.0) {
      failure = "homography: RANSAC returned a degenerate matrix";
      return std::nullopt;
    }
    result.state.H.normalize();
    result.inliers = MaskToIndices(mask);
    return result;
  } catch (const cv::Exception& error) {
    failure = std::string("homography: OpenCV failed: ") + error.what();
    return std::nullopt;
  }
}

// A decomposition of H = c2Rc1 + c2tc1 n^T / d, with d = 1 (the translation is t / d).
struct Decomposition {
  Eigen::Matrix3d c2Rc1;
  Eigen::Vector3d c2tc1_over_d;
  Eigen::Vector3d normal_c1;
};

// The inliers that lie in front of both cameras on the plane of `solution`.
Indices InFrontOfPlane(const Correspondences& data, const Decomposition& solution,
                       const Indices& indices) {
  Indices in_front;
  for (int i : indices) {
    const Eigen::Vector3d h1 = Homogeneous(data.x1()[i]);
    const double inverse_depth = solution.normal_c1.dot(h1);  // 1 / Z1 for d = 1
    if (!(inverse_depth > 0.0)) continue;
    const Eigen::Vector3d c2_point = solution.c2Rc1 * (h1 / inverse_depth) + solution.c2tc1_over_d;
    if (c2_point.z() > 0.0) in_front.push_back(i);
  }
  return in_front;
}

// min(n_c1 . z, n_c2 . z): how squarely the plane faces the less favoured of the two cameras.
double FacingScore(const Decomposition& solution) {
  return std::min(solution.normal_c1.z(), (solution.c2Rc1 * solution.normal_c1).z());
}

PlaneSolution ToPlaneSolution(const Decomposition& solution) {
  PlaneSolution plane;
  const double translation_over_d = solution.c2tc1_over_d.norm();
  const Eigen::Vector3d c2tc1 = solution.c2tc1_over_d / translation_over_d;
  plane.c1Mc2.linear() = solution.c2Rc1.transpose();
  plane.c1Mc2.translation() = -solution.c2Rc1.transpose() * c2tc1;
  plane.plane_normal_c1 = solution.normal_c1.normalized();
  plane.plane_distance = 1.0 / translation_over_d;
  return plane;
}

void Validate(const Points& x1, const Points& x2, const TwoViewOptions& options) {
  if (x1.size() != x2.size()) {
    throw InputError("two-view motion: " + std::to_string(x1.size()) + " points in image 1 but " +
                     std::to_string(x2.size()) + " in image 2; they must correspond one to one");
  }
  for (size_t i = 0; i < x1.size(); ++i) {
    if (!x1[i].allFinite() || !x2[i].allFinite()) {
      throw InputError("two-view motion: correspondence " + std::to_string(i) +
                       " (0-based) has a coordinate that is not finite");
    }
  }
  std::ostringstream problem;
  if (!(options.inlier_threshold_px > 0.0)) {
    problem << "inlier_threshold_px must be > 0, got " << options.inlier_threshold_px << "; ";
  }
  if (!(options.noise_sigma_px > 0.0)) {
    problem << "noise_sigma_px must be > 0, got " << options.noise_sigma_px << "; ";
  }
  if (!(options.focal_px > 0.0) || !std::isfinite(options.focal_px)) {
    problem << "focal_px must be > 0 and finite, got " << options.focal_px << "; ";
  }
  if (!(options.ransac_confidence > 0.0 && options.ransac_confidence < 1.0)) {
    problem << "ransac_confidence must be in (0, 1), got " << options.ransac_confidence << "; ";
  }
  if (options.ransac_iterations < 1) {
    problem << "ransac_iterations must be >= 1, got " << options.ransac_iterations << "; ";
  }
  if (options.min_inliers < 8) {
    problem << "min_inliers must be >= 8, got " << options.min_inliers << "; ";
  }
  if (!(options.min_parallax_px >= 0.0)) {
    problem << "min_parallax_px must be >= 0, got " << options.min_parallax_px << "; ";
  }
  if (!problem.str().empty()) {
    std::string message = problem.str();
    message.resize(message.size() - 2);
    throw InputError("two-view motion: " + message);
  }
}

std::string FormatGric(double gric) {
  if (!std::isfinite(gric)) return "none";
  std::ostringstream text;
  text << std::fixed << std::setprecision(1) << gric;
  return text.str();
}

}  // namespace

const char* TwoViewModelName(TwoViewModel model) {
  switch (model) {
    case TwoViewModel::kEssential:
      return "essential";
    case TwoViewModel::kHomographyRotation:
      return "homography-rotation";
    case TwoViewModel::kHomographyPlane:
      return "homography-plane";
    case TwoViewModel::kUnusable:
      break;
  }
  return "unusable";
}

TwoViewMotion EstimateTwoViewMotion(const std::vector<Eigen::Vector2d>& x1,
                                    const std::vector<Eigen::Vector2d>& x2,
                                    const TwoViewOptions& options) {
  Validate(x1, x2, options);
  TwoViewMotion result;
  const int n = static_cast<int>(x1.size());
  if (n < options.min_inliers) {
    result.reason = "only " + std::to_string(n) + " correspondences, fewer than min_inliers = " +
                    std::to_string(options.min_inliers);
    return result;
  }

  const double threshold = options.inlier_threshold_px / options.focal_px;  // normalized
  const double sigma = options.noise_sigma_px / options.focal_px;
  const Correspondences data(x1, x2);
  const std::vector<cv::Point2d> p1 = ToCv(x1);
  const std::vector<cv::Point2d> p2 = ToCv(x2);

  std::string essential_failure;
  std::string homography_failure;
  const std::optional<RobustEssential> robust_essential =
      FindEssential(p1, p2, options, threshold, essential_failure);
  const std::optional<RobustHomography> robust_homography =
      FindHomography(p1, p2, options, threshold, homography_failure);
  if (!robust_essential && !robust_homography) {
    result.reason = "no model: " + essential_failure + "; " + homography_failure;
    return result;
  }

  // Essential matrix.
  EssentialState essential;
  Indices essential_inliers;
  std::vector<double> essential_errors;
  if (robust_essential) {
    essential = RefineModel(data, robust_essential->state, robust_essential->inliers, threshold,
                            options.refine, essential_inliers);
    essential_errors = data.SquaredErrors(essential);
  }

  // Homography.
  HomographyState homography;
  Indices homography_inliers;
  std::vector<double> homography_errors;
  if (robust_homography) {
    homography = RefineModel(data, robust_homography->state, robust_homography->inliers, threshold,
                             options.refine, homography_inliers);
    homography_errors = data.SquaredErrors(homography);
  }

  // Pure rotation: from the homography scaled to det 1 (H = c2Rc1 when t = 0), else from E.
  RotationState rotation;
  if (robust_homography) {
    const double determinant = robust_homography->state.H.determinant();
    rotation.c2Rc1 = determinant != 0.0
                         ? NearestRotation(robust_homography->state.H / std::cbrt(determinant))
                     : robust_essential ? essential.c2Rc1
                                        : Eigen::Matrix3d::Identity();
  } else {
    rotation.c2Rc1 = essential.c2Rc1;
  }
  Indices rotation_inliers = BelowThreshold(data.SquaredErrors(rotation), threshold);
  if (static_cast<int>(rotation_inliers.size()) < kMinimumRefinementInliers) {
    rotation_inliers = robust_homography ? robust_homography->inliers : robust_essential->inliers;
  }
  rotation =
      RefineModel(data, rotation, rotation_inliers, threshold, options.refine, rotation_inliers);
  const std::vector<double> rotation_errors = data.SquaredErrors(rotation);

  // GRIC over the correspondences that some model explains. Torr caps an outlier's cost at
  // 2 (4 - d), which with the ln(4) d term charges an outlier 6.2 under E and 6.8 under H, so
  // 20 % gross outliers, which tell nothing about the model, are enough to hand a plane to E.
  std::vector<bool> explained(x1.size(), false);
  for (const Indices* inliers : {&essential_inliers, &homography_inliers, &rotation_inliers}) {
    for (int i : *inliers) explained[i] = true;
  }
  Indices compared;
  for (int i = 0; i < n; ++i) {
    if (explained[i]) compared.push_back(i);
  }
  if (!essential_errors.empty() && !compared.empty()) {
    result.gric_essential = Gric(essential_errors, compared, sigma, 3, 5);
  }
  if (!homography_errors.empty() && !compared.empty()) {
    result.gric_homography = Gric(homography_errors, compared, sigma, 2, 8);
  }
  if (!compared.empty()) result.gric_rotation = Gric(rotation_errors, compared, sigma, 2, 3);

  // GRIC: the lowest wins; on a tie the model with fewer parameters.
  TwoViewModel model = TwoViewModel::kHomographyRotation;
  double best_gric = result.gric_rotation;
  if (result.gric_homography < best_gric) {
    model = TwoViewModel::kHomographyPlane;
    best_gric = result.gric_homography;
  }
  if (result.gric_essential < best_gric) {
    model = TwoViewModel::kEssential;
    best_gric = result.gric_essential;
  }

  std::ostringstream reason;
  reason << std::fixed << std::setprecision(2);
  reason << "GRIC essential " << FormatGric(result.gric_essential) << " ("
         << essential_inliers.size() << " inliers), homography "
         << FormatGric(result.gric_homography) << " (" << homography_inliers.size()
         << " inliers), rotation " << FormatGric(result.gric_rotation) << " ("
         << rotation_inliers.size() << " inliers) over the " << compared.size() << " of " << n
         << " correspondences that some model explains";
  if (!essential_failure.empty()) reason << "; " << essential_failure;
  if (!homography_failure.empty()) reason << "; " << homography_failure;

  const Indices& selected_inliers = model == TwoViewModel::kEssential         ? essential_inliers
                                    : model == TwoViewModel::kHomographyPlane ? homography_inliers
                                                                              : rotation_inliers;
  // The rotation that explains the selected model's inliers best in least squares: what is
  // left of their image motion is what no rotation explains.
  RotationState compensation = rotation;
  if (options.refine && static_cast<int>(selected_inliers.size()) >= kMinimumRefinementInliers) {
    compensation = Minimize(data, selected_inliers, rotation);
  }
  result.median_parallax_px =
      MedianParallaxPixels(data, compensation.c2Rc1, selected_inliers, options.focal_px);
  reason << "; median rotation-compensated parallax " << result.median_parallax_px << " px";

  switch (model) {
    case TwoViewModel::kEssential:
      reason << "; essential has the lowest GRIC: the images show a translation and a "
                "non-planar scene";
      break;
    case TwoViewModel::kHomographyPlane:
      reason << "; homography has the lowest GRIC and is not a rotation within the noise "
                "(rotation GRIC higher): a plane seen from two positions";
      break;
    default:
      reason << "; rotation has the lowest GRIC: the homography is a rotation within the noise, "
                "no translation seen";
      break;
  }
  if (model != TwoViewModel::kHomographyRotation &&
      result.median_parallax_px < options.min_parallax_px) {
    reason << "; but the parallax is below min_parallax_px = " << options.min_parallax_px
           << " px, so the translation is not seen: reported as a rotation";
    model = TwoViewModel::kHomographyRotation;
  }

  TwoViewModel final_model = model;
  Indices final_inliers;
  const std::vector<double>* final_errors = &rotation_errors;
  switch (model) {
    case TwoViewModel::kEssential: {
      final_inliers = essential_inliers;
      final_errors = &essential_errors;
      result.c1Mc2.linear() = essential.c2Rc1.transpose();
      result.c1Mc2.translation() = -essential.c2Rc1.transpose() * essential.c2tc1;
      break;
    }
    case TwoViewModel::kHomographyRotation: {
      final_inliers = rotation_inliers;
      result.c1Mc2.linear() = rotation.c2Rc1.transpose();
      result.c1Mc2.translation().setZero();
      break;
    }
    case TwoViewModel::kHomographyPlane: {
      final_errors = &homography_errors;
      std::vector<cv::Mat> rotations;
      std::vector<cv::Mat> translations;
      std::vector<cv::Mat> normals;
      std::vector<Decomposition> solutions;
      std::vector<int> visible;
      try {
        cv::decomposeHomographyMat(ToCv(homography.H), cv::Mat::eye(3, 3, CV_64F), rotations,
                                   translations, normals);
        for (size_t k = 0; k < rotations.size(); ++k) {
          Decomposition solution;
          solution.c2Rc1 = ToEigen(rotations[k]);
          solution.c2tc1_over_d =
              Eigen::Vector3d(translations[k].at<double>(0), translations[k].at<double>(1),
                              translations[k].at<double>(2));
          solution.normal_c1 = Eigen::Vector3d(normals[k].at<double>(0), normals[k].at<double>(1),
                                               normals[k].at<double>(2));
          solutions.push_back(solution);
        }
        std::vector<cv::Point2f> before;
        std::vector<cv::Point2f> after;
        for (int i : homography_inliers) {
          before.emplace_back(static_cast<float>(x1[i].x()), static_cast<float>(x1[i].y()));
          after.emplace_back(static_cast<float>(x2[i].x()), static_cast<float>(x2[i].y()));
        }
        cv::Mat possible;
        cv::filterHomographyDecompByVisibleRefpoints(rotations, normals, before, after, possible);
        for (int k = 0; k < static_cast<int>(possible.total()); ++k) {
          visible.push_back(possible.at<int>(k));
        }
      } catch (const cv::Exception& error) {
        reason << "; homography decomposition failed in OpenCV: " << error.what();
      }
      // OpenCV's filter tests the plane's side of each point; ours also tests the depths in
      // camera 2, and keeps a solution that leaves out at most 1 % of the inliers to noise.
      if (visible.empty()) {
        for (int k = 0; k < static_cast<int>(solutions.size()); ++k) visible.push_back(k);
      }
      std::vector<std::pair<int, Indices>> survivors;
      for (int k : visible) {
        if (!(solutions[k].c2tc1_over_d.norm() > 0.0)) continue;
        Indices in_front = InFrontOfPlane(data, solutions[k], homography_inliers);
        if (in_front.size() >= 0.99 * static_cast<double>(homography_inliers.size())) {
          survivors.emplace_back(k, std::move(in_front));
        }
      }
      if (survivors.empty()) {
        final_model = TwoViewModel::kUnusable;
        reason << "; no decomposition of the homography puts the inliers in front of both "
                  "cameras";
        break;
      }
      std::stable_sort(survivors.begin(), survivors.end(), [&](const auto& a, const auto& b) {
        return FacingScore(solutions[a.first]) > FacingScore(solutions[b.first]);
      });
      const Decomposition& chosen = solutions[survivors.front().first];
      const PlaneSolution plane = ToPlaneSolution(chosen);
      result.c1Mc2 = plane.c1Mc2;
      result.plane_normal_c1 = plane.plane_normal_c1;
      result.plane_distance = plane.plane_distance;
      final_inliers = survivors.front().second;
      reason << "; " << survivors.size() << " of " << solutions.size()
             << " decompositions put the inliers in front of both cameras";
      if (survivors.size() > 1) {
        reason << ", ambiguous: chose the plane facing both cameras more squarely (min cos "
               << FacingScore(chosen) << " against";
        for (size_t s = 1; s < survivors.size(); ++s) {
          const Decomposition& other = solutions[survivors[s].first];
          reason << " " << FacingScore(other);
          result.plane_alternatives.push_back(ToPlaneSolution(other));
        }
        reason << "), the other is in plane_alternatives";
      }
      break;
    }
    case TwoViewModel::kUnusable:
      break;
  }

  if (final_model != TwoViewModel::kUnusable &&
      static_cast<int>(final_inliers.size()) < options.min_inliers) {
    reason << "; " << TwoViewModelName(final_model) << " has only " << final_inliers.size()
           << " inliers, fewer than min_inliers = " << options.min_inliers;
    final_model = TwoViewModel::kUnusable;
  }
  if (final_model == TwoViewModel::kUnusable) {
    result.c1Mc2.setIdentity();
    result.plane_normal_c1.setZero();
    result.plane_distance = 0.0;
    result.plane_alternatives.clear();
    result.reason = "unusable: " + reason.str();
    return result;
  }
  result.model = final_model;
  result.inliers = std::move(final_inliers);
  result.rms_px = RmsPixels(*final_errors, result.inliers, options.focal_px);
  reason << "; " << TwoViewModelName(final_model) << ": " << result.inliers.size()
         << " inliers, rms " << result.rms_px << " px";
  result.reason = reason.str();
  return result;
}

}  // namespace eyeloop::autocalib
