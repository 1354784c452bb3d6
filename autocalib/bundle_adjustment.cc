#include "autocalib/bundle_adjustment.h"

#include "core/input_error.h"
#include "core/internal_error.h"
#include "core/rotation.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace eyeloop::autocalib {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix63 = Eigen::Matrix<double, 6, 3>;
using eyeloop::Skew;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

Eigen::Vector3d Centre(const Eigen::Isometry3d& cMw) {
  return -cMw.linear().transpose() * cMw.translation();
}

std::string Format(double value) {
  std::ostringstream stream;
  stream.precision(3);
  stream << value;
  return stream.str();
}

std::string Range(size_t size) { return " out of range [0, " + std::to_string(size) + ")"; }

void Validate(const BundleAdjustmentProblem& problem, const BundleAdjustmentOptions& options) {
  const size_t cameras = problem.cMw.size();
  const size_t points = problem.w_p.size();
  if (cameras < 2) {
    throw InputError("bundle adjustment needs at least 2 cameras, got " + std::to_string(cameras));
  }
  for (size_t k = 0; k < cameras; ++k) {
    const Eigen::Isometry3d& cMw = problem.cMw[k];
    if (!cMw.matrix().allFinite()) {
      throw InputError("bundle adjustment: camera " + std::to_string(k) +
                       ": pose cMw has non-finite entries");
    }
    const Eigen::Matrix3d R = cMw.linear();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
        R.determinant() < 0.0) {
      throw InputError("bundle adjustment: camera " + std::to_string(k) +
                       ": rotation of cMw is not a rotation matrix");
    }
  }
  for (size_t j = 0; j < points; ++j) {
    if (!problem.w_p[j].allFinite()) {
      throw InputError("bundle adjustment: point " + std::to_string(j) +
                       ": coordinates are not finite");
    }
  }
  for (size_t i = 0; i < problem.observations.size(); ++i) {
    const BundleObservation& observation = problem.observations[i];
    const std::string where = "bundle adjustment: observation " + std::to_string(i) + ": ";
    if (observation.camera < 0 || static_cast<size_t>(observation.camera) >= cameras) {
      throw InputError(where + "camera index " + std::to_string(observation.camera) +
                       Range(cameras));
    }
    if (observation.point < 0 || static_cast<size_t>(observation.point) >= points) {
      throw InputError(where + "point index " + std::to_string(observation.point) + Range(points));
    }
    if (!observation.xy.allFinite()) throw InputError(where + "coordinates are not finite");
  }
  if (!(options.focal_px > 0.0) || !std::isfinite(options.focal_px)) {
    throw InputError("bundle adjustment: focal_px must be positive and finite, got " +
                     Format(options.focal_px));
  }
  if (!(options.huber_threshold_px > 0.0)) {
    throw InputError("bundle adjustment: huber_threshold_px must be positive, got " +
                     Format(options.huber_threshold_px));
  }
  if (options.max_iterations < 0) {
    throw InputError("bundle adjustment: max_iterations must not be negative");
  }
  if (!(options.function_tolerance >= 0.0) || !(options.parameter_tolerance >= 0.0)) {
    throw InputError("bundle adjustment: tolerances must not be negative");
  }
  for (int k : options.fixed_cameras) {
    if (k < 0 || static_cast<size_t>(k) >= cameras) {
      throw InputError("bundle adjustment: fixed camera " + std::to_string(k) + Range(cameras));
    }
  }
}

// Huber loss, half of it: 0.5 s^2 up to the threshold, threshold * s - 0.5 threshold^2 beyond;
// and the IRLS weight, its derivative over s.
double HalfHuber(double s, double threshold) {
  return s <= threshold ? 0.5 * s * s : threshold * (s - 0.5 * threshold);
}
double HuberWeight(double s, double threshold) { return s <= threshold ? 1.0 : threshold / s; }

struct State {
  std::vector<Eigen::Isometry3d> cMw;
  std::vector<Eigen::Vector3d> w_p;
};

