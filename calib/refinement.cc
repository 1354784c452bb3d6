#include "calib/refinement.h"

#include "calib/kronecker.h"
#include "core/input_error.h"
#include "core/pose.h"
#include "core/rotation.h"
#include "core/text.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace eyeloop::calib {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
// (d t_ec, phi, d t_fo, psi, d scale): what a RefinementPrior holds; then the drift rate.
constexpr int kPriorParameters = 13;
constexpr int kDrift = 13;
constexpr int kMaxParameters = 19;
// Fixed sizes keep the normal equations off Eigen's general (heap, blocked) product path; the
// columns of what is not estimated (the scale, the drift) are zero, and their rows and columns are
// left out of the solve (ActiveParameters).
using JacobianRow = Eigen::Matrix<double, 6, kMaxParameters>;
using NormalMatrix = Eigen::Matrix<double, kMaxParameters, kMaxParameters>;
using ParameterVector = Eigen::Matrix<double, kMaxParameters, 1>;
using PriorVector = Eigen::Matrix<double, kPriorParameters, 1>;

struct State {
  Eigen::Isometry3d eMc;
  Eigen::Isometry3d fMo;
  double scale;
  Vector6d rate = Vector6d::Zero();  // the drift: eMc's (translation, rotation) per second
};

// The state a station at time tau (s, from the reference time) sees: eMc moved by tau * rate.
State AtTime(const State& state, double tau) {
  if (tau == 0.0 || state.rate.isZero()) return state;
  State moved = state;
  moved.eMc = DriftedHandEye(state.eMc, state.rate, tau);
  return moved;
}

// The indices of the estimated parameters: eMc and fMo, then the scale, then the drift.
std::vector<int> ActiveParameters(bool scale, bool drift) {
  std::vector<int> active;
  for (int i = 0; i < 12; ++i) active.push_back(i);
  if (scale) active.push_back(12);
  if (drift) {
    for (int i = kDrift; i < kDrift + 6; ++i) active.push_back(i);
  }
  return active;
}

// Residual of station i and, when `jacobian` is given, its derivative with respect to
// (d t_ec, phi, d t_fo, psi[, d scale]) (see the header for the perturbations). The translation
// residual is in the units of the measured camera translations, predicted_cto / scale - t_meas: there
// the noise is what the camera made it, whatever the scale (a residual in metric units,
// predicted_cto - scale * t_meas, would reward a smaller scale for shrinking the noise and bias it).
Vector6d ResidualAt(const Station& station, const State& state, JacobianRow* jacobian) {
  const Eigen::Matrix3d cRe = state.eMc.linear().transpose();
  const Eigen::Matrix3d eRf = station.fMe.linear().transpose();
  const Eigen::Vector3d p =
      eRf * (state.fMo.translation() - station.fMe.translation()) - state.eMc.translation();
  const Eigen::Matrix3d predicted_cRo = cRe * eRf * state.fMo.linear();
  const double inverse_scale = 1.0 / state.scale;
  const Eigen::Vector3d predicted_cto = cRe * p;
  Vector6d r;
  r.head<3>() = inverse_scale * predicted_cto - station.cMo.translation();
  r.tail<3>() = RotationLog(predicted_cRo * station.cMo.linear().transpose());
  if (jacobian != nullptr) {
    jacobian->setZero();
    const Eigen::Matrix3d cRf = cRe * eRf;
    jacobian->block<3, 3>(0, 0) = -inverse_scale * cRe;
    jacobian->block<3, 3>(0, 3) = inverse_scale * cRe * Skew(p);
    jacobian->block<3, 3>(0, 6) = inverse_scale * cRf;
    jacobian->block<3, 3>(3, 3) = -cRe;
    jacobian->block<3, 3>(3, 9) = cRf;
    jacobian->block<3, 1>(0, 12) = -inverse_scale * inverse_scale * predicted_cto;
  }
  return r;
}

