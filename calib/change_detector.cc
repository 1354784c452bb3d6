#include "calib/change_detector.h"

#include "calib/refinement.h"
#include "core/input_error.h"
#include "core/rotation.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace eyeloop::calib {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix6x12d = Eigen::Matrix<double, 6, 12>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix18d = Eigen::Matrix<double, 18, 18>;
using Vector18d = Eigen::Matrix<double, 18, 1>;

void Validate(const ChangeDetectorOptions& options) {
  const auto require = [](bool condition, const std::string& message) {
    if (!condition) throw InputError("ChangeDetectorOptions: " + message);
  };
  require(options.min_stations_before >= 2, "min_stations_before must be >= 2");
  require(options.min_stations_after >= 2, "min_stations_after must be >= 2");
  require(options.capacity >= options.min_stations_before + options.min_stations_after,
          "capacity must be at least min_stations_before + min_stations_after");
  require(options.min_likelihood_ratio > 0.0, "min_likelihood_ratio must be > 0");
  require(options.min_single_station_sigmas > 0.0, "min_single_station_sigmas must be > 0");
  require(options.max_median_chi2_after > 0.0, "max_median_chi2_after must be > 0");
  require(options.min_translation_sigma_m > 0.0 && options.min_rotation_sigma_rad > 0.0,
          "the noise floors must be > 0");
  require(options.iterations >= 1, "iterations must be >= 1");
  require(options.drift_allowance > 0.0 && std::isfinite(options.drift_allowance),
          "drift_allowance must be a positive number");
  require(options.max_timing_lag_s >= 0.0 && std::isfinite(options.max_timing_lag_s),
          "max_timing_lag_s must be a number >= 0");
  require(options.timing_explained_fraction > 0.0 && options.timing_explained_fraction <= 1.0,
          "timing_explained_fraction must be in (0, 1]");
}

// A rigid transform from a twist (v, w) as the fit perturbs poses: rotation exp([w]x),
// translation v (first order of the SE(3) exponential).
Eigen::Isometry3d Perturbation(const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = RotationExp(w);
  T.translation() = v;
  return T;
}

// One station's residual (refinement.h's definition) and its Jacobian with respect to
// (eMc's twist, fMo's twist): eMc -> eMc * exp(d_e) (camera frame), fMo -> fMo * exp(d_o)
// (target frame). The first six columns are also the regressor of a knock kappa.
struct Linearised {
  Vector6d residual;
  Matrix6x12d jacobian;
};

Linearised Linearise(const Station& station, const Eigen::Isometry3d& eMc,
                     const Eigen::Isometry3d& fMo) {
  const Eigen::Isometry3d predicted = eMc.inverse() * station.fMe.inverse() * fMo;
  Linearised out;
  out.residual.head<3>() = predicted.translation() - station.cMo.translation();
  out.residual.tail<3>() = RotationLog(predicted.linear() * station.cMo.linear().transpose());
  out.jacobian.setZero();
  out.jacobian.block<3, 3>(0, 0) = -Eigen::Matrix3d::Identity();
  out.jacobian.block<3, 3>(0, 3) = Skew(predicted.translation());
  out.jacobian.block<3, 3>(3, 3) = -Eigen::Matrix3d::Identity();
  out.jacobian.block<3, 3>(0, 6) = predicted.linear();
  out.jacobian.block<3, 3>(3, 9) = predicted.linear();
  return out;
}

// A small damping relative to the normal matrix, so that the directions a short window does not
// determine (eMc and fMo are confounded while the arm stands still) stay put.
template <int N>
void Damp(Eigen::Matrix<double, N, N>* normal) {
  const double level = std::max(normal->trace() / N, 1.0);
  normal->diagonal().array() += 1e-9 * level;
}

// sqrt(median(r^2) / 0.455) per axis: the standard deviation of Gaussian residuals, robust to a
// minority of outliers; floored.
using ResidualIterator = std::vector<Vector6d>::const_iterator;
Vector6d RobustSigmas(ResidualIterator begin, ResidualIterator end, const Vector6d& floor) {
  Vector6d sigma;
  std::vector<double> squares(static_cast<size_t>(end - begin));
  for (int axis = 0; axis < 6; ++axis) {
    for (size_t i = 0; i < squares.size(); ++i) squares[i] = begin[i](axis) * begin[i](axis);
    const auto middle = squares.begin() + static_cast<std::ptrdiff_t>(squares.size() / 2);
    std::nth_element(squares.begin(), middle, squares.end());
    sigma(axis) = std::max(std::sqrt(*middle / 0.455), floor(axis));
  }
  return sigma;
}

