// Accuracy of hand-eye calibration without a target (autocalib/), over seeded trials:
//   build/bin/bench_autocalibration [trials] [csv]     (default 20 trials, no CSV)
// Sequences of robot stations round an unknown scene (sim/scene_stations.h), keypoints with
// 0.5 px Gaussian noise and 10 % wrong matches (sim/feature_simulator.h), or images rendered by
// sim/scene_camera.h; for each, eMc's rotation and translation errors and lambda's relative
// error against the truth, for eyeloop's pipeline and for two simpler ones on the same data:
//   eyeloop          chained reconstruction (one scale), bundle adjustment, calib's robust
//                    maximum-likelihood solver with the scale (RR-3507 4.3 + refinement);
//   linear-common    the same reconstruction, RR-3507's linear solver with one scale (4.3);
//   two-view         each pair's two-view motion on its own (unit translation), RR-3507's
//                    linear solver with one scale per motion (4.4): no chaining at all.
// Prints the median and the 90th percentile of each error; docs/benchmarks/autocalibration.md has them.
#include "autocalib/autocalibration.h"
#include "calib/kronecker.h"
#include "core/rotation.h"
#include "core/units.h"
#include "sim/feature_simulator.h"
#include "sim/scene_camera.h"
#include "sim/scene_stations.h"
#include "sim/station_simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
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
};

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
  void Add(const std::string& name, const Errors& errors) { rows[name].push_back(errors); }
};

double Percentile(std::vector<double> values, double p) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  if (values.empty()) return NAN;
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(std::floor(p * (values.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 20;
  const std::string csv_path = argc > 2 ? argv[2] : "";
  Table table;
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
      const int origin = result.reconstruction.segment_origin.empty()
                             ? -1
                             : result.reconstruction.segment_origin.front();
      table.Add(scene + " keypoints 0.5 px, eyeloop", Compare(result.estimate, trial, origin));
      autocalib::AutocalibrationOptions linear_options;
      linear_options.calibration.refine = false;
      linear_options.calibration.reject_outliers = false;
      const autocalib::AutocalibrationResult linear =
          autocalib::AutocalibrateFromFeatures(trial.truth.fMe, sequence, linear_options);
      table.Add(scene + " keypoints 0.5 px, linear-common",
                Compare(linear.estimate, trial, origin));
      table.Add(scene + " keypoints 0.5 px, two-view",
                Compare(TwoViewOnly(result, trial.truth.fMe), trial, -1));
    }
    {
      const Trial trial = MakeTrial(seed, true);
      sim::FeatureSimulationOptions features;
      features.seed = seed;
      const vision::FeatureSequence sequence = sim::SimulateFeatureSequence(
          trial.truth.cMw, sim::LayeredScenePoints(3000, seed), features);
      const autocalib::AutocalibrationResult result =
          autocalib::AutocalibrateFromFeatures(trial.truth.fMe, sequence);
      table.Add("layered keypoints 0.5 px, pure robot rotations, eyeloop",
                Compare(result.estimate, trial, -1));
    }
    if (t < std::max(1, trials / 5)) {  // rendered images are slower: a fifth of the trials
      const Trial trial = MakeTrial(seed, false);
      sim::SceneCameraOptions camera_options;
      camera_options.seed = seed;
      sim::SceneCamera camera(camera_options, sim::MakeLayeredScene(seed));
      std::vector<vision::GrayImage> images;
      for (size_t i = 0; i < trial.truth.cMw.size(); ++i) {
        images.push_back(camera.Render(trial.truth.cMw[i]));
        images.back().name = "image " + std::to_string(i);
      }
      const autocalib::AutocalibrationResult result = autocalib::Autocalibrate(
          trial.truth.fMe, images,
          vision::MakeIntrinsicsWithoutDistortion(camera_options.px, camera_options.py,
                                                  camera_options.u0, camera_options.v0));
      const int origin = result.reconstruction.segment_origin.empty()
                             ? -1
                             : result.reconstruction.segment_origin.front();
      table.Add("layered rendered images (SIFT), eyeloop", Compare(result.estimate, trial, origin));
    }
    std::cerr << "trial " << t + 1 << "/" << trials << " done\n";
  }

  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    csv << "condition,trial,rotation_error_deg,translation_error_mm,lambda_error_percent,"
           "normalized_error,verdict\n";
  }
  std::printf("%-58s %5s %21s %21s %21s %9s  %s\n", "condition", "n", "rotation deg (med/p90)",
              "translation mm", "lambda % ", "NEES med", "verdicts");
  for (const auto& [name, rows] : table.rows) {
    std::vector<double> rotation, translation, lambda, normalized;
    std::map<std::string, int> verdicts;
    for (size_t k = 0; k < rows.size(); ++k) {
      rotation.push_back(rows[k].rotation_deg);
      translation.push_back(rows[k].translation_mm);
      lambda.push_back(rows[k].lambda_percent);
      normalized.push_back(rows[k].normalized_error);
      ++verdicts[rows[k].verdict];
      if (csv.is_open()) {
        csv << name << "," << k << "," << rows[k].rotation_deg << "," << rows[k].translation_mm
            << "," << rows[k].lambda_percent << "," << rows[k].normalized_error << ","
            << rows[k].verdict << "\n";
      }
    }
    std::string verdict_text;
    for (const auto& [verdict, count] : verdicts) {
      verdict_text += verdict + " x" + std::to_string(count) + " ";
    }
    std::printf("%-58s %5zu %10.4f / %8.4f %10.3f / %8.3f %10.3f / %8.3f %9.2f  %s\n", name.c_str(),
                rows.size(), Percentile(rotation, 0.5), Percentile(rotation, 0.9),
                Percentile(translation, 0.5), Percentile(translation, 0.9), Percentile(lambda, 0.5),
                Percentile(lambda, 0.9), Percentile(normalized, 0.5), verdict_text.c_str());
  }
  return 0;
}
