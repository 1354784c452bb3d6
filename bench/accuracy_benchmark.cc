// Accuracy of eyeloop's hand-eye methods against the peers (OpenCV's five, ViSP) and against the
// maximum-likelihood estimate that knows the true noise. Writes one CSV per experiment into the
// folder given as the only argument, and prints the targets' verdicts.
//
//   bench_accuracy <csv-folder> [--quick] [--trials N] [--only EXPERIMENT]
//
// Part (a), the simulations of Andreff, Espiau and Horaud (RR-3507, 3.5), error measures of 3.4:
//   a random hand-eye transform X = cMe (roll-pitch-yaw angles ~ N(0, 1 rad), translation
//   coefficients ~ N(0, 0.1 m)), robot motions B drawn directly, camera motions A = X B X^-1,
//   then the camera motions noised as RR-3507 does:
//     t~_A = t_A + noise * |t_A| * n,  n ~ N(0, I3);   alpha~ = alpha (1 + noise * r),  r ~ N(0, 1)
//   for each of A's roll, pitch and yaw angles. Errors: ||q_est - q_true|| of sign-aligned unit
//   quaternions and ||t_est - t_true|| / ||t_true|| of X's translation, as RMS over the trials.
//   Experiments: 2 general motions (large amplitude), 2 small motions, noise 0 to 0.2; then 2 to
//   15 small pure rotations of the robot at noise 0.01. 100 draws per point.
//   The linear method runs on the motions themselves, with its observability verdict ("linear")
//   and without it ("linear-always", determinacy_factor 0: RR-3507's method as it always
//   answers); the pipeline and the peers, which take
//   stations, get the stations of the motion chain fMe_0 = I, fMe_k+1 = fMe_k B_k and
//   cMo_k+1 = inv(A~_k) cMo_k, whose consecutive motions are exactly the noisy motions.
//
// Part (b), realistic absolute stations (sim::SimulateStations), over many seeded trials: median
//   rotation (deg) and translation (mm) errors of eMc for eyeloop's pipeline, its linear start,
//   each peer, and the known-noise maximum-likelihood estimate on the clean stations
//   (RefineMaximumLikelihood with known_noise_covariance = the simulator's camera noise, in the
//   units of the measured translations),
//   started at the truth ("oracle") and at the pipeline's answer ("oracle-from-ours"); with
//   robot noise the oracle knows the robot's levels too (RefinementOptions::known_robot_noise).
//   "oracle-isotropic" knows the noise levels but not their shape: one translation and one
//   rotation variance, the means of the true ones.
//   With an unknown common scale (sim scale 2, ScaleModel::kCommon) the peers, which have no
//   scale model, run on the stations as reported and again at the true scale
//   ("<peer>@true-scale"), a comparison that favours them.
//
// A failure (a verdict short of what is measured: no rotation, or no full translation) counts
// as an infinite error in medians and percentiles and is left out of RR-3507's RMS; the CSVs
// count failures.
#include "calib/handeye_estimate.h"
#include "calib/kronecker.h"
#include "calib/pipeline.h"
#include "calib/refinement.h"
#include "calib/station.h"
#include "core/random_draws.h"
#include "peers/peer_methods.h"
#include "sim/station_simulator.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace {

using eyeloop::DrawVector3;
using eyeloop::calib::HandEyeEstimate;
using eyeloop::calib::Motion;
using eyeloop::calib::Station;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kDegreesPerRadian = 180.0 / M_PI;

// ---------------------------------------------------------------------------------------------
// Geometry helpers.

Eigen::Isometry3d Pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = R;
  pose.translation() = t;
  return pose;
}

// Roll-pitch-yaw (ViSP's vpRxyzVector order of application): R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d FromRollPitchYaw(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy(2), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy(1), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy(0), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The inverse of FromRollPitchYaw, pitch in [-pi/2, pi/2].
Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& R) {
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)),
                         std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2))),
                         std::atan2(R(1, 0), R(0, 0)));
}

double RotationAngle(const Eigen::Matrix3d& estimated, const Eigen::Matrix3d& truth) {
  return Eigen::AngleAxisd(estimated.transpose() * truth).angle();
}

// RR-3507's 3.4 rotation error ||q_est - q_true||, the quaternions' signs aligned (q and -q are
// the same rotation). ||q_est - q_true||^2 = 2 - 2 cos(alpha / 2): RR-3507's Table 3.2.
double QuaternionError(const Eigen::Matrix3d& estimated, const Eigen::Matrix3d& truth) {
  const Eigen::Quaterniond q_est(estimated), q_true(truth);
  const double sign = q_est.dot(q_true) < 0.0 ? -1.0 : 1.0;
  return (q_est.coeffs() - sign * q_true.coeffs()).norm();
}