// Huber weights on whole stations: 1 within `kHuberSigmas` (Mahalanobis under `sigma`), less
// beyond, so that a few wrong poses (or the first images after a knock, before the new mount has
// enough of them) cannot pull a fit.
constexpr double kHuberSigmas = 5.0;
std::vector<double> StationWeights(const std::vector<Vector6d>& residuals, const Vector6d& sigma) {
  std::vector<double> weights(residuals.size(), 1.0);
  for (size_t i = 0; i < residuals.size(); ++i) {
    const double distance = residuals[i].cwiseQuotient(sigma).norm();
    if (distance > kHuberSigmas) weights[i] = kHuberSigmas / distance;
  }
  return weights;
}

struct Scan {
  int split = 0;  // stations before the change
  double ratio = 0.0;
  Vector18d solution = Vector18d::Zero();  // (theta, kappa) at `split`
};

// The best split under the weights 1 / sigma^2: the likelihood ratio of H1_k against H0,
// linearised at the H0 fit, for every k with enough stations on both sides.
Scan ScanSplits(const std::vector<Linearised>& stations, const Vector6d& sigma,
                const std::vector<double>& station_weights, int min_before, int min_after) {
  const int n = static_cast<int>(stations.size());
  const Vector6d unit_weight = sigma.cwiseInverse().cwiseAbs2();
  // Suffix sums from station k on: B_k = sum J^T W K, C_k = sum K^T W K, h_k = sum K^T W r.
  std::vector<Eigen::Matrix<double, 12, 6>> B(n + 1, Eigen::Matrix<double, 12, 6>::Zero());
  std::vector<Matrix6d> C(n + 1, Matrix6d::Zero());
  std::vector<Vector6d> h(n + 1, Vector6d::Zero());
  Matrix12d A = Matrix12d::Zero();
  Vector12d g = Vector12d::Zero();
  for (int i = n - 1; i >= 0; --i) {
    const Vector6d weight = station_weights[static_cast<size_t>(i)] * unit_weight;
    const Matrix6x12d WJ = weight.asDiagonal() * stations[i].jacobian;
    const Eigen::Matrix<double, 6, 6> K = stations[i].jacobian.leftCols<6>();
    A += stations[i].jacobian.transpose() * WJ;
    g += WJ.transpose() * stations[i].residual;
    B[i] = B[i + 1] + WJ.transpose() * K;
    C[i] = C[i + 1] + K.transpose() * weight.asDiagonal() * K;
    h[i] = h[i + 1] + K.transpose() * (weight.asDiagonal() * stations[i].residual);
  }
  // A weak prior (0.1 rad, 0.1 m) on the shared eMc and fMo corrections: a window that does not
  // determine them (eMc and fMo are confounded while the arm barely moves) leaves them near the
  // fit instead of anywhere.
  A.diagonal().array() += 1.0 / (0.1 * 0.1);
  Damp(&A);
  const double no_change = g.dot(A.ldlt().solve(g));
  Scan best;
  // The stations before a split count by their weight: wrong poses do not make it long enough.
  double weight_before = 0.0;
  for (int i = 0; i < min_before; ++i) weight_before += station_weights[static_cast<size_t>(i)];
  for (int k = min_before; k + min_after <= n;
       weight_before += station_weights[static_cast<size_t>(k)], ++k) {
    if (weight_before < min_before - 0.5) continue;
    Matrix18d normal;
    normal << A, B[k], B[k].transpose(), C[k];
    Damp(&normal);
    Vector18d gradient;
    gradient << g, h[k];
    const Vector18d solution = normal.ldlt().solve(gradient);
    const double ratio = gradient.dot(solution) - no_change;
    if (ratio > best.ratio) {
      best.split = k;
      best.ratio = ratio;
      // The step that removes the residual: the fit's parameters are minus the solution.
      best.solution = -solution;
    }
  }
  return best;
}