// The fixed structure of one adjustment: which cameras are optimised (block index or -1),
// which observations enter the cost (sorted by point, then camera), which points are refined.
struct Layout {
  std::vector<int> block_of_camera;
  std::vector<int> camera_of_block;
  int scale_camera = -1;  // camera with the 5-dof block, -1 when the fixed cameras set the scale
  double scale_distance = 0.0;
  std::vector<int> used;         // observation indices
  std::vector<int> used_block;   // block of used[u]'s camera, or -1
  std::vector<int> point_begin;  // used[point_begin[j] .. point_begin[j + 1]) observe j
  std::vector<char> point_refined;
  std::vector<char> excluded;  // per problem observation
  int refined_points = 0;
  int excluded_removed = 0;  // by the caller (outlier rejection)
  int excluded_behind = 0;   // point not in front of the camera at the start
  int excluded_single = 0;   // point seen from fewer than two cameras
};

// The scale gauge's similarity: the reconstruction scaled about camera 0's centre so that the
// scale camera's centre is back at scale_distance from it. Camera 0's pose is untouched.
void RestoreScale(const Layout& layout, State* state) {
  if (layout.scale_camera < 0) return;
  const Eigen::Vector3d c0 = Centre(state->cMw[0]);
  const double distance = (Centre(state->cMw[layout.scale_camera]) - c0).norm();
  const double s = layout.scale_distance / distance;
  // w' = c0 + s (w - c0) and c' = s c: cMw' = (R, s t - R (1 - s) c0).
  for (size_t k = 1; k < state->cMw.size(); ++k) {
    Eigen::Isometry3d& cMw = state->cMw[k];
    cMw.translation() = s * cMw.translation() - (1.0 - s) * (cMw.linear() * c0);
  }
  for (Eigen::Vector3d& p : state->w_p) p = c0 + s * (p - c0);
}

class Adjuster {
 public:
  Adjuster(const BundleAdjustmentProblem& problem, const BundleAdjustmentOptions& options,
           const Layout& layout)
      : problem_(problem), options_(options), layout_(layout) {
    const size_t blocks = layout.camera_of_block.size();
    const size_t used = layout.used.size();
    Hcc_.resize(blocks);
    gc_.resize(blocks);
    Hcp_.resize(used);
    Hpp_.resize(problem.w_p.size());
    gp_.resize(problem.w_p.size());
    Cinv_.resize(problem.w_p.size());
    delta_c_.resize(6 * blocks);
    delta_p_.resize(problem.w_p.size());
  }

  // Half the Huber cost over the used observations; +inf when a point is not in front of a
  // camera (the step that put it there is rejected).
  double Cost(const State& state) const {
    double cost = 0.0;
    for (int i : layout_.used) {
      const BundleObservation& observation = problem_.observations[i];
      const Eigen::Vector3d c_p = state.cMw[observation.camera] * state.w_p[observation.point];
      if (!(c_p.z() > 0.0)) return kInfinity;
      const double s = options_.focal_px * (c_p.head<2>() / c_p.z() - observation.xy).norm();
      cost += HalfHuber(s, options_.huber_threshold_px);
    }
    return cost;
  }