// ---------------------------------------------------------------------------------------------
// Statistics.

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return kInfinity;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(values.size() - 1, below + 1);
  if (std::isinf(values[above]) || std::isinf(values[below])) {
    return position - below < 0.5 ? values[below] : values[above];
  }
  return values[below] + (position - below) * (values[above] - values[below]);
}

double Median(const std::vector<double>& values) { return Quantile(values, 0.5); }

// RMS of the finite values (failures are counted apart).
double RootMeanSquare(const std::vector<double>& values) {
  double sum = 0.0;
  int count = 0;
  for (double v : values) {
    if (std::isfinite(v)) {
      sum += v * v;
      ++count;
    }
  }
  return count == 0 ? kInfinity : std::sqrt(sum / count);
}

int Failures(const std::vector<double>& values) {
  return static_cast<int>(
      std::count_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }));
}

std::string Number(double value) {
  if (std::isinf(value)) return "inf";
  if (std::isnan(value)) return "nan";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// ---------------------------------------------------------------------------------------------
// The methods, under one name each.

struct Method {
  std::string name;
  // Takes the stations and, for RR-3507's experiments, the motions they were built from.
  std::function<HandEyeEstimate(const std::vector<Station>&, const std::vector<Motion>&)> solve;
};

std::vector<Method> SeedMethods() {
  std::vector<Method> methods;
  methods.push_back({"linear", [](const std::vector<Station>&, const std::vector<Motion>& motions) {
                       return eyeloop::calib::SolveLinear(motions);
                     }});
  // The same without the observability verdict (every direction counts as determined): the
  // RR-3507's method as its figures show it, always answering.
  methods.push_back(
      {"linear-always", [](const std::vector<Station>&, const std::vector<Motion>& motions) {
         eyeloop::calib::LinearOptions options;
         options.determinacy_factor = 0.0;
         return eyeloop::calib::SolveLinear(motions, options);
       }});
  methods.push_back(
      {"eyeloop", [](const std::vector<Station>& stations, const std::vector<Motion>&) {
         return eyeloop::calib::Calibrate(stations);
       }});
  for (eyeloop::peers::PeerMethod peer : eyeloop::peers::AllPeerMethods()) {
    methods.push_back({eyeloop::peers::ToString(peer),
                       [peer](const std::vector<Station>& stations, const std::vector<Motion>&) {
                         return eyeloop::peers::CalibrateWithPeer(stations, peer);
                       }});
  }
  return methods;
}

// ---------------------------------------------------------------------------------------------
// Part (a): RR-3507's simulations.

struct SeedMotionLaw {
  double angle_sigma_rad;      // each of roll, pitch, yaw ~ N(0, sigma)
  double translation_sigma_m;  // each coefficient ~ N(0, sigma); 0 for pure rotations
};

constexpr SeedMotionLaw kLargeMotions{0.5, 0.2};
constexpr SeedMotionLaw kSmallMotions{0.05, 0.02};
constexpr SeedMotionLaw kSmallPureRotations{0.05, 0.0};
constexpr double kHandEyeAngleSigmaRad = 1.0;
constexpr double kHandEyeTranslationSigmaM = 0.1;

struct SeedDraw {
  Eigen::Isometry3d cMe;             // RR-3507's X
  std::vector<Motion> true_motions;  // A = X B X^-1
};

SeedDraw DrawSeedProblem(int motion_count, const SeedMotionLaw& law, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  SeedDraw draw;
  const Eigen::Vector3d hand_eye_rpy = kHandEyeAngleSigmaRad * DrawVector3(normal, rng);
  draw.cMe =
      Pose(FromRollPitchYaw(hand_eye_rpy), kHandEyeTranslationSigmaM * DrawVector3(normal, rng));
  for (int k = 0; k < motion_count; ++k) {
    Motion motion;
    const Eigen::Vector3d rpy = law.angle_sigma_rad * DrawVector3(normal, rng);
    motion.B = Pose(FromRollPitchYaw(rpy), law.translation_sigma_m * DrawVector3(normal, rng));
    motion.A = draw.cMe * motion.B * draw.cMe.inverse();
    motion.from = k;
    motion.to = k + 1;
    draw.true_motions.push_back(motion);
  }
  return draw;
}

// RR-3507's noise on the camera motions (3.5.1).
std::vector<Motion> NoisedCameraMotions(const std::vector<Motion>& motions, double noise,
                                        std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Motion> noisy = motions;
  for (Motion& motion : noisy) {
    Eigen::Vector3d rpy = RollPitchYaw(motion.A.linear());
    for (int k = 0; k < 3; ++k) rpy(k) *= 1.0 + noise * normal(rng);
    const Eigen::Vector3d t = motion.A.translation();
    const Eigen::Vector3d n = DrawVector3(normal, rng);
    motion.A = Pose(FromRollPitchYaw(rpy), t + noise * t.norm() * n);
  }
  return noisy;
}

// Stations whose consecutive motions are `motions`: B_k = inv(fMe_k) fMe_k+1 and
// A_k = cMo_k inv(cMo_k+1). The first target pose is a plausible one, 0.5 m in front.
std::vector<Station> StationsOfMotionChain(const std::vector<Motion>& motions) {
  std::vector<Station> stations(1);
  stations[0].fMe = Eigen::Isometry3d::Identity();
  stations[0].cMo = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, 0.5));
  for (const Motion& motion : motions) {
    Station next;
    next.fMe = stations.back().fMe * motion.B;
    next.cMo = motion.A.inverse() * stations.back().cMo;
    stations.push_back(next);
  }
  return stations;
}