// The same for a station seen at time tau: the drift columns are tau times eMc's (to first order
// in tau * rate, which a drift of a mount keeps far below a radian).
Vector6d Residual(const Station& station, const State& state, double tau, JacobianRow* jacobian) {
  const Vector6d r = ResidualAt(station, AtTime(state, tau), jacobian);
  if (jacobian != nullptr) {
    jacobian->block<6, 6>(0, kDrift) = tau * jacobian->leftCols<6>();
  }
  return r;
}

// The information (inverse covariance) of each station's residual.
using Informations = std::vector<Matrix6d>;

// The perturbation that Update applies to `from` to reach `to` (to first order in the
// rotations): to = Update(from, Difference(to, from)).
ParameterVector Difference(const State& to, const State& from) {
  ParameterVector d;
  d.segment<6>(kDrift) = to.rate - from.rate;
  d.segment<3>(0) = to.eMc.translation() - from.eMc.translation();
  d.segment<3>(3) = RotationLog(to.eMc.linear() * from.eMc.linear().transpose());
  d.segment<3>(6) = to.fMo.translation() - from.fMo.translation();
  d.segment<3>(9) = RotationLog(to.fMo.linear() * from.fMo.linear().transpose());
  d(12) = to.scale - from.scale;
  return d;
}

State PointOf(const RefinementPrior& prior) { return State{prior.eMc, prior.fMo, prior.scale}; }

// The degrees of freedom the stations' residuals lose to the fit: the trace of the hat matrix,
// tr((H_stations + H_prior)^-1 H_stations) over the estimated parameters; all `parameters`
// without a prior, fewer as the prior determines more of them (a residual the prior pins is not
// fitted away, and counts whole in the noise estimate).
// The prior's information over all parameters (none on the drift).
NormalMatrix PriorInformation(const RefinementPrior& prior) {
  NormalMatrix information = NormalMatrix::Zero();
  information.topLeftCorner<kPriorParameters, kPriorParameters>() = prior.information;
  return information;
}

double FittedParameters(const NormalMatrix& stations, const RefinementPrior* prior,
                        const std::vector<int>& active) {
  const auto parameters = static_cast<double>(active.size());
  if (prior == nullptr) return parameters;
  const Eigen::MatrixXd own = stations(active, active);
  const Eigen::LDLT<Eigen::MatrixXd> total(own + PriorInformation(*prior)(active, active));
  if (total.info() != Eigen::Success || !total.isPositive()) return parameters;
  return std::clamp(total.solve(own).trace(), 0.0, parameters);
}

double PriorCost(const RefinementPrior* prior, const State& state) {
  if (prior == nullptr) return 0.0;
  const PriorVector d = Difference(state, PointOf(*prior)).head<kPriorParameters>();
  return prior->cost + 2.0 * prior->gradient.dot(d) + d.dot(prior->information * d);
}

// Each station's time from the reference (all 0 without a time model).
using Times = std::vector<double>;

