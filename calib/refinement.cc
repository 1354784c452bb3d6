#include "calib/refinement.h"

#include "calib/kronecker.h"
#include "calib/rotation.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>

namespace eyeloop::calib {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
constexpr int kMaxParameters = 13;
// Fixed sizes keep the normal equations off Eigen's general (heap, blocked) product path; the
// scale column is zero and its row and column are left out of the solve when it is not estimated.
using JacobianRow = Eigen::Matrix<double, 6, kMaxParameters>;
using NormalMatrix = Eigen::Matrix<double, kMaxParameters, kMaxParameters>;
using ParameterVector = Eigen::Matrix<double, kMaxParameters, 1>;

struct State {
  Eigen::Isometry3d eMc;
  Eigen::Isometry3d fMo;
  double scale;
};

// Residual of station i and, when `jacobian` is given, its derivative with respect to
// (d t_ec, phi, d t_fo, psi[, d scale]) (see the header for the perturbations). The translation
// residual is in the units of the measured camera translations, t_pred / scale - t_meas: there
// the noise is what the camera made it, whatever the scale (a residual in metric units,
// t_pred - scale * t_meas, would reward a smaller scale for shrinking the noise and bias it).
Vector6d Residual(const Station& station, const State& state, JacobianRow* jacobian) {
  const Eigen::Matrix3d R_ce = state.eMc.linear().transpose();
  const Eigen::Matrix3d R_ef = station.fMe.linear().transpose();
  const Eigen::Vector3d p =
      R_ef * (state.fMo.translation() - station.fMe.translation()) - state.eMc.translation();
  const Eigen::Matrix3d R_pred = R_ce * R_ef * state.fMo.linear();
  const double inverse_scale = 1.0 / state.scale;
  const Eigen::Vector3d t_pred = R_ce * p;
  Vector6d r;
  r.head<3>() = inverse_scale * t_pred - station.cMo.translation();
  r.tail<3>() = RotationLog(R_pred * station.cMo.linear().transpose());
  if (jacobian != nullptr) {
    jacobian->setZero();
    const Eigen::Matrix3d R_cf = R_ce * R_ef;
    jacobian->block<3, 3>(0, 0) = -inverse_scale * R_ce;
    jacobian->block<3, 3>(0, 3) = inverse_scale * R_ce * Skew(p);
    jacobian->block<3, 3>(0, 6) = inverse_scale * R_cf;
    jacobian->block<3, 3>(3, 3) = -R_ce;
    jacobian->block<3, 3>(3, 9) = R_cf;
    jacobian->block<3, 1>(0, 12) = -inverse_scale * inverse_scale * t_pred;
  }
  return r;
}

double Cost(const std::vector<Station>& stations, const State& state, const Matrix6d& information) {
  double cost = 0.0;
  for (const Station& station : stations) {
    const Vector6d r = Residual(station, state, nullptr);
    cost += r.dot(information * r);
  }
  return cost;
}

State Update(const State& state, const ParameterVector& delta) {
  State next = state;
  next.eMc.translation() += delta.segment<3>(0);
  next.eMc.linear() = RotationExp(delta.segment<3>(3)) * state.eMc.linear();
  next.fMo.translation() += delta.segment<3>(6);
  next.fMo.linear() = RotationExp(delta.segment<3>(9)) * state.fMo.linear();
  next.scale += delta(12);
  return next;
}

// Residual covariance from the residuals, with the parameters' share of the degrees of freedom
// removed. Tiny floors keep exact data invertible.
Matrix6d EstimateNoise(const std::vector<Vector6d>& residuals, int parameters, NoiseModel model) {
  const double n = static_cast<double>(residuals.size());
  const double effective = std::max(1.0, n - parameters / 6.0);
  Matrix6d covariance = Matrix6d::Zero();
  if (model == NoiseModel::kFullCovariance || model == NoiseModel::kDiagonal) {
    for (const Vector6d& r : residuals) covariance += r * r.transpose();
    covariance /= effective;
    if (model == NoiseModel::kDiagonal) {
      // Each variance is shrunk towards its group's mean (translation, rotation) with the weight
      // of kPriorResiduals residuals, so that few stations do not give wild variances.
      constexpr double kPriorResiduals = 1.0;
      Vector6d variances = covariance.diagonal();
      for (int group = 0; group < 2; ++group) {
        const double mean = variances.segment<3>(3 * group).mean();
        for (int j = 0; j < 3; ++j) {
          double& v = variances(3 * group + j);
          v = (effective * v + kPriorResiduals * mean) / (effective + kPriorResiduals);
        }
      }
      covariance = Matrix6d(variances.asDiagonal());
    }
  } else {
    double translation = 0.0, rotation = 0.0;
    for (const Vector6d& r : residuals) {
      translation += r.head<3>().squaredNorm();
      rotation += r.tail<3>().squaredNorm();
    }
    covariance.topLeftCorner<3, 3>().diagonal().setConstant(translation / (3.0 * effective));
    covariance.bottomRightCorner<3, 3>().diagonal().setConstant(rotation / (3.0 * effective));
  }
  constexpr double kFloor = 1e-24;
  covariance.diagonal().array() += kFloor;
  return covariance;
}

}  // namespace

Eigen::Matrix<double, 6, 1> PoseResidual(const Station& station, const Eigen::Isometry3d& eMc,
                                         const Eigen::Isometry3d& fMo, double scale) {
  return Residual(station, State{eMc, fMo, scale}, nullptr);
}