struct SeedErrors {
  std::vector<double> quaternion, rotation_deg, translation_relative;
  double seconds = 0.0;
};

void AddSeedError(const HandEyeEstimate& estimate, const Eigen::Isometry3d& true_cMe,
                  double seconds, SeedErrors* errors) {
  errors->seconds += seconds;
  if (!estimate.IsRotationUsable()) {
    errors->quaternion.push_back(kInfinity);
    errors->rotation_deg.push_back(kInfinity);
  } else {
    const Eigen::Matrix3d cRe = estimate.eMc.linear().transpose();
    errors->quaternion.push_back(QuaternionError(cRe, true_cMe.linear()));
    errors->rotation_deg.push_back(kDegreesPerRadian * RotationAngle(cRe, true_cMe.linear()));
  }
  if (!estimate.IsTranslationUsable()) {
    errors->translation_relative.push_back(kInfinity);
  } else {
    const Eigen::Vector3d ctE = estimate.eMc.inverse().translation();
    errors->translation_relative.push_back((ctE - true_cMe.translation()).norm() /
                                           true_cMe.translation().norm());
  }
}

const char* kSeedHeader =
    "experiment,x,method,trials,rotation_failures,translation_failures,rms_quaternion_error,"
    "rms_rotation_deg,median_rotation_deg,rms_translation_relative,median_translation_relative,"
    "mean_time_us\n";

void WriteSeedRow(std::ofstream& csv, const std::string& experiment, double x,
                  const std::string& method, const SeedErrors& errors) {
  const int trials = static_cast<int>(errors.quaternion.size());
  csv << experiment << ',' << Number(x) << ',' << method << ',' << trials << ','
      << Failures(errors.quaternion) << ',' << Failures(errors.translation_relative) << ','
      << Number(RootMeanSquare(errors.quaternion)) << ','
      << Number(RootMeanSquare(errors.rotation_deg)) << ',' << Number(Median(errors.rotation_deg))
      << ',' << Number(RootMeanSquare(errors.translation_relative)) << ','
      << Number(Median(errors.translation_relative)) << ','
      << Number(1e6 * errors.seconds / std::max(trials, 1)) << '\n';
}

// 2 motions, noise from 0 to 0.2: the same draw (X and motions) for every noise level, as the
// seed does ("pour chaque choix, nous avons bruité ... avec des bruit variant de 0 à 0.2").
void RunSeedNoiseExperiment(const std::string& folder, const std::string& experiment,
                            const SeedMotionLaw& law, int draws, std::uint32_t seed) {
  const std::vector<double> noises = {0.0,  0.02, 0.04, 0.06, 0.08, 0.1,
                                      0.12, 0.14, 0.16, 0.18, 0.2};
  const std::vector<Method> methods = SeedMethods();
  std::map<std::pair<double, std::string>, SeedErrors> errors;
  std::mt19937 rng(seed);
  for (int draw_index = 0; draw_index < draws; ++draw_index) {
    const SeedDraw draw = DrawSeedProblem(2, law, rng);
    for (double noise : noises) {
      const std::vector<Motion> motions = NoisedCameraMotions(draw.true_motions, noise, rng);
      const std::vector<Station> stations = StationsOfMotionChain(motions);
      for (const Method& method : methods) {
        const auto start = std::chrono::steady_clock::now();
        const HandEyeEstimate estimate = method.solve(stations, motions);
        AddSeedError(estimate, draw.cMe, SecondsSince(start), &errors[{noise, method.name}]);
      }
    }
  }
  std::ofstream csv(folder + "/" + experiment + ".csv");
  csv << kSeedHeader;
  for (double noise : noises) {
    for (const Method& method : methods) {
      WriteSeedRow(csv, experiment, noise, method.name, errors[{noise, method.name}]);
    }
  }
}