double Cost(const std::vector<Station>& stations, const Times& times, const State& state,
            const Informations& information, const RefinementPrior* prior) {
  double cost = PriorCost(prior, state);
  for (size_t i = 0; i < stations.size(); ++i) {
    const Vector6d r = Residual(stations[i], state, times[i], nullptr);
    cost += r.dot(information[i] * r);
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
  next.rate += delta.segment<6>(kDrift);
  return next;
}

Matrix6d RobotNoiseMapAt(const Station& station, const State& state) {
  const Eigen::Matrix3d cRe = state.eMc.linear().transpose();
  const Eigen::Vector3d cte = -(cRe * state.eMc.translation());
  const Eigen::Matrix3d eRf = station.fMe.linear().transpose();
  const Eigen::Vector3d cto =
      cRe * (eRf * (state.fMo.translation() - station.fMe.translation()) -
              state.eMc.translation());
  const double inverse_scale = 1.0 / state.scale;
  Matrix6d G = Matrix6d::Zero();
  G.topLeftCorner<3, 3>() = inverse_scale * cRe;
  G.topRightCorner<3, 3>() = inverse_scale * Skew(cte - cto) * cRe;
  G.bottomRightCorner<3, 3>() = cRe;
  return G;
}

// The camera part of the noise and the robot's variances (translation, rotation; m^2, rad^2).
struct Noise {
  Matrix6d camera = Matrix6d::Zero();
  double robot_translation = 0.0;
  double robot_rotation = 0.0;

  bool HasRobot() const { return robot_translation > 0.0 || robot_rotation > 0.0; }
};

Noise NoiseOf(const Matrix6d& camera, const RobotNoise& robot) {
  return Noise{camera, robot.translation_m * robot.translation_m,
               robot.rotation_rad * robot.rotation_rad};
}

Matrix6d CovarianceOf(const Matrix6d& G, const Noise& noise) {
  Matrix6d covariance = noise.camera;
  if (noise.robot_translation > 0.0) {
    covariance.noalias() +=
        noise.robot_translation * G.leftCols<3>() * G.leftCols<3>().transpose();
  }
  if (noise.robot_rotation > 0.0) {
    covariance.noalias() += noise.robot_rotation * G.rightCols<3>() * G.rightCols<3>().transpose();
  }
  return covariance;
}

// `maps`: RobotNoiseMapAt of each station; not read when `noise` has no robot part.
Informations InformationsOf(const std::vector<Matrix6d>& maps, size_t stations,
                            const Noise& noise) {
  if (!noise.HasRobot()) return Informations(stations, noise.camera.inverse());
  Informations information;
  information.reserve(stations);
  for (const Matrix6d& G : maps) information.push_back(CovarianceOf(G, noise).inverse());
  return information;
}

// Trigamma psi'(x), x > 0: the variance of log(chi^2_d / d) is psi'(d / 2).
double Trigamma(double x) {
  double sum = 0.0;
  for (; x < 6.0; x += 1.0) sum += 1.0 / (x * x);
  const double inverse = 1.0 / x, inverse2 = inverse * inverse;
  return sum + inverse + 0.5 * inverse2 +
         inverse * inverse2 * (1.0 / 6.0 - inverse2 * (1.0 / 30.0 - inverse2 / 42.0));
}

// The six variances (translation, rotation), each estimated from `effective` residuals, pulled
// towards their group's mean so that a few stations do not give wild weights.
//  - Translation: depth noise is several times the lateral one in any monocular pose, a
//    difference that a few stations cannot measure but that pooling would throw away; so each
//    variance is only shrunk with the weight of one residual towards the mean.
//  - Rotation: the axes differ less, so the three are pooled as far as the data cannot tell
//    them apart, by empirical Bayes. On the log scale each estimate scatters with variance
//    sigma^2 = psi'(effective / 2) about its true value, the true values about theirs with tau^2,
//    estimated by moments from the spread S of the three logs (E S = 2 (sigma^2 + tau^2)). Each
//    estimate keeps the share tau^2 / (sigma^2 + tau^2) of its distance from the mean: pooled
//    when the axes look alike (few stations, or equal noise), left apart when they clearly differ.
Vector6d ShrinkTowardsGroupMeans(Vector6d variances, double effective) {
  auto translation = variances.head<3>();
  const double translation_mean = translation.mean();
  translation = ((effective * translation.array() + translation_mean) / (effective + 1.0)).matrix();

  auto rotation = variances.tail<3>();
  const double rotation_mean = rotation.mean();
  if (rotation_mean > 0.0 && rotation.minCoeff() > 0.0) {
    const Eigen::Array3d log_ratio = (rotation.array() / rotation_mean).log();
    const double spread = (log_ratio - log_ratio.mean()).square().sum();
    const double sigma2 = Trigamma(0.5 * effective);
    const double keep = spread > 0.0 ? std::max(0.0, 1.0 - 2.0 * sigma2 / spread) : 0.0;
    rotation = (rotation_mean * (keep * log_ratio).exp()).matrix();
  }
  return variances;
}

// Tiny floors keep exact data invertible.
constexpr double kVarianceFloor = 1e-24;

// The number of residuals per component, with the share of the degrees of freedom that the
// fitted parameters take from them removed (`fitted`: the parameter count, or fewer when a prior
// determines part of them, FittedParameters).
double EffectiveCount(size_t residuals, double fitted) {
  return std::max(1.0, static_cast<double>(residuals) - fitted / 6.0);
}

// Residual covariance from the residuals (camera part only).
Matrix6d EstimateNoise(const std::vector<Vector6d>& residuals, double parameters,
                       NoiseModel model) {
  const double effective = EffectiveCount(residuals.size(), parameters);
  Matrix6d covariance = Matrix6d::Zero();
  if (model == NoiseModel::kTwoVariances) {
    double translation = 0.0, rotation = 0.0;
    for (const Vector6d& r : residuals) {
      translation += r.head<3>().squaredNorm();
      rotation += r.tail<3>().squaredNorm();
    }
    covariance.topLeftCorner<3, 3>().diagonal().setConstant(translation / (3.0 * effective));
    covariance.bottomRightCorner<3, 3>().diagonal().setConstant(rotation / (3.0 * effective));
  } else {
    for (const Vector6d& r : residuals) covariance += r * r.transpose();
    covariance /= effective;
    if (model != NoiseModel::kFullCovariance) {
      covariance = Matrix6d(ShrinkTowardsGroupMeans(covariance.diagonal(), effective).asDiagonal());
    }
  }
  covariance.diagonal().array() += kVarianceFloor;
  return covariance;
}

// kCameraAndRobot: r_i = a_i + B_i w_i with a_i ~ N(0, D), D diagonal (the camera), and
// w_i ~ N(0, s I3) the robot's rotation noise, B_i the rotation columns of RobotNoiseMap.
// Maximum likelihood of (D, s) by expectation-maximisation from `start`, accelerated by SQUAREM
// (Varadhan and Roland 2008) on the logs of the seven variances: plain EM creeps when the
// robot's share is small.
Noise EstimateCameraAndRobotNoise(const std::vector<Vector6d>& residuals,
                                  const std::vector<Matrix6d>& maps, double parameters,
                                  const Noise& start) {
  using Vector7d = Eigen::Matrix<double, 7, 1>;
  const double effective = EffectiveCount(residuals.size(), parameters);
  // One EM step on the logs of (D, s).
  const auto step = [&](const Vector7d& log_variances) {
    const Vector7d variances = log_variances.array().exp();
    const Vector6d D_inverse = variances.head<6>().cwiseInverse();
    Vector6d camera_sum = Vector6d::Zero();
    double robot_sum = 0.0;
    for (size_t i = 0; i < residuals.size(); ++i) {
      const Eigen::Matrix<double, 6, 3> B = maps[i].rightCols<3>();
      const Eigen::Matrix<double, 3, 6> BtDi = B.transpose() * D_inverse.asDiagonal();
      Eigen::Matrix3d A = BtDi * B;
      A.diagonal().array() += 1.0 / variances(6);
      const Eigen::Matrix3d P = A.inverse();  // posterior covariance of w_i
      const Eigen::Vector3d m = P * (BtDi * residuals[i]);
      robot_sum += m.squaredNorm() + P.trace();
      camera_sum += (residuals[i] - B * m).cwiseAbs2() + (B * P * B.transpose()).diagonal();
    }
    Vector7d next;
    next.head<6>() = ShrinkTowardsGroupMeans(camera_sum / effective, effective);
    next(6) = robot_sum / (3.0 * effective);
    return Vector7d((next.array() + kVarianceFloor).log());
  };
  Vector7d theta;
  theta.head<6>() = start.camera.diagonal().array().log();
  theta(6) = std::log(std::max(start.robot_rotation, 0.25 * start.camera.diagonal().tail<3>().mean()) +
                      kVarianceFloor);
  // The rounds of RefineMaximumLikelihood stop at a 1 % change of the noise, so 0.1 % is
  // enough here.
  constexpr int kMaxIterations = 50;
  constexpr double kTolerance = 1e-3;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const Vector7d theta1 = step(theta);
    const Vector7d theta2 = step(theta1);
    const Vector7d r = theta1 - theta;
    const Vector7d v = theta2 - theta1 - r;
    Vector7d next = theta2;
    if (v.norm() > 0.0) {
      const double alpha = std::min(-1.0, -r.norm() / v.norm());
      const Vector7d extrapolated = theta - 2.0 * alpha * r + alpha * alpha * v;
      if (extrapolated.allFinite()) next = step(extrapolated);
    }
    if (!next.allFinite()) next = theta2;
    // On the logs, 1e-3 is a 0.1 % change of a variance.
    const double change = (next - theta).cwiseAbs().maxCoeff();
    theta = next;
    if (change < kTolerance) break;
  }
  Noise noise;
  noise.camera = Matrix6d(Vector6d(theta.head<6>().array().exp()).asDiagonal());
  noise.robot_rotation = std::exp(theta(6));
  return noise;
}

}  // namespace

