// Accuracy of hand-eye calibration without a target (autocalib/), over seeded trials:
//   build/bin/bench_autocalibration [trials] [csv]             (default 20 trials, no CSV)
//   build/bin/bench_autocalibration --adverse [seeds] [csv]    the adverse scenes (default 10)
// Sequences of robot stations round an unknown scene (sim/scene_stations.h), keypoints with
// 0.5 px Gaussian noise and 10 % wrong matches (sim/feature_simulator.h), or images rendered by
// sim/scene_camera.h; for each, eMc's rotation and translation errors and lambda's relative
// error against the truth, for eyeloop's pipeline and for two simpler ones on the same data:
//   eyeloop          chained reconstruction (one scale), bundle adjustment, calib's robust
//                    maximum-likelihood solver with the scale (RR-3507 4.3 + refinement);
//   linear-common    the same reconstruction, RR-3507's linear solver with one scale (4.3);
//   two-view         each pair's two-view motion on its own (unit translation), RR-3507's
//                    linear solver with one scale per motion (4.4): no chaining at all.
// Prints the median and the 90th percentile of each error; docs/benchmarks/autocalibration.md has
// them.
//
// Claims (issue 15): autocalib's verdict per component (eMc's rotation, its translation, lambda)
// says whether it is determined and its sigma. A claim is wrong when the component is called
// determined and its error is above 3 sigma (its largest one-sigma bound): that count must be 0
// everywhere. A claim within 3 sigma but above the target (0.5 deg, 3 mm, 1 %) is counted apart:
// the default determination bounds (one sigma up to 0.5 deg, 5 mm, 1 %) allow it. NEES is e^T C^-1
// e over the determined components' block of eMc's covariance (6 dof when rotation and translation
// are, 3 when only the rotation is). The "old claims" count the same with the estimate's
// observability as the claim (what callers read before the verdicts existed) and the covariance's
// sigma when there is one.
// --adverse runs scenes the pipeline was not built for (sim/ options of the same names):
//   feature-poor     six spots of 25 keypoints, 3 cm across, on otherwise plain surfaces;
//   chessboard       a 24 x 18 grid of 4 cm period, 40 % of each pair's matches slipped by one
//                    period in one direction (consistent wrong matches), plus the 10 % random;
//   dominant axis    every motion about x of the scene, other axes within +-0.02 rad;
//   small motions    the default stations' tilts, rolls and distance spread x 0.1 (1-2 deg,
//                    1-2 cm steps);
//   broken chain     the default sequence with no match between images 5 and 6 (two segments:
//                    the per-motion-scale path);
//   rendered         images of sim/scene_camera.h's feature-poor scene (six 6 cm textured squares
//                    before a plain background) and of its chessboard (2 cm squares), through SIFT.
#include "autocalib/autocalibration.h"
#include "calib/kronecker.h"
#include "calib/linear_system.h"
#include "core/input_error.h"
#include "core/rotation.h"
#include "core/units.h"
#include "sim/feature_simulator.h"
#include "sim/scene_camera.h"
#include "sim/scene_stations.h"
#include "sim/station_simulator.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace {

using namespace eyeloop;

struct Errors {
  double rotation_deg = NAN;
  double translation_mm = NAN;
  double lambda_percent = NAN;
  /// e^T C^-1 e of eMc's error e = (dt, dtheta) under the reported covariance C: 6 on
  /// average (median 5.35) when C is right.
  double normalized_error = NAN;
  std::string verdict;

  /// One component's claim and error: rotation (deg), translation (mm), lambda (%).
  struct Claim {
    bool determined = false;
    double error = NAN;  ///< against the truth, whether claimed or not; NaN when there is none
    double sigma = NAN;  ///< the claim's one-sigma bound, same unit; infinity when none
    /// Determined, and the error above 3 sigma (or no value to check): wrong by its own
    /// uncertainty, what must never happen.
    bool wrong = false;
    /// Determined within 3 sigma, but the error above the target (0.5 deg, 3 mm, 1 %): a sigma
    /// near the determination bound (0.5 deg, 5 mm, 1 % by default) allows it.
    bool beyond_target = false;
  };
  /// From autocalib's ComponentVerdicts; has_verdicts is false for results without them.
  bool has_verdicts = false;
  std::array<Claim, 3> claims;
  /// From the estimate's observability (and scale), sigma from its covariance when present.
  std::array<Claim, 3> old_claims;
  /// e^T C^-1 e over the determined components' block; dof 6, 3, or 0 when none.
  double nees = NAN;
  int nees_dof = 0;
  /// The rotation is called determined but the estimate has no covariance.
  bool determined_without_covariance = false;
};