Eigen::Isometry3d ChordalMean(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::Matrix3d rotation_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d translation_sum = Eigen::Vector3d::Zero();
  for (const Eigen::Isometry3d& pose : poses) {
    rotation_sum += pose.linear();
    translation_sum += pose.translation();
  }
  Eigen::Isometry3d mean = Eigen::Isometry3d::Identity();
  if (poses.empty()) return mean;
  mean.linear() = NearestRotation(rotation_sum);
  mean.translation() = translation_sum / static_cast<double>(poses.size());
  return mean;
}

RefinementResult RefineMaximumLikelihood(const std::vector<Station>& stations,
                                         const Eigen::Isometry3d& initial_eMc, double initial_scale,
                                         const RefinementOptions& options) {
  RefinementResult result;
  if (stations.size() < 3) {
    result.message = "refinement needs at least 3 stations";
    return result;
  }
  const int parameters = options.estimate_scale ? 13 : 12;
  State state{initial_eMc, Eigen::Isometry3d::Identity(), initial_scale};
  {
    std::vector<Eigen::Isometry3d> fMo_samples;
    for (const Station& station : stations) {
      Eigen::Isometry3d cMo = station.cMo;
      cMo.translation() *= initial_scale;
      fMo_samples.push_back(station.fMe * initial_eMc * cMo);
    }
    state.fMo = ChordalMean(fMo_samples);
  }
  const NoiseModel model = options.noise_model != NoiseModel::kAuto ? options.noise_model
                           : stations.size() >= 100                 ? NoiseModel::kFullCovariance
                                                                    : NoiseModel::kDiagonal;

  std::vector<Vector6d> residuals(stations.size());
  const auto compute_residuals = [&] {
    for (size_t i = 0; i < stations.size(); ++i)
      residuals[i] = Residual(stations[i], state, nullptr);
  };
  compute_residuals();
  Matrix6d noise = options.known_noise_covariance
                       ? *options.known_noise_covariance
                       : EstimateNoise(residuals, parameters, NoiseModel::kTwoVariances);
  NormalMatrix H;
  ParameterVector g;
  JacobianRow J;
  const int rounds =
      options.known_noise_covariance ? 1 : std::max(1, options.noise_estimation_rounds);
  bool converged = false;
  for (int round = 0; round < rounds; ++round) {
    const Matrix6d information = noise.inverse();
    double cost = Cost(stations, state, information);
    converged = false;
    for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
      ++result.iterations;
      H.setZero();
      g.setZero();
      for (const Station& station : stations) {
        const Vector6d r = Residual(station, state, &J);
        const Eigen::Matrix<double, kMaxParameters, 6> JtW = J.transpose() * information;
        H.noalias() += JtW.lazyProduct(J);
        g.noalias() += JtW * r;
      }
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(H.topLeftCorner(parameters, parameters));
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) break;
      ParameterVector delta = ParameterVector::Zero();
      delta.head(parameters) = -ldlt.solve(g.head(parameters));
      // Gauss-Newton with step halving: a step that raises the cost is shortened.
      State candidate = Update(state, delta);
      double candidate_cost = Cost(stations, candidate, information);
      for (int halving = 0; halving < 10 && candidate_cost > cost; ++halving) {
        delta *= 0.5;
        candidate = Update(state, delta);
        candidate_cost = Cost(stations, candidate, information);
      }
      if (candidate_cost > cost) {
        converged = true;  // no descent left: at the minimum to numerical precision
        break;
      }
      state = candidate;
      // Converged when a step gains less than 1e-10 of the cost: far below what the noise
      // estimate itself is known to.
      const bool small_step = delta.norm() < 1e-12 || cost - candidate_cost <= 1e-10 * cost;
      cost = candidate_cost;
      if (small_step) {
        converged = true;
        break;
      }
    }
    compute_residuals();
    if (options.known_noise_covariance) break;
    const Matrix6d previous = noise;
    noise = EstimateNoise(residuals, parameters, model);
    // Another round changes little once the noise estimate has settled.
    if (((noise - previous).diagonal().cwiseQuotient(previous.diagonal())).cwiseAbs().maxCoeff() <
        0.01)
      break;
  }

  // Covariance from the Gauss-Newton information at the solution and the final noise estimate.
  const Matrix6d information = noise.inverse();
  H.setZero();
  for (const Station& station : stations) {
    Residual(station, state, &J);
    H.noalias() += (J.transpose() * information).lazyProduct(J);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(
      H.topLeftCorner(parameters, parameters));
  if (eigen.eigenvalues()(0) <= 1e-12 * eigen.eigenvalues().maxCoeff()) {
    result.message = "the stations do not determine eMc and fMo (singular information matrix)";
    return result;
  }
  const Eigen::MatrixXd covariance = eigen.eigenvectors() *
                                     eigen.eigenvalues().cwiseInverse().asDiagonal() *
                                     eigen.eigenvectors().transpose();
  result.converged = converged;
  if (!converged) result.message = "Gauss-Newton did not converge within the iteration limit";
  result.eMc = state.eMc;
  result.fMo = state.fMo;
  result.scale = state.scale;
  result.eMc_covariance = covariance.topLeftCorner<6, 6>();
  result.noise_covariance = noise;
  result.residuals = residuals;
  return result;
}

}  // namespace eyeloop::calib