void Relinearize(const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& fMo, double scale,
                 RefinementPrior* prior) {
  const State to{eMc, fMo, scale};
  const PriorVector e = Difference(to, PointOf(*prior)).head<kPriorParameters>();
  const PriorVector He = prior->information * e;
  prior->cost += 2.0 * prior->gradient.dot(e) + e.dot(He);
  prior->gradient += He;
  prior->eMc = eMc;
  prior->fMo = fMo;
  prior->scale = scale;
}

void Absorb(const Station& station, const Eigen::Matrix<double, 6, 6>& camera_noise,
            const RobotNoise& robot_noise, double weight, RefinementPrior* prior) {
  const State point = PointOf(*prior);
  JacobianRow J;
  const Vector6d r = ResidualAt(station, point, &J);
  const Matrix6d information =
      weight *
      CovarianceOf(RobotNoiseMapAt(station, point), NoiseOf(camera_noise, robot_noise)).inverse();
  const Eigen::Matrix<double, kPriorParameters, 6> JtW =
      J.leftCols<kPriorParameters>().transpose() * information;
  prior->information.noalias() += JtW.lazyProduct(J.leftCols<kPriorParameters>());
  prior->gradient.noalias() += JtW * r;
  prior->cost += r.dot(information * r);
  prior->stations += weight;
}