constexpr std::array<const char*, 3> kComponentNames = {"rotation", "translation", "lambda"};
// The targets, in the Claim units: deg, mm, %.
constexpr std::array<double, 3> kTargets = {0.5, 3.0, 1.0};

bool IsWrongClaim(const Errors::Claim& claim) {
  if (!claim.determined) return false;
  if (std::isnan(claim.error)) return true;  // called determined, yet no value to check
  return !(claim.error <= 3.0 * claim.sigma);
}

bool IsBeyondTarget(const Errors::Claim& claim, int component) {
  return claim.determined && !IsWrongClaim(claim) && claim.error > kTargets[component];
}

struct Trial {
  sim::SceneStations truth;
};

Trial MakeTrial(std::uint32_t seed, bool pure_rotations) {
  sim::SceneStationOptions options;
  options.seed = seed;
  options.pure_rotations = pure_rotations;
  Trial trial;
  trial.truth = sim::SimulateSceneStations(options);
  return trial;
}

Trial MakeTrial(const sim::SceneStationOptions& options) {
  Trial trial;
  trial.truth = sim::SimulateSceneStations(options);
  return trial;
}

Errors Compare(const calib::HandEyeEstimate& estimate, const Trial& trial, int origin) {
  Errors errors;
  errors.verdict = calib::ToString(estimate.observability);
  if (estimate.IsRotationUsable()) {
    errors.rotation_deg =
        Eigen::AngleAxisd(estimate.eMc.linear() * trial.truth.eMc.linear().transpose()).angle() /
        kDegree;
  }
  if (estimate.IsTranslationUsable()) {
    errors.translation_mm =
        (estimate.eMc.translation() - trial.truth.eMc.translation()).norm() * 1e3;
  }
  if (estimate.IsTranslationUsable() && estimate.covariance) {
    Eigen::Matrix<double, 6, 1> error;
    error.head<3>() = estimate.eMc.translation() - trial.truth.eMc.translation();
    error.tail<3>() =
        eyeloop::RotationLog(estimate.eMc.linear() * trial.truth.eMc.linear().transpose());
    errors.normalized_error = error.dot(estimate.covariance->ldlt().solve(error));
  }
  if (estimate.scale && origin >= 0) {
    const double lambda = sim::DistanceBetweenCameras(trial.truth, origin, origin + 1);
    errors.lambda_percent = 100.0 * std::abs(*estimate.scale / lambda - 1.0);
  }
  if (!estimate.scale_observable) errors.verdict += " (scale unobservable)";
  return errors;
}

// lambda's relative error (%): against the unit of the one segment (its first two cameras) for
// a common scale, the largest over the motions for one scale per motion (a chained motion is
// in its segment's unit, a link across a break in its pair's two-view unit translation).
double LambdaError(const autocalib::AutocalibrationResult& result, const Trial& trial) {
  const autocalib::SceneReconstruction& reconstruction = result.reconstruction;
  if (result.estimate.scale) {
    if (reconstruction.segment_origin.empty()) return NAN;
    const int origin = reconstruction.segment_origin.front();
    return 100.0 * std::abs(*result.estimate.scale /
                                sim::DistanceBetweenCameras(trial.truth, origin, origin + 1) -
                            1.0);
  }
  if (result.estimate.scales.empty() ||
      result.estimate.scales.size() != result.scaled_motions.size()) {
    return NAN;
  }
  double largest = 0.0;
  for (size_t k = 0; k < result.scaled_motions.size(); ++k) {
    const auto [from, to] = result.scaled_motions[k];
    const int segment = reconstruction.images[from].segment;
    double truth = sim::DistanceBetweenCameras(trial.truth, from, to);
    if (segment >= 0 && segment == reconstruction.images[to].segment) {
      const int origin = reconstruction.segment_origin[segment];
      truth = sim::DistanceBetweenCameras(trial.truth, origin, origin + 1);
    }
    largest = std::max(largest, 100.0 * std::abs(result.estimate.scales[k] / truth - 1.0));
  }
  return largest;
}