  // The IRLS normal equations' blocks at `state`.
  void Linearise(const State& state) {
    for (Matrix6d& H : Hcc_) H.setZero();
    for (Vector6d& g : gc_) g.setZero();
    for (Eigen::Matrix3d& H : Hpp_) H.setZero();
    for (Eigen::Vector3d& g : gp_) g.setZero();
    // The scale camera's translation moves only orthogonally to the baseline from camera 0 (to
    // first order): its centre moves by -R^T v, so the constraint is a . v = 0, a = R u.
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    if (layout_.scale_camera >= 0) {
      const Eigen::Isometry3d& cMw = state.cMw[layout_.scale_camera];
      a = cMw.linear() * (Centre(cMw) - Centre(state.cMw[0])).normalized();
    }
    scale_direction_ = a;
    Eigen::Matrix<double, 2, 6> Jc;
    Eigen::Matrix<double, 2, 3> Jp;
    for (size_t u = 0; u < layout_.used.size(); ++u) {
      const BundleObservation& observation = problem_.observations[layout_.used[u]];
      const int block = layout_.used_block[u];
      const Eigen::Vector2d r =
          ReprojectionResidual(state.cMw[observation.camera], state.w_p[observation.point],
                               observation.xy, options_.focal_px, &Jc, &Jp);
      const double w = HuberWeight(r.norm(), options_.huber_threshold_px);
      const int j = observation.point;
      Hpp_[j].noalias() += w * Jp.transpose() * Jp;
      gp_[j].noalias() += w * Jp.transpose() * r;
      if (block < 0) continue;
      if (observation.camera == layout_.scale_camera) {
        Jc.leftCols<3>() -= (Jc.leftCols<3>() * a) * a.transpose();
      }
      Hcc_[block].noalias() += w * Jc.transpose() * Jc;
      gc_[block].noalias() += w * Jc.transpose() * r;
      Hcp_[u].noalias() = w * Jc.transpose() * Jp;
    }
    // The projected direction has no curvature; c a a^T makes the block invertible without
    // coupling to anything (a . g = 0), and is taken out of the covariance again.
    if (layout_.scale_camera >= 0) {
      Matrix6d& H = Hcc_[layout_.block_of_camera[layout_.scale_camera]];
      scale_curvature_ = std::max(H.trace() / 6.0, 1e-12);
      H.topLeftCorner<3, 3>().noalias() += scale_curvature_ * a * a.transpose();
    }
  }

  // Builds and factors the damped reduced camera system S (upper triangle), and when `solve`,
  // the steps delta_c_, delta_p_. Returns false when a block or S is not positive definite.
  bool Reduce(double lambda, bool solve, Eigen::MatrixXd* S_out) {
    const int blocks = static_cast<int>(layout_.camera_of_block.size());
    Eigen::MatrixXd& S = *S_out;
    S.setZero(6 * blocks, 6 * blocks);
    Eigen::VectorXd rhs(6 * blocks);
    for (int b = 0; b < blocks; ++b) {
      Matrix6d H = Hcc_[b];
      H.diagonal() += lambda * Damping(Hcc_[b].diagonal());
      S.block<6, 6>(6 * b, 6 * b) = H;
      rhs.segment<6>(6 * b) = -gc_[b];
    }
    const size_t points = problem_.w_p.size();
    for (size_t j = 0; j < points; ++j) {
      if (!layout_.point_refined[j]) continue;
      Eigen::Matrix3d C = Hpp_[j];
      C.diagonal() += lambda * Damping(Hpp_[j].diagonal());
      // A relative ridge far below the noise keeps nearly parallel rays invertible.
      C.diagonal().array() += 1e-12 * Hpp_[j].trace();
      const Eigen::LLT<Eigen::Matrix3d> llt(C);
      if (llt.info() != Eigen::Success) return false;
      Cinv_[j] = llt.solve(Eigen::Matrix3d::Identity());
      const int begin = layout_.point_begin[j];
      const int end = layout_.point_begin[j + 1];
      W_.resize(end - begin);
      for (int u = begin; u < end; ++u) {
        const int block = layout_.used_block[u];
        if (block < 0) continue;
        Matrix63& W = W_[u - begin];
        W.noalias() = Hcp_[u] * Cinv_[j];
        rhs.segment<6>(6 * block).noalias() += W * gp_[j];
      }
      // S -= sum over pairs of this point's observations of W_a * Hcp_b^T, upper blocks only;
      // observations are sorted by camera, so block(a) <= block(b) for a <= b.
      for (int u = begin; u < end; ++u) {
        const int row = layout_.used_block[u];
        if (row < 0) continue;
        const Matrix63& W = W_[u - begin];
        S.block<6, 6>(6 * row, 6 * row).noalias() -= W * Hcp_[u].transpose();
        for (int v = u + 1; v < end; ++v) {
          const int column = layout_.used_block[v];
          if (column < 0) continue;
          const Matrix6d product = W * Hcp_[v].transpose();
          if (column == row) {
            S.block<6, 6>(6 * row, 6 * row) -= product + product.transpose();
          } else {
            S.block<6, 6>(6 * row, 6 * column) -= product;
          }
        }
      }
    }
    llt_.compute(S);
    if (llt_.info() != Eigen::Success) return false;
    if (!solve) return true;
    delta_c_ = llt_.solve(rhs);
    if (!delta_c_.allFinite()) return false;
    for (size_t j = 0; j < points; ++j) {
      if (!layout_.point_refined[j]) {
        delta_p_[j].setZero();
        continue;
      }
      Eigen::Vector3d b = -gp_[j];
      for (int u = layout_.point_begin[j]; u < layout_.point_begin[j + 1]; ++u) {
        const int block = layout_.used_block[u];
        if (block >= 0) b.noalias() -= Hcp_[u].transpose() * delta_c_.segment<6>(6 * block);
      }
      delta_p_[j] = Cinv_[j] * b;
    }
    return true;
  }