void Forget(double factor, RefinementPrior* prior) {
  prior->information *= factor;
  prior->gradient *= factor;
  prior->cost *= factor;
  prior->stations *= factor;
}

Eigen::Isometry3d DriftedHandEye(const Eigen::Isometry3d& eMc,
                                 const Eigen::Matrix<double, 6, 1>& rate, double tau_s) {
  Eigen::Isometry3d moved = eMc;
  moved.translation() += tau_s * rate.head<3>();
  moved.linear() = RotationExp(tau_s * rate.tail<3>()) * eMc.linear();
  return moved;
}

Eigen::Matrix<double, 6, 1> PoseResidual(const Station& station, const Eigen::Isometry3d& eMc,
                                         const Eigen::Isometry3d& fMo, double scale) {
  return ResidualAt(station, State{eMc, fMo, scale}, nullptr);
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

Eigen::Matrix<double, 6, 6> RobotNoiseMap(const Station& station, const Eigen::Isometry3d& eMc,
                                          const Eigen::Isometry3d& fMo, double scale) {
  return RobotNoiseMapAt(station, State{eMc, fMo, scale});
}

Eigen::Matrix<double, 6, 6> ResidualCovariance(const Station& station,
                                               const Eigen::Isometry3d& eMc,
                                               const Eigen::Isometry3d& fMo, double scale,
                                               const Eigen::Matrix<double, 6, 6>& camera_noise,
                                               const RobotNoise& robot_noise) {
  return CovarianceOf(RobotNoiseMap(station, eMc, fMo, scale), NoiseOf(camera_noise, robot_noise));
}

RefinementResult RefineMaximumLikelihood(const std::vector<Station>& stations,
                                         const Eigen::Isometry3d& initial_eMc, double initial_scale,
                                         const RefinementOptions& options) {
  ValidateStations(stations);
  ValidatePose(initial_eMc, "initial eMc");
  if (!(std::isfinite(initial_scale) && initial_scale > 0.0)) {
    throw InputError("initial scale " + ShortNumber(initial_scale) + " is not a positive number");
  }
  RefinementResult result;
  if (stations.size() < 3) {
    result.message = "refinement needs at least 3 stations";
    return result;
  }
  const bool timed = !options.station_times_s.empty();
  if (timed && options.station_times_s.size() != stations.size()) {
    throw InputError(std::to_string(options.station_times_s.size()) + " station times for " +
                     std::to_string(stations.size()) + " stations");
  }
  for (const double tau : options.station_times_s) {
    if (!std::isfinite(tau)) throw InputError("a station time is not finite");
  }
  if (options.estimate_drift && !timed) {
    throw InputError("estimate_drift needs the stations' times (station_times_s)");
  }
  const Times times = timed ? options.station_times_s : Times(stations.size(), 0.0);
  const std::vector<int> active = ActiveParameters(options.estimate_scale, options.estimate_drift);
  const auto parameters = static_cast<double>(active.size());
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
                           : stations.size() >= 100 ? NoiseModel::kFullCovariance
                           : stations.size() >= 10  ? NoiseModel::kCameraAndRobot
                                                    : NoiseModel::kDiagonal;

  const bool known = options.known_noise_covariance.has_value();
  const bool robot_known = known && (options.known_robot_noise.translation_m > 0.0 ||
                                     options.known_robot_noise.rotation_rad > 0.0);
  const bool robot_estimated = !known && model == NoiseModel::kCameraAndRobot;
  const RefinementPrior* prior =
      options.prior && !options.prior->empty() ? &*options.prior : nullptr;
  // The residuals and, where the robot's noise is modelled, each station's RobotNoiseMap, at
  // the current state.
  std::vector<Vector6d> residuals(stations.size());
  std::vector<Matrix6d> maps;
  const auto compute_residuals = [&] {
    for (size_t i = 0; i < stations.size(); ++i)
      residuals[i] = Residual(stations[i], state, times[i], nullptr);
    if (robot_known || robot_estimated) {
      maps.clear();
      for (size_t i = 0; i < stations.size(); ++i) {
        maps.push_back(RobotNoiseMapAt(stations[i], AtTime(state, times[i])));
      }
    }
  };
  compute_residuals();
  Noise noise = known ? NoiseOf(*options.known_noise_covariance, options.known_robot_noise)
                      : Noise{EstimateNoise(residuals, parameters, NoiseModel::kTwoVariances)};
  NormalMatrix H;
  ParameterVector g;
  JacobianRow J;
  // Known noise needs one round, or a few when the robot's part moves with the state (the
  // lever arms of RobotNoiseMap).
  const int rounds =
      known ? (robot_known ? 3 : 1) : std::max(1, options.noise_estimation_rounds);
  bool converged = false;
  Informations information;
  // With a prior: the stations' own information at the last Gauss-Newton step.
  NormalMatrix stations_information = NormalMatrix::Zero();
  for (int round = 0; round < rounds; ++round) {
    information = InformationsOf(maps, stations.size(), noise);
    double cost = Cost(stations, times, state, information, prior);
    converged = false;
    for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
      ++result.iterations;
      H.setZero();
      g.setZero();
      for (size_t i = 0; i < stations.size(); ++i) {
        const Vector6d r = Residual(stations[i], state, times[i], &J);
        const Eigen::Matrix<double, kMaxParameters, 6> JtW = J.transpose() * information[i];
        H.noalias() += JtW.lazyProduct(J);
        g.noalias() += JtW * r;
      }
      if (prior != nullptr) {
        stations_information = H;
        H.topLeftCorner<kPriorParameters, kPriorParameters>() += prior->information;
        g.head<kPriorParameters>().noalias() +=
            prior->gradient +
            prior->information * Difference(state, PointOf(*prior)).head<kPriorParameters>();
      }
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(H(active, active));
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) break;
      ParameterVector delta = ParameterVector::Zero();
      delta(active) = -ldlt.solve(g(active));
      // Gauss-Newton with step halving: a step that raises the cost is shortened.
      State candidate = Update(state, delta);
      double candidate_cost = Cost(stations, times, candidate, information, prior);
      for (int halving = 0; halving < 10 && candidate_cost > cost; ++halving) {
        delta *= 0.5;
        candidate = Update(state, delta);
        candidate_cost = Cost(stations, times, candidate, information, prior);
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
    if (known) continue;
    const double fitted = FittedParameters(stations_information, prior, active);
    const Noise previous = noise;
    if (robot_estimated) {
      Noise start = noise;
      if (round == 0) start.camera = EstimateNoise(residuals, fitted, NoiseModel::kDiagonal);
      noise = EstimateCameraAndRobotNoise(residuals, maps, fitted, start);
    } else {
      noise.camera = EstimateNoise(residuals, fitted, model);
    }
    // Another round changes little once the noise estimate has settled.
    const double change =
        std::max(((noise.camera - previous.camera).diagonal().cwiseQuotient(
                      previous.camera.diagonal()))
                     .cwiseAbs()
                     .maxCoeff(),
                 std::abs(noise.robot_rotation - previous.robot_rotation) /
                     (previous.robot_rotation + 0.01 * noise.camera.diagonal().tail<3>().mean()));
    if (change < 0.01) break;
  }

  // Covariance from the Gauss-Newton information at the solution and the final noise estimate.
  // With the stations' times, the drift columns are filled whether or not the drift is estimated:
  // without it they give the score test of a fixed mount.
  information = InformationsOf(maps, stations.size(), noise);
  H.setZero();
  g.setZero();
  result.squared_mahalanobis.resize(stations.size());
  for (size_t i = 0; i < stations.size(); ++i) {
    Residual(stations[i], state, times[i], &J);
    const Eigen::Matrix<double, kMaxParameters, 6> JtW = J.transpose() * information[i];
    H.noalias() += JtW.lazyProduct(J);
    g.noalias() += JtW * residuals[i];
    result.squared_mahalanobis[i] = residuals[i].dot(information[i] * residuals[i]);
  }
  if (prior != nullptr) H += PriorInformation(*prior);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(H(active, active));
  if (eigen.eigenvalues()(0) <= 1e-12 * eigen.eigenvalues().maxCoeff()) {
    result.message = "the stations do not determine eMc and fMo (singular information matrix)";
    result.squared_mahalanobis.clear();
    return result;
  }
  const Eigen::MatrixXd covariance = eigen.eigenvectors() *
                                     eigen.eigenvalues().cwiseInverse().asDiagonal() *
                                     eigen.eigenvectors().transpose();
  if (!state.eMc.matrix().allFinite() || !state.fMo.matrix().allFinite() ||
      !std::isfinite(state.scale) || !covariance.allFinite()) {
    result.message = "numerical failure: the refinement reached a non-finite state";
    result.squared_mahalanobis.clear();
    return result;
  }
  result.converged = converged;
  if (!converged) result.message = "Gauss-Newton did not converge within the iteration limit";
  result.eMc = state.eMc;
  result.fMo = state.fMo;
  result.scale = state.scale;
  result.eMc_covariance = covariance.topLeftCorner<6, 6>();
  if (options.estimate_drift) {
    result.drift_rate = state.rate;
    result.drift_covariance = covariance.bottomRightCorner<6, 6>();
    result.drift_statistic = state.rate.dot(result.drift_covariance.ldlt().solve(state.rate));
  } else if (timed) {
    // Score (Lagrange multiplier) test of rate = 0: the drift gradient under the information
    // left once the fitted parameters have taken theirs (a Schur complement).
    const std::vector<int> drift = {kDrift,     kDrift + 1, kDrift + 2,
                                    kDrift + 3, kDrift + 4, kDrift + 5};
    const Eigen::MatrixXd cross = H(drift, active);
    const Matrix6d schur = H(drift, drift) - cross * covariance * cross.transpose();
    const Vector6d score = g(drift);
    const Eigen::LDLT<Matrix6d> ldlt(schur);
    if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
      result.drift_statistic = score.dot(ldlt.solve(score));
    }
  }
  result.noise_covariance = noise.camera;
  result.robot_noise.translation_m = std::sqrt(noise.robot_translation);
  result.robot_noise.rotation_rad = std::sqrt(noise.robot_rotation);
  result.residuals = residuals;
  return result;
}

}  // namespace eyeloop::calib