// Whether a lag of the images against the robot's poses (at most max_lag_s) explains, to
// `fraction`, what the knock `kappa` found at `split` does to the stations after it (header
// comment), in sigmas (`sigma`). A lag moves station i by b_i lag, b_i the flange's twist over
// its last frame as an eMc perturbation, Ad(cMe) xi_i, through the station's Jacobian, as the
// knock moves it by a_i = J_i kappa; `fMe` and `times_s` are the stations' robot poses and times.
bool LagExplains(const std::vector<Linearised>& stations, const std::vector<Eigen::Isometry3d>& fMe,
                 const std::vector<double>& times_s, int split, const Eigen::Isometry3d& eMc,
                 const Vector6d& kappa, const Vector6d& sigma, double max_lag_s, double fraction) {
  const Matrix6d adjoint = Adjoint(eMc.inverse());
  const Vector6d weight = sigma.cwiseInverse().cwiseAbs2();
  double ab = 0.0, bb = 0.0, aa = 0.0;
  for (size_t i = static_cast<size_t>(std::max(split, 1)); i < stations.size(); ++i) {
    const double dt = times_s[i] - times_s[i - 1];
    if (!(dt > 0.0)) continue;
    const Eigen::Isometry3d step = fMe[i - 1].inverse() * fMe[i];
    Vector6d xi;
    xi << step.translation() / dt, RotationLog(step.linear()) / dt;
    const Eigen::Matrix<double, 6, 6> K = stations[i].jacobian.leftCols<6>();
    const Vector6d a = K * kappa;
    const Vector6d b = K * (adjoint * xi);
    ab += a.dot(weight.asDiagonal() * b);
    bb += b.dot(weight.asDiagonal() * b);
    aa += a.dot(weight.asDiagonal() * a);
  }
  if (!(bb > 0.0) || !(aa > 0.0)) return false;
  const double lag_s = ab / bb;
  const double left = aa - ab * ab / bb;  // sum |a_i - lag b_i|^2 at the best lag
  return std::abs(lag_s) <= max_lag_s && left <= (1.0 - fraction) * aa;
}

}  // namespace

ChangeDetector::ChangeDetector(const ChangeDetectorOptions& options)
    : options_((Validate(options), options)) {}

void ChangeDetector::Clear() {
  stations_.clear();
  eMc_.reset();
  last_test_ = ChangeTest{};
}

std::optional<DetectedChange> ChangeDetector::Add(const Station& station, std::int64_t index,
                                                  double time_s,
                                                  const Eigen::Isometry3d& reference_eMc,
                                                  const Vector6d& drift_rate) {
  stations_.push_back(Entry{station, index, time_s});
  if (static_cast<int>(stations_.size()) > options_.capacity) stations_.pop_front();
  last_test_ = ChangeTest{};
  if (static_cast<int>(stations_.size()) <
      options_.min_stations_before + options_.min_stations_after) {
    return std::nullopt;
  }
  // Each fit starts from the reference: a short window leaves some directions of eMc free, and
  // a fit warm-started from itself would let them wander.
  eMc_ = reference_eMc;
  FitNoChange();
  return Test(drift_rate);
}

void ChangeDetector::FitNoChange() {
  std::vector<Eigen::Isometry3d> targets;
  targets.reserve(stations_.size());
  for (const Entry& entry : stations_) {
    targets.push_back(entry.station.fMe * *eMc_ * entry.station.cMo);
  }
  fMo_ = ChordalMean(targets);
  Vector6d floor;
  floor.head<3>().setConstant(options_.min_translation_sigma_m);
  floor.tail<3>().setConstant(options_.min_rotation_sigma_rad);
  std::vector<Linearised> linearised(stations_.size());
  std::vector<Vector6d> residuals(stations_.size());
  for (int iteration = 0; iteration < options_.iterations; ++iteration) {
    for (size_t i = 0; i < stations_.size(); ++i) {
      linearised[i] = Linearise(stations_[i].station, *eMc_, fMo_);
      residuals[i] = linearised[i].residual;
    }
    // Reweighted least squares: the noise and the station weights from the last residuals.
    const Vector6d sigma = RobustSigmas(residuals.cbegin(), residuals.cend(), floor);
    const std::vector<double> weights = StationWeights(residuals, sigma);
    Matrix12d A = Matrix12d::Zero();
    Vector12d g = Vector12d::Zero();
    for (size_t i = 0; i < stations_.size(); ++i) {
      const Linearised& l = linearised[i];
      const Vector6d weight = weights[i] * sigma.cwiseInverse().cwiseAbs2();
      const Matrix6x12d WJ = weight.asDiagonal() * l.jacobian;
      A += l.jacobian.transpose() * WJ;
      g += WJ.transpose() * l.residual;
    }
    Damp(&A);
    const Vector12d step = -A.ldlt().solve(g);
    if (!step.allFinite()) return;
    *eMc_ = *eMc_ * Perturbation(step.segment<3>(0), step.segment<3>(3));
    fMo_ = fMo_ * Perturbation(step.segment<3>(6), step.segment<3>(9));
    if (step.norm() < 1e-10) break;
  }
}