  // The decrease of the quadratic model for the last step: 0.5 delta^T (lambda D delta - g).
  double PredictedDecrease(double lambda) const {
    double sum = 0.0;
    for (size_t b = 0; b < Hcc_.size(); ++b) {
      const Vector6d d = delta_c_.segment<6>(6 * b);
      sum += lambda * d.dot(Damping(Hcc_[b].diagonal()).cwiseProduct(d)) - d.dot(gc_[b]);
    }
    for (size_t j = 0; j < Hpp_.size(); ++j) {
      if (!layout_.point_refined[j]) continue;
      const Eigen::Vector3d& d = delta_p_[j];
      sum += lambda * d.dot(Damping(Hpp_[j].diagonal()).cwiseProduct(d)) - d.dot(gp_[j]);
    }
    return 0.5 * sum;
  }

  double StepNorm() const {
    double sum = delta_c_.squaredNorm();
    for (const Eigen::Vector3d& d : delta_p_) sum += d.squaredNorm();
    return std::sqrt(sum);
  }

  State Apply(const State& state) const {
    State next = state;
    for (size_t b = 0; b < layout_.camera_of_block.size(); ++b) {
      const int k = layout_.camera_of_block[b];
      next.cMw[k] = PerturbPose(delta_c_.segment<6>(6 * b)) * state.cMw[k];
    }
    for (size_t j = 0; j < next.w_p.size(); ++j) {
      if (layout_.point_refined[j]) next.w_p[j] += delta_p_[j];
    }
    RestoreScale(layout_, &next);
    return next;
  }

  // The covariance of the camera perturbations (blocks in camera order) from the undamped
  // system at the last linearisation, times the noise variance. False when singular.
  bool Covariance(double variance, Eigen::MatrixXd* covariance) {
    Eigen::MatrixXd S;
    if (!Reduce(0.0, false, &S)) return false;
    const int blocks = static_cast<int>(layout_.camera_of_block.size());
    Eigen::MatrixXd inverse = llt_.solve(Eigen::MatrixXd::Identity(6 * blocks, 6 * blocks));
    if (!inverse.allFinite()) return false;
    if (layout_.scale_camera >= 0) {
      const int b = layout_.block_of_camera[layout_.scale_camera];
      inverse.block<3, 3>(6 * b, 6 * b) -=
          scale_direction_ * scale_direction_.transpose() / scale_curvature_;
    }
    const int cameras = static_cast<int>(problem_.cMw.size());
    covariance->setZero(6 * cameras, 6 * cameras);
    for (int b = 0; b < blocks; ++b) {
      for (int c = 0; c < blocks; ++c) {
        covariance->block<6, 6>(6 * layout_.camera_of_block[b], 6 * layout_.camera_of_block[c]) =
            variance * inverse.block<6, 6>(6 * b, 6 * c);
      }
    }
    // Symmetrise: the two triangles of the solve differ by rounding.
    *covariance = 0.5 * (*covariance + covariance->transpose()).eval();
    return true;
  }