// The claims of a whole autocalibration result, by its verdicts and by its observability.
Errors CompareClaims(const autocalib::AutocalibrationResult& result, const Trial& trial) {
  const calib::HandEyeEstimate& estimate = result.estimate;
  const int origin = result.reconstruction.segment_origin.empty()
                         ? -1
                         : result.reconstruction.segment_origin.front();
  Errors errors = Compare(estimate, trial, origin);
  errors.has_verdicts = true;
  Eigen::Matrix<double, 6, 1> error;
  error.head<3>() = estimate.eMc.translation() - trial.truth.eMc.translation();
  error.tail<3>() =
      eyeloop::RotationLog(estimate.eMc.linear() * trial.truth.eMc.linear().transpose());
  const std::array<double, 3> component_errors = {
      error.tail<3>().norm() / kDegree, error.head<3>().norm() * 1e3, LambdaError(result, trial)};
  const std::array<const autocalib::ComponentVerdict*, 3> verdicts = {
      &result.rotation, &result.translation, &result.scale};
  const std::array<double, 3> to_unit = {1.0 / kDegree, 1e3, 100.0};
  const std::array<bool, 3> old_determined = {
      estimate.IsRotationUsable(), estimate.IsTranslationUsable(),
      estimate.scale.has_value() || !estimate.scales.empty()};
  std::array<double, 3> old_sigma = {INFINITY, INFINITY, INFINITY};
  if (estimate.covariance) {
    old_sigma[0] = calib::LargestSigma(estimate.covariance->block<3, 3>(3, 3)) / kDegree;
    old_sigma[1] = calib::LargestSigma(estimate.covariance->block<3, 3>(0, 0)) * 1e3;
  }
  for (int c = 0; c < 3; ++c) {
    Errors::Claim& claim = errors.claims[c];
    claim.determined = verdicts[c]->determined;
    claim.error = component_errors[c];
    claim.sigma = verdicts[c]->sigma * to_unit[c];
    claim.wrong = IsWrongClaim(claim);
    claim.beyond_target = IsBeyondTarget(claim, c);
    Errors::Claim& old_claim = errors.old_claims[c];
    old_claim.determined = old_determined[c];
    old_claim.error = component_errors[c];
    old_claim.sigma = old_sigma[c];
    old_claim.wrong = IsWrongClaim(old_claim);
    old_claim.beyond_target = IsBeyondTarget(old_claim, c);
  }
  if (result.rotation.determined) {
    if (!estimate.covariance) {
      errors.determined_without_covariance = true;
    } else if (result.translation.determined) {
      errors.nees = error.dot(estimate.covariance->ldlt().solve(error));
      errors.nees_dof = 6;
    } else {
      const Eigen::Matrix3d rotation_block = estimate.covariance->block<3, 3>(3, 3);
      const Eigen::Vector3d rotation_error = error.tail<3>();
      errors.nees = rotation_error.dot(rotation_block.ldlt().solve(rotation_error));
      errors.nees_dof = 3;
    }
  }
  return errors;
}

// RR-3507's per-motion method on the pairs' own two-view motions, nothing chained.
calib::HandEyeEstimate TwoViewOnly(const autocalib::AutocalibrationResult& result,
                                   const std::vector<Eigen::Isometry3d>& fMe) {
  std::vector<calib::Motion> motions;
  for (const autocalib::PairReport& pair : result.reconstruction.pairs) {
    if (pair.motion.model != autocalib::TwoViewModel::kEssential &&
        pair.motion.model != autocalib::TwoViewModel::kHomographyPlane) {
      continue;
    }
    calib::Motion motion;
    motion.A = pair.motion.c1Mc2;
    motion.B = fMe[pair.from].inverse() * fMe[pair.to];
    motion.from = pair.from;
    motion.to = pair.to;
    motions.push_back(motion);
  }
  calib::LinearOptions linear;
  linear.scale = calib::ScaleModel::kPerMotion;
  return calib::SolveLinear(motions, linear);
}