std::optional<DetectedChange> ChangeDetector::Test(const Vector6d& drift_rate) {
  std::vector<Linearised> stations;
  stations.reserve(stations_.size());
  for (const Entry& entry : stations_) stations.push_back(Linearise(entry.station, *eMc_, fMo_));
  Vector6d floor;
  floor.head<3>().setConstant(options_.min_translation_sigma_m);
  floor.tail<3>().setConstant(options_.min_rotation_sigma_rad);
  std::vector<Vector6d> residuals(stations.size());
  for (size_t i = 0; i < stations.size(); ++i) residuals[i] = stations[i].residual;
  // Round 1 weighs by the no-change residuals (robust, so a short new segment barely inflates
  // them); round 2 by the residuals of the best change found.
  Vector6d sigma = RobustSigmas(residuals.cbegin(), residuals.cend(), floor);
  std::vector<double> weights = StationWeights(residuals, sigma);
  const int n = static_cast<int>(stations.size());
  Scan scan;
  // Every split with two stations after it competes, so that the first images of a new mount
  // are placed where they begin; the change is confirmed once min_stations_after of them agree.
  for (int round = 0; round < 2; ++round) {
    scan = ScanSplits(stations, sigma, weights, options_.min_stations_before, 2);
    for (size_t i = 0; i < stations.size(); ++i) {
      residuals[i] = stations[i].residual + stations[i].jacobian * scan.solution.head<12>();
      if (static_cast<int>(i) >= scan.split) {
        residuals[i] += stations[i].jacobian.leftCols<6>() * scan.solution.tail<6>();
      }
    }
    sigma = RobustSigmas(residuals.cbegin(), residuals.cend(), floor);
    weights = StationWeights(residuals, sigma);
  }
  last_test_.ran = true;
  last_test_.best_split = scan.split;
  last_test_.likelihood_ratio = scan.ratio;
  last_test_.translation_sigma_m = sigma.head<3>();
  last_test_.rotation_sigma_rad = sigma.tail<3>();
  // The stations after it count whole: the linearised fit of a large knock leaves them a few
  // sigmas (small weights) until the refit below, which judges them.
  if (scan.split == 0 || n - scan.split < options_.min_stations_after) return std::nullopt;
  const Vector6d kappa = scan.solution.tail<6>();
  // The noise may differ on the two sides (an AprilTag seen face-on has a far noisier rotation
  // than one seen at an angle): judged by the noisier side, a change of noise is no knock.
  const ResidualIterator from = residuals.cbegin();
  const ResidualIterator split = from + scan.split;
  const Vector6d noisier = sigma.cwiseMax(RobustSigmas(from, split, floor))
                               .cwiseMax(RobustSigmas(split, residuals.cend(), floor));
  const Vector6d moved = stations[static_cast<size_t>(scan.split)].jacobian.leftCols<6>() * kappa;
  last_test_.single_station_sigmas = moved.cwiseQuotient(noisier).norm();
  const double conservative_ratio =
      scan.ratio * sigma.cwiseQuotient(noisier).cwiseAbs2().minCoeff();
  if (conservative_ratio < options_.min_likelihood_ratio ||
      last_test_.single_station_sigmas < options_.min_single_station_sigmas) {
    return std::nullopt;
  }
  std::vector<Eigen::Isometry3d> robot_poses;
  std::vector<double> times_s;
  for (const Entry& entry : stations_) {
    robot_poses.push_back(entry.station.fMe);
    times_s.push_back(entry.time_s);
  }
  if (LagExplains(stations, robot_poses, times_s, scan.split, *eMc_, kappa, noisier,
                  options_.max_timing_lag_s, options_.timing_explained_fraction)) {
    return std::nullopt;  // the images' timing against the robot's, not a knock
  }
  const Vector12d theta = scan.solution.head<12>();
  const Eigen::Isometry3d eMc = *eMc_ * Perturbation(theta.segment<3>(0), theta.segment<3>(3));
  const Eigen::Isometry3d fMo = fMo_ * Perturbation(theta.segment<3>(6), theta.segment<3>(9));
  const double median_after =
      MedianChi2After(scan.split, eMc * Perturbation(kappa.head<3>(), kappa.tail<3>()), fMo, sigma);
  if (median_after > options_.max_median_chi2_after) return std::nullopt;
  if (!drift_rate.isZero()) {
    // What the drift moves the mount between the two sides' mean times, as a knock kappa would
    // (eMc * exp(kappa), camera frame: the drift's e-frame rates turned by cRe), and so the
    // first image after the split: a knock no larger, in sigmas, is the drift.
    double before_s = 0.0, after_s = 0.0;
    for (int i = 0; i < n; ++i) (i < scan.split ? before_s : after_s) += stations_[i].time_s;
    const double lever_s = after_s / (n - scan.split) - before_s / scan.split;
    const Eigen::Matrix3d cRe = eMc_->linear().transpose();
    Vector6d drift_kappa;
    drift_kappa << cRe * drift_rate.head<3>(), cRe * drift_rate.tail<3>();
    drift_kappa *= lever_s;
    const Vector6d drift_moved =
        stations[static_cast<size_t>(scan.split)].jacobian.leftCols<6>() * drift_kappa;
    if (last_test_.single_station_sigmas <=
        options_.drift_allowance * drift_moved.cwiseQuotient(noisier).norm()) {
      return std::nullopt;  // the drift the updater models, not a knock
    }
  }
  const Entry& first = stations_[static_cast<size_t>(scan.split)];
  DetectedChange change;
  change.first_index = first.index;
  change.first_time_s = first.time_s;
  change.detected_time_s = stations_.back().time_s;
  change.stations_after = static_cast<int>(stations_.size()) - scan.split;
  change.likelihood_ratio = scan.ratio;
  change.rotation_rad = kappa.tail<3>();
  stations_.erase(stations_.begin(), stations_.begin() + scan.split);
  eMc_.reset();
  return change;
}