 private:
  // Marquardt's scaling with a floor, so that a parameter without curvature is still damped.
  template <typename Derived>
  static typename Derived::PlainObject Damping(const Eigen::MatrixBase<Derived>& diagonal) {
    return diagonal.cwiseMax(1e-12 * diagonal.maxCoeff());
  }

  const BundleAdjustmentProblem& problem_;
  const BundleAdjustmentOptions& options_;
  const Layout& layout_;
  std::vector<Matrix6d> Hcc_;
  std::vector<Vector6d> gc_;
  std::vector<Matrix63> Hcp_;
  std::vector<Eigen::Matrix3d> Hpp_;
  std::vector<Eigen::Vector3d> gp_;
  std::vector<Eigen::Matrix3d> Cinv_;
  std::vector<Matrix63> W_;
  Eigen::LLT<Eigen::MatrixXd, Eigen::Upper> llt_;
  Eigen::VectorXd delta_c_;
  std::vector<Eigen::Vector3d> delta_p_;
  Eigen::Vector3d scale_direction_ = Eigen::Vector3d::Zero();
  double scale_curvature_ = 1.0;
};

// |r| of every observation at `state` (+inf when not in front of the camera).
std::vector<double> Residuals(const BundleAdjustmentProblem& problem,
                              const BundleAdjustmentOptions& options, const State& state) {
  std::vector<double> residuals(problem.observations.size());
  for (size_t i = 0; i < residuals.size(); ++i) {
    const BundleObservation& observation = problem.observations[i];
    const Eigen::Vector3d c_p = state.cMw[observation.camera] * state.w_p[observation.point];
    residuals[i] = c_p.z() > 0.0
                       ? options.focal_px * (c_p.head<2>() / c_p.z() - observation.xy).norm()
                       : kInfinity;
  }
  return residuals;
}

double Rms(const std::vector<double>& residuals, const std::vector<int>& used) {
  if (used.empty()) return 0.0;
  double sum = 0.0;
  for (int i : used) sum += residuals[i] * residuals[i];
  return std::sqrt(sum / (2.0 * static_cast<double>(used.size())));
}

Layout MakeLayout(const BundleAdjustmentProblem& problem, const BundleAdjustmentOptions& options,
                  const std::vector<char>& removed, const std::vector<double>& residuals) {
  const int cameras = static_cast<int>(problem.cMw.size());
  const int points = static_cast<int>(problem.w_p.size());
  Layout layout;
  std::vector<char> fixed(cameras, 0);
  fixed[0] = 1;
  for (int k : options.fixed_cameras) fixed[k] = 1;
  layout.block_of_camera.assign(cameras, -1);
  for (int k = 0; k < cameras; ++k) {
    if (fixed[k]) continue;
    layout.block_of_camera[k] = static_cast<int>(layout.camera_of_block.size());
    layout.camera_of_block.push_back(k);
  }
  if (std::count(fixed.begin(), fixed.end(), 1) == 1) {
    const int s = options.scale_camera;
    if (s <= 0 || s >= cameras) {
      throw InputError("bundle adjustment: scale_camera " + std::to_string(s) +
                       " out of range [1, " + std::to_string(cameras) + ")");
    }
    const Eigen::Vector3d c0 = Centre(problem.cMw[0]);
    double largest = 0.0;
    for (const Eigen::Isometry3d& cMw : problem.cMw) {
      largest = std::max(largest, (Centre(cMw) - c0).norm());
    }
    layout.scale_camera = s;
    layout.scale_distance = (Centre(problem.cMw[s]) - c0).norm();
    if (!(layout.scale_distance > 1e-9 * largest)) {
      throw InputError("bundle adjustment: cameras 0 and " + std::to_string(s) +
                       " (scale_camera) share a centre; the scale gauge needs a baseline");
    }
  }

  const size_t observations = problem.observations.size();
  layout.excluded.assign(observations, 0);
  for (size_t i = 0; i < observations; ++i) {
    if (removed[i]) {
      layout.excluded[i] = 1;
      ++layout.excluded_removed;
    } else if (!std::isfinite(residuals[i])) {
      layout.excluded[i] = 1;
      ++layout.excluded_behind;
    }
  }
  // Points need two distinct cameras; observations sorted by (point, camera).
  std::vector<std::vector<int>> by_point(points);
  for (size_t i = 0; i < observations; ++i) {
    if (!layout.excluded[i]) by_point[problem.observations[i].point].push_back(static_cast<int>(i));
  }
  layout.point_refined.assign(points, 0);
  layout.point_begin.assign(points + 1, 0);
  for (int j = 0; j < points; ++j) {
    std::vector<int>& list = by_point[j];
    std::stable_sort(list.begin(), list.end(), [&](int a, int b) {
      return problem.observations[a].camera < problem.observations[b].camera;
    });
    const bool two_cameras = !list.empty() && problem.observations[list.front()].camera !=
                                                  problem.observations[list.back()].camera;
    layout.point_begin[j] = static_cast<int>(layout.used.size());
    if (two_cameras) {
      layout.point_refined[j] = 1;
      ++layout.refined_points;
      for (int i : list) {
        layout.used.push_back(i);
        layout.used_block.push_back(layout.block_of_camera[problem.observations[i].camera]);
      }
    } else {
      for (int i : list) layout.excluded[i] = 1;
      layout.excluded_single += static_cast<int>(list.size());
    }
  }
  layout.point_begin[points] = static_cast<int>(layout.used.size());
  return layout;
}