struct Table {
  std::map<std::string, std::vector<Errors>> rows;
  std::map<std::string, double> seconds;  ///< wall time per condition, when measured
  void Add(const std::string& name, const Errors& errors) { rows[name].push_back(errors); }
};

double Percentile(std::vector<double> values, double p) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  if (values.empty()) return NAN;
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(std::floor(p * (values.size() - 1) + 0.5))];
}

std::string ClaimCounts(const std::vector<Errors>& rows, bool old_claims) {
  if (rows.empty() || !rows.front().has_verdicts) return "-";
  std::string text;
  for (int c = 0; c < 3; ++c) {
    int wrong = 0;
    for (const Errors& row : rows) {
      const Errors::Claim& claim = (old_claims ? row.old_claims : row.claims)[c];
      wrong += claim.wrong || claim.beyond_target;
    }
    text += (c > 0 ? "/" : "") + std::to_string(wrong);
  }
  return text;
}

// The pipeline refusing its input (an InputError) is a verdict of its own.
Errors Refused(const InputError& error) {
  std::cerr << "  refused: " << error.what() << "\n";
  Errors refused;
  refused.has_verdicts = true;
  refused.verdict = "refused";
  return refused;
}

// Calibrates from simulated keypoints and compares.
Errors RunKeypoints(const Trial& trial, const vision::FeatureSequence& sequence) {
  try {
    return CompareClaims(autocalib::AutocalibrateFromFeatures(trial.truth.fMe, sequence), trial);
  } catch (const InputError& error) {
    return Refused(error);
  }
}

Errors RunImages(const Trial& trial, sim::SceneCamera& camera) {
  std::vector<vision::GrayImage> images;
  for (size_t i = 0; i < trial.truth.cMw.size(); ++i) {
    images.push_back(camera.Render(trial.truth.cMw[i]));
    images.back().name = "image " + std::to_string(i);
  }
  const sim::SceneCameraOptions& options = camera.options();
  try {
    return CompareClaims(
        autocalib::Autocalibrate(trial.truth.fMe, images,
                                 vision::MakeIntrinsicsWithoutDistortion(options.px, options.py,
                                                                         options.u0, options.v0)),
        trial);
  } catch (const InputError& error) {
    return Refused(error);
  }
}

void RunNormalScenes(int trials, Table* table) {
  for (int t = 0; t < trials; ++t) {
    const std::uint32_t seed = 100 + t;
    for (const bool planar : {false, true}) {
      const Trial trial = MakeTrial(seed, false);
      sim::FeatureSimulationOptions features;
      features.seed = seed;
      const vision::FeatureSequence sequence = sim::SimulateFeatureSequence(
          trial.truth.cMw,
          planar ? sim::PlanarScenePoints(2000, seed) : sim::LayeredScenePoints(3000, seed),
          features);
      const std::string scene = planar ? "planar" : "layered";
      const autocalib::AutocalibrationResult result =
          autocalib::AutocalibrateFromFeatures(trial.truth.fMe, sequence);
      table->Add(scene + " keypoints 0.5 px, eyeloop", CompareClaims(result, trial));
      autocalib::AutocalibrationOptions linear_options;
      linear_options.calibration.refine = false;
      linear_options.calibration.reject_outliers = false;
      const autocalib::AutocalibrationResult linear =
          autocalib::AutocalibrateFromFeatures(trial.truth.fMe, sequence, linear_options);
      table->Add(scene + " keypoints 0.5 px, linear-common", CompareClaims(linear, trial));
      table->Add(scene + " keypoints 0.5 px, two-view",
                 Compare(TwoViewOnly(result, trial.truth.fMe), trial, -1));
    }
    {
      const Trial trial = MakeTrial(seed, true);
      sim::FeatureSimulationOptions features;
      features.seed = seed;
      const vision::FeatureSequence sequence = sim::SimulateFeatureSequence(
          trial.truth.cMw, sim::LayeredScenePoints(3000, seed), features);
      table->Add("layered keypoints 0.5 px, pure robot rotations, eyeloop",
                 RunKeypoints(trial, sequence));
    }
    if (t < std::max(1, trials / 5)) {  // rendered images are slower: a fifth of the trials
      const Trial trial = MakeTrial(seed, false);
      sim::SceneCameraOptions camera_options;
      camera_options.seed = seed;
      sim::SceneCamera camera(camera_options, sim::MakeLayeredScene(seed));
      table->Add("layered rendered images (SIFT), eyeloop", RunImages(trial, camera));
    }
    std::cerr << "trial " << t + 1 << "/" << trials << " done\n";
  }
}