double ChangeDetector::MedianChi2After(int split, Eigen::Isometry3d eMc_after,
                                       const Eigen::Isometry3d& fMo, const Vector6d& sigma) const {
  const Vector6d weight = sigma.cwiseInverse().cwiseAbs2();
  for (int iteration = 0; iteration < options_.iterations; ++iteration) {
    Matrix6d A = Matrix6d::Zero();
    Vector6d g = Vector6d::Zero();
    for (size_t i = static_cast<size_t>(split); i < stations_.size(); ++i) {
      const Linearised l = Linearise(stations_[i].station, eMc_after, fMo);
      const Matrix6d K = l.jacobian.leftCols<6>();
      A += K.transpose() * weight.asDiagonal() * K;
      g += K.transpose() * (weight.asDiagonal() * l.residual);
    }
    Damp(&A);
    const Vector6d step = -A.ldlt().solve(g);
    if (!step.allFinite()) break;
    eMc_after = eMc_after * Perturbation(step.head<3>(), step.tail<3>());
  }
  std::vector<double> chi2;
  for (size_t i = static_cast<size_t>(split); i < stations_.size(); ++i) {
    const Vector6d r = Linearise(stations_[i].station, eMc_after, fMo).residual;
    chi2.push_back(r.cwiseQuotient(sigma).squaredNorm());
  }
  const auto middle = chi2.begin() + static_cast<std::ptrdiff_t>(chi2.size() / 2);
  std::nth_element(chi2.begin(), middle, chi2.end());
  return *middle;
}

}  // namespace eyeloop::calib