BundleAdjustmentResult Run(const BundleAdjustmentProblem& problem,
                           const BundleAdjustmentOptions& options,
                           const std::vector<char>& removed) {
  BundleAdjustmentResult result;
  State state{problem.cMw, problem.w_p};
  result.cMw = state.cMw;
  result.w_p = state.w_p;
  const std::vector<double> initial_residuals = Residuals(problem, options, state);
  const Layout layout = MakeLayout(problem, options, removed, initial_residuals);
  for (size_t i = 0; i < layout.excluded.size(); ++i) {
    if (layout.excluded[i]) result.excluded_observations.push_back(static_cast<int>(i));
  }
  result.refined_points = layout.refined_points;
  result.residuals_px = initial_residuals;
  result.initial_rms_px = Rms(initial_residuals, layout.used);
  result.final_rms_px = result.initial_rms_px;

  std::string excluded_note;
  if (layout.excluded_behind > 0) {
    excluded_note += "; " + std::to_string(layout.excluded_behind) +
                     " observations excluded: point behind the camera";
  }
  if (layout.excluded_single > 0) {
    excluded_note += "; " + std::to_string(layout.excluded_single) +
                     " observations excluded: point seen from one camera only";
  }
  if (layout.excluded_removed > 0) {
    excluded_note += "; " + std::to_string(layout.excluded_removed) +
                     " observations excluded: removed as outliers";
  }
  std::vector<int> camera_observations(problem.cMw.size(), 0);
  for (int i : layout.used) ++camera_observations[problem.observations[i].camera];
  for (int k : layout.camera_of_block) {
    if (camera_observations[k] < 3) {
      result.message = "camera " + std::to_string(k) + " has " +
                       std::to_string(camera_observations[k]) +
                       " usable observations; a free camera needs at least 3" + excluded_note;
      return result;
    }
  }
  result.usable = true;

  Adjuster adjuster(problem, options, layout);
  double cost = adjuster.Cost(state);
  double parameter_size = 0.0;
  for (const Eigen::Isometry3d& cMw : state.cMw) parameter_size += cMw.translation().squaredNorm();
  for (const Eigen::Vector3d& p : state.w_p) parameter_size += p.squaredNorm();
  parameter_size = std::sqrt(parameter_size);

  // Nielsen's damping update (Madsen, Nielsen, Tingleff, "Methods for non-linear least
  // squares problems", 2004, section 3.2).
  double lambda = 1e-4;
  double nu = 2.0;
  bool relinearise = true;
  std::string stop = "reached max_iterations";
  Eigen::MatrixXd S;
  while (result.iterations < options.max_iterations) {
    if (cost == 0.0) {
      result.converged = true;
      stop = "converged: zero residuals";
      break;
    }
    if (relinearise) adjuster.Linearise(state);
    relinearise = false;
    ++result.iterations;
    if (options.progress)
      options.progress("bundle adjustment", result.iterations, options.max_iterations);
    const bool solved = adjuster.Reduce(lambda, true, &S);
    double candidate_cost = kInfinity;
    State candidate;
    if (solved) {
      if (adjuster.StepNorm() <=
          options.parameter_tolerance * (parameter_size + options.parameter_tolerance)) {
        result.converged = true;
        stop = "converged: step below parameter_tolerance";
        break;
      }
      candidate = adjuster.Apply(state);
      candidate_cost = adjuster.Cost(candidate);
    }
    if (candidate_cost < cost) {
      const double predicted = adjuster.PredictedDecrease(lambda);
      const double rho = predicted > 0.0 ? (cost - candidate_cost) / predicted : 1.0;
      const double decrease = cost - candidate_cost;
      state = std::move(candidate);
      const double previous = cost;
      cost = candidate_cost;
      relinearise = true;
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
      if (decrease <= options.function_tolerance * previous) {
        result.converged = true;
        stop = "converged: cost decrease below function_tolerance";
        break;
      }
    } else {
      lambda *= nu;
      nu *= 2.0;
      if (lambda > 1e30) {
        // No step, however short, lowers the cost: the minimum to numerical precision.
        result.converged = solved;
        stop = solved ? "converged: no step lowers the cost further"
                      : "stopped: the normal equations are not positive definite";
        break;
      }
    }
  }

  result.cMw = state.cMw;
  result.w_p = state.w_p;
  result.residuals_px = Residuals(problem, options, state);
  result.final_rms_px = Rms(result.residuals_px, layout.used);

  // Noise: for isotropic Gaussian noise |r|^2 / sigma^2 is chi-square with 2 degrees of
  // freedom, median 2 ln 2; the fit's parameters take their share of the degrees of freedom.
  std::vector<double> squared;
  squared.reserve(layout.used.size());
  for (int i : layout.used) squared.push_back(result.residuals_px[i] * result.residuals_px[i]);
  const double measurements = 2.0 * static_cast<double>(squared.size());
  const double parameters = 6.0 * static_cast<double>(layout.camera_of_block.size()) -
                            (layout.scale_camera >= 0 ? 1.0 : 0.0) + 3.0 * layout.refined_points;
  std::string covariance_note;
  if (!squared.empty() && measurements > parameters) {
    std::nth_element(squared.begin(), squared.begin() + squared.size() / 2, squared.end());
    const double median = squared[squared.size() / 2];
    const double variance =
        median / (2.0 * std::log(2.0)) * measurements / (measurements - parameters);
    result.noise_sigma_px = std::sqrt(variance);
    if (options.compute_covariance) {
      adjuster.Linearise(state);
      if (!adjuster.Covariance(variance, &result.camera_covariance)) {
        result.camera_covariance.resize(0, 0);
        covariance_note = "; covariance not computed: singular information matrix";
      }
    }
  } else if (options.compute_covariance) {
    covariance_note = "; covariance not computed: no more measurements than unknowns";
  }
  result.message = stop + " after " + std::to_string(result.iterations) + " iterations, RMS " +
                   Format(result.initial_rms_px) + " -> " + Format(result.final_rms_px) + " px" +
                   excluded_note + covariance_note;
  return result;
}

}  // namespace