// One adverse scene for one seed: its stations, and its keypoints (sim/feature_simulator.h) or
// its rendered images.
struct AdverseScene {
  std::string name;
  std::function<Errors(std::uint32_t seed)> run;
};

std::vector<AdverseScene> AdverseScenes() {
  const auto stations = [](std::uint32_t seed) {
    sim::SceneStationOptions options;
    options.seed = seed;
    return options;
  };
  const auto features = [](std::uint32_t seed) {
    sim::FeatureSimulationOptions options;
    options.seed = seed;
    return options;
  };
  // The default layered scene's keypoints seen from `options`' stations.
  const auto layered = [=](const sim::SceneStationOptions& options, std::uint32_t seed) {
    const Trial trial = MakeTrial(options);
    return RunKeypoints(
        trial, sim::SimulateFeatureSequence(trial.truth.cMw, sim::LayeredScenePoints(3000, seed),
                                            features(seed)));
  };
  std::vector<AdverseScene> scenes;
  scenes.push_back({"feature-poor: 6 spots x 25 keypoints", [=](std::uint32_t seed) {
                      const Trial trial = MakeTrial(stations(seed));
                      return RunKeypoints(
                          trial, sim::SimulateFeatureSequence(
                                     trial.truth.cMw, sim::ClusteredScenePoints(6, 25, 0.03, seed),
                                     features(seed)));
                    }});
  scenes.push_back({"chessboard: 24x18 grid, 40 % slipped matches", [=](std::uint32_t seed) {
                      const Trial trial = MakeTrial(stations(seed));
                      const sim::RepetitiveScene grid = sim::GridScenePoints(24, 18, 0.04);
                      sim::FeatureSimulationOptions options = features(seed);
                      options.look_alikes = grid.look_alikes;
                      options.look_alike_match_fraction = 0.4;
                      return RunKeypoints(trial, sim::SimulateFeatureSequence(
                                                     trial.truth.cMw, grid.points, options));
                    }});
  for (const double off_axis_rad : {0.02, 0.0}) {
    scenes.push_back({off_axis_rad > 0.0 ? "one dominant rotation axis (others +-0.02 rad)"
                                         : "a single rotation axis",
                      [=](std::uint32_t seed) {
                        sim::SceneStationOptions options = stations(seed);
                        options.dominant_axis = true;
                        options.off_axis_rad = off_axis_rad;
                        return layered(options, seed);
                      }});
  }
  scenes.push_back({"small motions (x 0.1)", [=](std::uint32_t seed) {
                      sim::SceneStationOptions options = stations(seed);
                      options.motion_scale = 0.1;
                      return layered(options, seed);
                    }});
  scenes.push_back({"broken chain: no match 5-6", [=](std::uint32_t seed) {
                      const Trial trial = MakeTrial(stations(seed));
                      sim::FeatureSimulationOptions options = features(seed);
                      options.broken_pairs = {5};
                      return RunKeypoints(trial, sim::SimulateFeatureSequence(
                                                     trial.truth.cMw,
                                                     sim::LayeredScenePoints(3000, seed), options));
                    }});
  const auto rendered = [=](const sim::SceneOptions& scene, std::uint32_t seed) {
    sim::SceneCameraOptions camera_options;
    camera_options.seed = seed;
    sim::SceneCamera camera(camera_options, sim::TexturedScene(scene));
    return RunImages(MakeTrial(stations(seed)), camera);
  };
  scenes.push_back({"feature-poor rendered (SIFT): 6 squares 6 cm", [=](std::uint32_t seed) {
                      return rendered(sim::FeaturePoorSceneOptions(seed), seed);
                    }});
  scenes.push_back({"chessboard rendered (SIFT): 2 cm squares", [=](std::uint32_t seed) {
                      return rendered(sim::ChessboardSceneOptions(), seed);
                    }});
  return scenes;
}