// 2 to 15 small pure rotations of the robot, noise 0.01, a new draw for every point.
void RunSeedMotionCountExperiment(const std::string& folder, const std::string& experiment,
                                  int draws, std::uint32_t seed) {
  constexpr double kNoise = 0.01;
  const std::vector<Method> methods = SeedMethods();
  std::ofstream csv(folder + "/" + experiment + ".csv");
  csv << kSeedHeader;
  std::mt19937 rng(seed);
  for (int motion_count = 2; motion_count <= 15; ++motion_count) {
    std::map<std::string, SeedErrors> errors;
    for (int draw_index = 0; draw_index < draws; ++draw_index) {
      const SeedDraw draw = DrawSeedProblem(motion_count, kSmallPureRotations, rng);
      const std::vector<Motion> motions = NoisedCameraMotions(draw.true_motions, kNoise, rng);
      const std::vector<Station> stations = StationsOfMotionChain(motions);
      for (const Method& method : methods) {
        const auto start = std::chrono::steady_clock::now();
        const HandEyeEstimate estimate = method.solve(stations, motions);
        AddSeedError(estimate, draw.cMe, SecondsSince(start), &errors[method.name]);
      }
    }
    for (const Method& method : methods) {
      WriteSeedRow(csv, experiment, motion_count, method.name, errors[method.name]);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Part (b): realistic stations.

struct Scenario {
  std::string experiment;  // CSV name
  std::string label;       // e.g. "large", "outliers 25%"
  double parameter;        // the experiment's x value
  eyeloop::sim::StationSimulationOptions simulation;
  bool unknown_scale = false;
  double trial_share = 1.0;  // of the run's trial count (ViSP's N^2 cost at large N)
};

struct RealisticErrors {
  std::vector<double> rotation_deg, translation_mm, scale_error_percent;
  double seconds = 0.0;
};

void AddRealisticError(const HandEyeEstimate& estimate,
                       const eyeloop::sim::SimulatedStations& truth, double true_scale,
                       bool unknown_scale, double seconds, RealisticErrors* errors) {
  errors->seconds += seconds;
  errors->rotation_deg.push_back(estimate.IsRotationUsable()
                                     ? kDegreesPerRadian *
                                           RotationAngle(estimate.eMc.linear(), truth.eMc.linear())
                                     : kInfinity);
  errors->translation_mm.push_back(
      estimate.IsTranslationUsable()
          ? 1e3 * (estimate.eMc.translation() - truth.eMc.translation()).norm()
          : kInfinity);
  if (unknown_scale) {
    errors->scale_error_percent.push_back(estimate.IsTranslationUsable() && estimate.scale
                                              ? 100.0 * std::abs(*estimate.scale - true_scale) /
                                                    true_scale
                                              : kInfinity);
  }
}

HandEyeEstimate FromRefinement(const eyeloop::calib::RefinementResult& refined,
                               const std::string& name, bool unknown_scale) {
  HandEyeEstimate estimate;
  estimate.method = name;
  if (!refined.converged) {
    estimate.message = refined.message;
    return estimate;
  }
  estimate.observability = eyeloop::calib::Observability::kFull;
  estimate.eMc = refined.eMc;
  estimate.fMo = refined.fMo;
  estimate.has_fMo = true;
  if (unknown_scale) estimate.scale = refined.scale;
  return estimate;
}

std::vector<Station> Metric(std::vector<Station> stations, double scale) {
  for (Station& station : stations) station.cMo.translation() *= scale;
  return stations;
}

std::vector<Station> WithoutOutliers(const eyeloop::sim::SimulatedStations& simulated) {
  std::vector<Station> clean;
  for (size_t i = 0; i < simulated.stations.size(); ++i) {
    if (!std::binary_search(simulated.outliers.begin(), simulated.outliers.end(),
                            static_cast<int>(i))) {
      clean.push_back(simulated.stations[i]);
    }
  }
  return clean;
}

const char* const kTrueScaleSuffix = "@true-scale";

std::vector<std::string> PeerNames(const std::string& suffix) {
  std::vector<std::string> names;
  for (eyeloop::peers::PeerMethod peer : eyeloop::peers::AllPeerMethods()) {
    names.push_back(eyeloop::peers::ToString(peer) + suffix);
  }
  return names;
}

std::vector<std::string> RealisticMethodNames(bool unknown_scale) {
  std::vector<std::string> names = {"eyeloop", "linear"};
  for (const std::string& peer : PeerNames("")) names.push_back(peer);
  if (unknown_scale) {
    for (const std::string& peer : PeerNames(kTrueScaleSuffix)) names.push_back(peer);
  }
  names.push_back("oracle");
  names.push_back("oracle-from-ours");
  names.push_back("oracle-isotropic");
  return names;
}

std::map<std::string, RealisticErrors> RunScenario(const Scenario& scenario, int trials,
                                                   std::uint32_t first_seed) {
  std::map<std::string, RealisticErrors> errors;
  eyeloop::calib::PipelineOptions pipeline;
  eyeloop::calib::LinearOptions linear;
  if (scenario.unknown_scale) {
    pipeline.scale = eyeloop::calib::ScaleModel::kCommon;
    linear.scale = eyeloop::calib::ScaleModel::kCommon;
  }
  const double true_scale = scenario.simulation.scale;
  const bool unknown_scale = scenario.unknown_scale;
  for (int trial = 0; trial < trials; ++trial) {
    eyeloop::sim::StationSimulationOptions options = scenario.simulation;
    options.seed = first_seed + static_cast<std::uint32_t>(trial);
    const eyeloop::sim::SimulatedStations simulated = eyeloop::sim::SimulateStations(options);
    const std::vector<Station>& stations = simulated.stations;

    auto start = std::chrono::steady_clock::now();
    const HandEyeEstimate ours = eyeloop::calib::Calibrate(stations, pipeline);
    AddRealisticError(ours, simulated, true_scale, unknown_scale, SecondsSince(start),
                      &errors["eyeloop"]);

    start = std::chrono::steady_clock::now();
    const HandEyeEstimate linear_estimate = eyeloop::calib::SolveLinear(stations, linear);
    AddRealisticError(linear_estimate, simulated, true_scale, unknown_scale, SecondsSince(start),
                      &errors["linear"]);

    // The peers have no scale model: they get the stations as reported and, with an unknown
    // scale, also at the true scale (named <peer>@true-scale), which favours them.
    for (eyeloop::peers::PeerMethod peer : eyeloop::peers::AllPeerMethods()) {
      start = std::chrono::steady_clock::now();
      const HandEyeEstimate estimate = eyeloop::peers::CalibrateWithPeer(stations, peer);
      AddRealisticError(estimate, simulated, true_scale, false, SecondsSince(start),
                        &errors[eyeloop::peers::ToString(peer)]);
    }
    if (unknown_scale) {
      const std::vector<Station> metric = Metric(stations, true_scale);
      for (eyeloop::peers::PeerMethod peer : eyeloop::peers::AllPeerMethods()) {
        start = std::chrono::steady_clock::now();
        const HandEyeEstimate estimate = eyeloop::peers::CalibrateWithPeer(metric, peer);
        AddRealisticError(estimate, simulated, true_scale, false, SecondsSince(start),
                          &errors[eyeloop::peers::ToString(peer) + kTrueScaleSuffix]);
      }
    }

    // The estimate that knows the true camera noise, on the clean stations.
    // The simulator's covariance is metric; the refinement wants it in the units of the
    // measured camera translations, which are the metric ones divided by the scale.
    eyeloop::calib::RefinementOptions known;
    Eigen::Matrix<double, 6, 6> covariance = simulated.camera_noise_covariance;
    covariance.topRows<3>() /= true_scale;
    covariance.leftCols<3>() /= true_scale;
    known.known_noise_covariance = covariance;
    known.known_robot_noise = {options.robot_translation_noise_m, options.robot_rotation_noise_rad};
    known.estimate_scale = unknown_scale;
    const std::vector<Station> clean = WithoutOutliers(simulated);
    // A refinement with known noise on the clean stations, timed and scored as `name`.
    const auto add_known_noise_estimate = [&](const std::string& name,
                                              const eyeloop::calib::RefinementOptions& noise,
                                              const Eigen::Isometry3d& start_eMc,
                                              double start_scale) {
      const auto begin = std::chrono::steady_clock::now();
      const HandEyeEstimate estimate = FromRefinement(
          eyeloop::calib::RefineMaximumLikelihood(clean, start_eMc, start_scale, noise), name,
          unknown_scale);
      AddRealisticError(estimate, simulated, true_scale, unknown_scale, SecondsSince(begin),
                        &errors[name]);
    };
    add_known_noise_estimate("oracle", known, simulated.eMc, unknown_scale ? true_scale : 1.0);
    if (ours.IsTranslationUsable()) {
      add_known_noise_estimate("oracle-from-ours", known, ours.eMc, ours.scale.value_or(1.0));
    } else {
      AddRealisticError(HandEyeEstimate{}, simulated, true_scale, unknown_scale, 0.0,
                        &errors["oracle-from-ours"]);
    }

    // The estimate that knows the true noise levels but not their shape: one translation and
    // one rotation variance, the true ones' means, so no depth noise.
    eyeloop::calib::RefinementOptions isotropic = known;
    Eigen::Matrix<double, 6, 6> levels = Eigen::Matrix<double, 6, 6>::Zero();
    levels.diagonal().head<3>().setConstant(covariance.diagonal().head<3>().mean());
    levels.diagonal().tail<3>().setConstant(covariance.diagonal().tail<3>().mean());
    isotropic.known_noise_covariance = levels;
    add_known_noise_estimate("oracle-isotropic", isotropic, simulated.eMc,
                             unknown_scale ? true_scale : 1.0);
  }
  return errors;
}

const char* kRealisticHeader =
    "experiment,scenario,parameter,stations,outlier_fraction,method,trials,rotation_failures,"
    "translation_failures,median_rotation_deg,median_translation_mm,p90_rotation_deg,"
    "p90_translation_mm,median_scale_error_percent,p90_scale_error_percent,max_scale_error_percent,"
    "mean_time_us\n";

// One verdict line of the targets table. The ratios carry a 95% interval from a paired
// bootstrap over the trials (the methods ran on the same stations), so that a miss by a hair
// can be told from a real one. The best peer is picked after the fact, which flatters it a
// little: the interval does not count that choice.
struct Verdict {
  std::string scenario;
  int stations;
  std::string measure;  // "rotation", "translation" or "scale"
  double ours, best_peer, oracle;
  std::string best_peer_name;
  double peer_factor;    // the target: ours <= peer_factor * best peer
  double oracle_factor;  // the target: ours <= oracle_factor * oracle (scale: error <= 1 %)
  double peer_ratio, peer_ratio_low, peer_ratio_high;
  double oracle_ratio, oracle_ratio_low, oracle_ratio_high;
};

std::vector<Verdict> verdicts;

// The 2.5% and 97.5% quantiles of median(a) / median(b) over paired bootstrap resamples.
std::pair<double, double> BootstrapMedianRatio(const std::vector<double>& a,
                                               const std::vector<double>& b) {
  constexpr int kResamples = 1000;
  std::mt19937 rng(12345);
  std::uniform_int_distribution<size_t> pick(0, a.size() - 1);
  std::vector<double> ratios, resample_a(a.size()), resample_b(b.size());
  for (int r = 0; r < kResamples; ++r) {
    for (size_t i = 0; i < a.size(); ++i) {
      const size_t k = pick(rng);
      resample_a[i] = a[k];
      resample_b[i] = b[k];
    }
    const double numerator = Median(resample_a), denominator = Median(resample_b);
    ratios.push_back(std::isinf(numerator) ? kInfinity : numerator / denominator);
  }
  return {Quantile(ratios, 0.025), Quantile(ratios, 0.975)};
}

void RecordVerdicts(const Scenario& scenario,
                    const std::map<std::string, RealisticErrors>& errors) {
  const bool with_outliers = scenario.simulation.outlier_fraction > 0.0;
  std::vector<std::string> peer_suffixes = {""};
  if (scenario.unknown_scale) peer_suffixes.push_back(kTrueScaleSuffix);
  for (const std::string& suffix : peer_suffixes) {
    for (const std::string measure : {"rotation", "translation"}) {
      const auto samples = [&](const std::string& method) -> const std::vector<double>& {
        const RealisticErrors& e = errors.at(method);
        return measure == "rotation" ? e.rotation_deg : e.translation_mm;
      };
      Verdict v;
      v.scenario = scenario.label + (suffix.empty() ? "" : " (peers at true scale)");
      v.stations = scenario.simulation.station_count;
      v.measure = measure;
      v.ours = Median(samples("eyeloop"));
      v.oracle = Median(samples("oracle"));
      v.best_peer = kInfinity;
      for (const std::string& peer : PeerNames(suffix)) {
        const double value = Median(samples(peer));
        if (value < v.best_peer) {
          v.best_peer = value;
          v.best_peer_name = peer;
        }
      }
      v.peer_factor = 1.0;
      v.oracle_factor = with_outliers ? 1.5 : 1.1;
      v.peer_ratio = v.ours / v.best_peer;
      std::tie(v.peer_ratio_low, v.peer_ratio_high) =
          BootstrapMedianRatio(samples("eyeloop"), samples(v.best_peer_name));
      v.oracle_ratio = v.ours / v.oracle;
      std::tie(v.oracle_ratio_low, v.oracle_ratio_high) =
          BootstrapMedianRatio(samples("eyeloop"), samples("oracle"));
      verdicts.push_back(v);
    }
  }
  if (scenario.unknown_scale) {
    Verdict v;
    v.scenario = scenario.label;
    v.stations = scenario.simulation.station_count;
    v.measure = "scale";
    v.ours = Median(errors.at("eyeloop").scale_error_percent);
    v.oracle = Median(errors.at("oracle").scale_error_percent);
    v.best_peer = kInfinity;
    v.best_peer_name = "-";
    v.peer_factor = kInfinity;
    v.oracle_factor = 1.0;
    v.peer_ratio = v.peer_ratio_low = v.peer_ratio_high = 0.0;
    v.oracle_ratio = v.ours / v.oracle;
    std::tie(v.oracle_ratio_low, v.oracle_ratio_high) = BootstrapMedianRatio(
        errors.at("eyeloop").scale_error_percent, errors.at("oracle").scale_error_percent);
    verdicts.push_back(v);
  }
}

// "met", "MISSED" (the whole interval beyond the limit) or "missed within noise".
std::string Status(double value, double low, double limit) {
  if (value <= limit) return "met";
  return low <= limit ? "missed within noise" : "MISSED";
}

std::string only_experiment;  // --only: the one realistic experiment to run, if set

void RunRealisticExperiment(const std::string& folder, const std::string& experiment,
                            const std::vector<Scenario>& scenarios, int trials) {
  if (!only_experiment.empty() && experiment != only_experiment) return;
  std::ofstream csv(folder + "/" + experiment + ".csv");
  csv << kRealisticHeader;
  std::uint32_t first_seed = 1000;
  for (const Scenario& scenario : scenarios) {
    const auto start = std::chrono::steady_clock::now();
    const int scenario_trials =
        std::max(10, static_cast<int>(std::lround(scenario.trial_share * trials)));
    const std::map<std::string, RealisticErrors> errors =
        RunScenario(scenario, scenario_trials, first_seed);
    first_seed += 1000;
    for (const std::string& method : RealisticMethodNames(scenario.unknown_scale)) {
      const RealisticErrors& e = errors.at(method);
      const int count = static_cast<int>(e.rotation_deg.size());
      csv << experiment << ',' << scenario.label << ',' << Number(scenario.parameter) << ','
          << scenario.simulation.station_count << ','
          << Number(scenario.simulation.outlier_fraction) << ',' << method << ',' << count << ','
          << Failures(e.rotation_deg) << ',' << Failures(e.translation_mm) << ','
          << Number(Median(e.rotation_deg)) << ',' << Number(Median(e.translation_mm)) << ','
          << Number(Quantile(e.rotation_deg, 0.9)) << ',' << Number(Quantile(e.translation_mm, 0.9))
          << ',' << (e.scale_error_percent.empty() ? "" : Number(Median(e.scale_error_percent)))
          << ','
          << (e.scale_error_percent.empty() ? "" : Number(Quantile(e.scale_error_percent, 0.9)))
          << ','
          << (e.scale_error_percent.empty()
                  ? ""
                  : Number(*std::max_element(e.scale_error_percent.begin(),
                                             e.scale_error_percent.end())))
          << ',' << Number(1e6 * e.seconds / std::max(count, 1)) << '\n';
    }
    RecordVerdicts(scenario, errors);
    std::fprintf(stderr, "  %s / %s, N = %d: %.1f s\n", experiment.c_str(), scenario.label.c_str(),
                 scenario.simulation.station_count, SecondsSince(start));
  }
}

eyeloop::sim::StationSimulationOptions Realistic(int station_count, double amplitude = 1.0) {
  eyeloop::sim::StationSimulationOptions options;  // the simulator's realistic noise
  options.station_count = station_count;
  options.view_angle_rad *= amplitude;
  options.roll_angle_rad *= amplitude;
  options.distance_spread_m *= amplitude;
  return options;
}

void WriteVerdicts(const std::string& folder) {
  std::ofstream csv(folder + "/targets.csv");
  csv << "scenario,stations,measure,ours,best_peer,best_peer_method,oracle,"
         "ours_over_best_peer,ours_over_best_peer_low,ours_over_best_peer_high,peer_status,"
         "ours_over_oracle,ours_over_oracle_low,ours_over_oracle_high,oracle_factor,"
         "oracle_status\n";
  std::printf("%-36s %4s %-11s %9s %9s %-28s %9s  %-22s %-22s\n", "scenario", "N", "measure",
              "ours", "best peer", "(method)", "oracle", "ours/peer [95%]", "ours/oracle [95%]");
  for (const Verdict& v : verdicts) {
    const bool scale = v.measure == "scale";
    const std::string peer_status =
        scale ? "-" : Status(v.peer_ratio, v.peer_ratio_low, v.peer_factor);
    // For lambda the target is an absolute 1 %, not a ratio to the oracle's.
    const std::string oracle_status =
        scale ? (v.ours <= 1.0 ? "met" : "MISSED")
              : Status(v.oracle_ratio, v.oracle_ratio_low, v.oracle_factor);
    csv << v.scenario << ',' << v.stations << ',' << v.measure << ',' << Number(v.ours) << ','
        << Number(v.best_peer) << ',' << v.best_peer_name << ',' << Number(v.oracle) << ','
        << Number(v.peer_ratio) << ',' << Number(v.peer_ratio_low) << ','
        << Number(v.peer_ratio_high) << ',' << peer_status << ',' << Number(v.oracle_ratio) << ','
        << Number(v.oracle_ratio_low) << ',' << Number(v.oracle_ratio_high) << ','
        << Number(v.oracle_factor) << ',' << oracle_status << '\n';
    char peer[64], oracle[64];
    std::snprintf(peer, sizeof peer, "%.3f [%.3f, %.3f]", v.peer_ratio, v.peer_ratio_low,
                  v.peer_ratio_high);
    std::snprintf(oracle, sizeof oracle, "%.3f [%.3f, %.3f]", v.oracle_ratio, v.oracle_ratio_low,
                  v.oracle_ratio_high);
    std::printf("%-36s %4d %-11s %9.4g %9.4g %-28s %9.4g  %-22s %-22s peers: %s; %s: %s\n",
                v.scenario.c_str(), v.stations, v.measure.c_str(), v.ours, v.best_peer,
                v.best_peer_name.c_str(), v.oracle, scale ? "-" : peer, oracle, peer_status.c_str(),
                scale ? "lambda <= 1%" : ("oracle x" + Number(v.oracle_factor)).c_str(),
                oracle_status.c_str());
  }
}

}  // namespace

void Usage(const char* program) {
  std::fprintf(stderr,
               "usage: %s <csv-folder> [--quick] [--trials N] [--only EXPERIMENT]\n"
               "  --quick          20 draws and 30 trials per point: a smoke run\n"
               "  --trials N       realistic trials per scenario (default 1000)\n"
               "  --only NAME      only the realistic experiment NAME (e.g. realistic_robot_noise)\n",
               program);
}

int main(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') {
    Usage(argv[0]);
    return 2;
  }
  const std::string folder = argv[1];
  bool quick = false;
  int trials = 1000;
  std::string& only = only_experiment;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--quick") {
      quick = true;
      trials = 30;
    } else if (arg == "--trials" && i + 1 < argc) {
      trials = std::atoi(argv[++i]);
      if (trials < 10) {
        std::fprintf(stderr, "--trials: at least 10, not %s\n", argv[i]);
        return 2;
      }
    } else if (arg == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else {
      Usage(argv[0]);
      return 2;
    }
  }
  {
    std::ofstream probe(folder + "/targets.csv");
    if (!probe) {
      std::fprintf(stderr, "cannot write into %s (does the folder exist?)\n", folder.c_str());
      return 2;
    }
  }
  const int seed_draws = quick ? 20 : 100;
  const auto start = std::chrono::steady_clock::now();

  if (only.empty()) {
    std::fprintf(stderr, "(a) RR-3507's simulations, %d draws per point\n", seed_draws);
    RunSeedNoiseExperiment(folder, "seed_noise_large_motions", kLargeMotions, seed_draws, 1);
    RunSeedNoiseExperiment(folder, "seed_noise_small_motions", kSmallMotions, seed_draws, 2);
    RunSeedMotionCountExperiment(folder, "seed_small_pure_rotations", seed_draws, 3);
    std::fprintf(stderr, "  %.1f s\n", SecondsSince(start));
  }

  std::fprintf(stderr, "(b) realistic stations, %d trials per point\n", trials);
  {
    std::vector<Scenario> scenarios;
    for (int n : {3, 5, 10, 20, 50}) {
      scenarios.push_back({"realistic_station_count", n == 3 ? "only 3 stations" : "large motions",
                           static_cast<double>(n), Realistic(n), false, n >= 50 ? 0.5 : 1.0});
    }
    RunRealisticExperiment(folder, "realistic_station_count", scenarios, trials);
  }
  {
    std::vector<Scenario> scenarios;
    for (int n : {10, 20}) {
      scenarios.push_back(
          {"realistic_motion_amplitude", "small motions (x0.25)", 0.25, Realistic(n, 0.25)});
      scenarios.push_back(
          {"realistic_motion_amplitude", "tiny motions (x0.05)", 0.05, Realistic(n, 0.05)});
    }
    RunRealisticExperiment(folder, "realistic_motion_amplitude", scenarios, trials);
  }
  {
    std::vector<Scenario> scenarios;
    for (double robot_noise : {2e-4, 1e-3}) {
      Scenario scenario{"realistic_robot_noise",
                        "robot noise " + Number(robot_noise * 1e3) + " mm/mrad", robot_noise,
                        Realistic(20)};
      scenario.simulation.robot_translation_noise_m = robot_noise;
      scenario.simulation.robot_rotation_noise_rad = robot_noise;
      scenarios.push_back(scenario);
    }
    RunRealisticExperiment(folder, "realistic_robot_noise", scenarios, trials);
  }
  {
    std::vector<Scenario> scenarios;
    for (double fraction : {0.10, 0.15, 0.20, 0.25}) {
      Scenario scenario{"realistic_outliers", "outliers " + Number(100 * fraction) + "%", fraction,
                        Realistic(20)};
      scenario.simulation.outlier_fraction = fraction;
      scenarios.push_back(scenario);
    }
    RunRealisticExperiment(folder, "realistic_outliers", scenarios, trials);
  }
  {
    std::vector<Scenario> scenarios;
    for (int n : {10, 20}) {
      Scenario scenario{"realistic_unknown_scale", "unknown scale", static_cast<double>(n),
                        Realistic(n)};
      scenario.simulation.scale = 2.0;
      scenario.unknown_scale = true;
      scenarios.push_back(scenario);
    }
    RunRealisticExperiment(folder, "realistic_unknown_scale", scenarios, trials);
  }
  WriteVerdicts(folder);
  std::fflush(stdout);
  std::fprintf(stderr, "total %.1f s\n", SecondsSince(start));
  return 0;
}