Eigen::Matrix<double, 6, 6> BundleAdjustmentResult::CameraCovariance(int k, int l) const {
  EYELOOP_DEMAND(HasCovariance());
  return camera_covariance.block<6, 6>(6 * k, 6 * l);
}

Eigen::Isometry3d PerturbPose(const Eigen::Matrix<double, 6, 1>& delta) {
  const Eigen::Vector3d v = delta.head<3>();
  const Eigen::Vector3d w = delta.tail<3>();
  const double angle = w.norm();
  const Eigen::Matrix3d K = Skew(w);
  // V = I + (1 - cos a) / a^2 K + (a - sin a) / a^3 K^2, by its series near a = 0.
  double b, c;
  if (angle < 1e-4) {
    const double a2 = angle * angle;
    b = 0.5 - a2 / 24.0;
    c = 1.0 / 6.0 - a2 / 120.0;
  } else {
    b = (1.0 - std::cos(angle)) / (angle * angle);
    c = (angle - std::sin(angle)) / (angle * angle * angle);
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = eyeloop::RotationExp(w);
  pose.translation() = (Eigen::Matrix3d::Identity() + b * K + c * K * K) * v;
  return pose;
}

Eigen::Vector2d ReprojectionResidual(const Eigen::Isometry3d& cMw, const Eigen::Vector3d& w_p,
                                     const Eigen::Vector2d& xy, double focal_px,
                                     Eigen::Matrix<double, 2, 6>* d_pose,
                                     Eigen::Matrix<double, 2, 3>* d_point) {
  const Eigen::Vector3d c_p = cMw * w_p;
  const double inverse_depth = 1.0 / c_p.z();
  const Eigen::Vector2d projection = c_p.head<2>() * inverse_depth;
  if (d_pose != nullptr || d_point != nullptr) {
    Eigen::Matrix<double, 2, 3> d_projection;
    const double f = focal_px * inverse_depth;
    d_projection << f, 0.0, -f * projection.x(), 0.0, f, -f * projection.y();
    // d c_p / d delta = [I, -[c_p]x] for Exp(delta) * cMw; d c_p / d w_p = R.
    if (d_pose != nullptr) {
      d_pose->leftCols<3>() = d_projection;
      d_pose->rightCols<3>().noalias() = -d_projection * Skew(c_p);
    }
    if (d_point != nullptr) d_point->noalias() = d_projection * cMw.linear();
  }
  return focal_px * (projection - xy);
}

BundleAdjustmentResult BundleAdjust(const BundleAdjustmentProblem& problem,
                                    const BundleAdjustmentOptions& options) {
  Validate(problem, options);
  return Run(problem, options, std::vector<char>(problem.observations.size(), 0));
}

BundleAdjustmentResult BundleAdjustRejectingOutliers(const BundleAdjustmentProblem& problem,
                                                     double max_residual_px,
                                                     const BundleAdjustmentOptions& options,
                                                     int max_rounds) {
  Validate(problem, options);
  if (!(max_residual_px > 0.0)) {
    throw InputError("bundle adjustment: max_residual_px must be positive, got " +
                     Format(max_residual_px));
  }
  std::vector<char> removed(problem.observations.size(), 0);
  BundleAdjustmentResult result = Run(problem, options, removed);
  const double initial_rms_px = result.initial_rms_px;
  int total_iterations = result.iterations;
  BundleAdjustmentProblem current = problem;
  for (int round = 0; round < max_rounds && result.usable; ++round) {
    int newly_removed = 0;
    for (size_t i = 0; i < removed.size(); ++i) {
      // Observations excluded for other reasons stay eligible: a point behind the camera at
      // the start may be in front of it now.
      if (!removed[i] && result.residuals_px[i] > max_residual_px) {
        removed[i] = 1;
        ++newly_removed;
      }
    }
    if (newly_removed == 0) break;
    current.cMw = result.cMw;
    current.w_p = result.w_p;
    result = Run(current, options, removed);
    total_iterations += result.iterations;
    result.message += "; " + std::to_string(newly_removed) + " observations above " +
                      Format(max_residual_px) + " px removed in round " + std::to_string(round + 1);
  }
  result.iterations = total_iterations;
  result.initial_rms_px = initial_rms_px;
  return result;
}

}  // namespace eyeloop::autocalib