void RunAdverseScenes(int seeds, Table* table) {
  for (const AdverseScene& scene : AdverseScenes()) {
    const auto start = std::chrono::steady_clock::now();
    for (int t = 0; t < seeds; ++t) {
      const Errors errors = scene.run(100 + t);
      std::cerr << scene.name << ", seed " << 100 + t << ": " << errors.verdict;
      for (int c = 0; c < 3; ++c) {
        const Errors::Claim& claim = errors.claims[c];
        std::cerr << "; " << kComponentNames[c] << " " << claim.error << " ("
                  << (claim.determined ? "determined" : "not determined") << ", sigma "
                  << claim.sigma << (claim.wrong ? ", WRONG" : "")
                  << (claim.beyond_target ? ", beyond the target" : "") << ")";
      }
      std::cerr << "\n";
      table->Add(scene.name, errors);
    }
    table->seconds[scene.name] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
}

void WriteCsv(const Table& table, const std::string& path) {
  std::ofstream csv(path);
  csv << "condition,trial,rotation_error_deg,translation_error_mm,lambda_error_percent,"
         "normalized_error,verdict";
  constexpr std::array<const char*, 3> kUnits = {"deg", "mm", "percent"};
  for (int c = 0; c < 3; ++c) {
    const std::string component = kComponentNames[c];
    csv << "," << component << "_determined," << component << "_sigma_" << kUnits[c] << ","
        << component << "_error_even_unclaimed_" << kUnits[c] << "," << component
        << "_claimed_wrong," << component << "_claimed_beyond_target";
  }
  csv << ",nees,nees_dof\n";
  for (const auto& [name, rows] : table.rows) {
    for (size_t k = 0; k < rows.size(); ++k) {
      const Errors& row = rows[k];
      csv << "\"" << name << "\"," << k << "," << row.rotation_deg << "," << row.translation_mm << ","
          << row.lambda_percent << "," << row.normalized_error << "," << row.verdict;
      for (const Errors::Claim& claim : row.claims) {
        csv << "," << claim.determined << "," << claim.sigma << "," << claim.error << ","
            << claim.wrong << "," << claim.beyond_target;
      }
      csv << "," << row.nees << "," << row.nees_dof << "\n";
    }
  }
}

void PrintAccuracy(const Table& table) {
  std::printf("%-58s %5s %21s %21s %21s %9s %11s  %s\n", "condition", "n", "rotation deg (med/p90)",
              "translation mm", "lambda % ", "NEES med", "wrong R/t/l", "verdicts");
  for (const auto& [name, rows] : table.rows) {
    std::vector<double> rotation, translation, lambda, normalized;
    std::map<std::string, int> verdicts;
    for (const Errors& row : rows) {
      rotation.push_back(row.rotation_deg);
      translation.push_back(row.translation_mm);
      lambda.push_back(row.lambda_percent);
      normalized.push_back(row.normalized_error);
      ++verdicts[row.verdict];
    }
    std::string verdict_text;
    for (const auto& [verdict, count] : verdicts) {
      verdict_text += verdict + " x" + std::to_string(count) + " ";
    }
    std::printf("%-58s %5zu %10.4f / %8.4f %10.3f / %8.3f %10.3f / %8.3f %9.2f %11s  %s\n",
                name.c_str(), rows.size(), Percentile(rotation, 0.5), Percentile(rotation, 0.9),
                Percentile(translation, 0.5), Percentile(translation, 0.9), Percentile(lambda, 0.5),
                Percentile(lambda, 0.9), Percentile(normalized, 0.5),
                ClaimCounts(rows, false).c_str(), verdict_text.c_str());
  }
}

// Per scene: the verdicts; per component, how many were called determined, their median
// error, how many of those were wrong; the NEES median by dof; the old claims' wrong count.
void PrintClaims(const Table& table) {
  std::printf("\n%-58s %3s %-17s %-17s %-17s %-19s %-9s %6s  %s\n", "claims", "n", "rotation (deg)",
              "translation (mm)", "lambda (%)", "NEES 6 | 3 dof", "old wrong", "s", "verdicts");
  for (const auto& [name, rows] : table.rows) {
    if (rows.empty() || !rows.front().has_verdicts) continue;
    char cell[64];
    std::printf("%-58s %3zu", name.c_str(), rows.size());
    for (int c = 0; c < 3; ++c) {
      int determined = 0, wrong = 0, beyond = 0;
      std::vector<double> errors;
      for (const Errors& row : rows) {
        if (!row.claims[c].determined) continue;
        ++determined;
        wrong += row.claims[c].wrong;
        beyond += row.claims[c].beyond_target;
        errors.push_back(row.claims[c].error);
      }
      std::snprintf(cell, sizeof(cell), "%d/%.3g/%d/%d", determined, Percentile(errors, 0.5), wrong,
                    beyond);
      std::printf(" %-17s", cell);
    }
    std::array<std::vector<double>, 2> nees;  // 6 dof, 3 dof
    int without_covariance = 0;
    std::map<std::string, int> verdicts;
    for (const Errors& row : rows) {
      if (row.nees_dof == 6) nees[0].push_back(row.nees);
      if (row.nees_dof == 3) nees[1].push_back(row.nees);
      without_covariance += row.determined_without_covariance;
      ++verdicts[row.verdict];
    }
    std::snprintf(cell, sizeof(cell), "%.3g (%zu) | %.3g (%zu)", Percentile(nees[0], 0.5),
                  nees[0].size(), Percentile(nees[1], 0.5), nees[1].size());
    std::string verdict_text;
    for (const auto& [verdict, count] : verdicts) {
      verdict_text += verdict + " x" + std::to_string(count) + " ";
    }
    if (without_covariance > 0) {
      verdict_text +=
          "; rotation determined without covariance x" + std::to_string(without_covariance);
    }
    const auto seconds = table.seconds.find(name);
    char time_cell[16] = "-";
    if (seconds != table.seconds.end()) {
      std::snprintf(time_cell, sizeof(time_cell), "%.1f", seconds->second);
    }
    std::printf(" %-19s %-9s %6s  %s\n", cell, ClaimCounts(rows, true).c_str(), time_cell,
                verdict_text.c_str());
  }
  std::printf(
      "det/med/wrong/beyond: called determined / median error of those / claimed but wrong "
      "(above 3 sigma) / within 3 sigma but above the target (0.5 deg, 3 mm, 1 %%). NEES: median "
      "(count); 5.35 for 6 dof, 2.37 for 3 when the covariance is right. old wrong: R/t/lambda "
      "above 3 sigma or the target, by the observability's claim.\n");
}

}  // namespace

int main(int argc, char** argv) {
  int first_argument = 1;
  const bool adverse = argc > 1 && std::string(argv[1]) == "--adverse";
  if (adverse) ++first_argument;
  const int trials = argc > first_argument ? std::atoi(argv[first_argument]) : (adverse ? 10 : 20);
  const std::string csv_path = argc > first_argument + 1 ? argv[first_argument + 1] : "";
  if (trials < 1) {
    std::cerr << "usage: bench_autocalibration [--adverse] [trials >= 1] [csv]\n";
    return 2;
  }
  Table table;
  if (adverse) {
    RunAdverseScenes(trials, &table);
  } else {
    RunNormalScenes(trials, &table);
  }
  PrintAccuracy(table);
  PrintClaims(table);
  if (!csv_path.empty()) WriteCsv(table, csv_path);
  return 0;
}
