// eyeloop calibrate: hand-eye calibration from robot and camera poses.
#include "app/command.h"
#include "app/estimate_json.h"
#include "app/estimate_summary.h"
#include "app/option_parser.h"
#include "calib/input_error.h"
#include "calib/kronecker.h"
#include "calib/peer_methods.h"
#include "calib/pipeline.h"
#include "calib/robust_mean.h"
#include "calib/station_io.h"
#include "calib/subset_estimates.h"

#include <filesystem>
#include <iostream>

namespace eyeloop::app {
namespace {

calib::ScaleModel ParseScale(const std::string& name) {
  if (name == "metric") return calib::ScaleModel::kMetric;
  if (name == "common") return calib::ScaleModel::kCommon;
  if (name == "per-motion") return calib::ScaleModel::kPerMotion;
  throw InputError("--scale: unknown value '" + name + "' (valid: metric, common, per-motion)");
}

std::vector<calib::Station> ReadStations(const std::string& input) {
  if (std::filesystem::is_directory(input)) return calib::ReadVispPoseFolder(input);
  if (std::filesystem::path(input).extension() == ".json") return calib::ReadMoveItSamples(input);
  return calib::ReadStationsCsv(input);
}

}  // namespace

int RunCalibrate(const Arguments& arguments) {
  std::vector<std::string> inputs;
  std::string method = "eyeloop", scale = "metric", json_path, yaml_path;
  std::string subset_size = "3", subset_count = "30", average = "axis-angle",
              estimator = "huber-irls", seed = "1";
  bool eye_to_hand = false, keep_outliers = false;
  OptionParser parser(
      "calibrate [options] INPUT",
      "Estimates the hand-eye transform eMc (camera pose in the end-effector frame), or fMc and\n"
      "eMo with --eye-to-hand, from robot poses fMe and target poses cMo. The default method is\n"
      "eyeloop's pipeline: the linear method of Andreff, Espiau and Horaud (INRIA RR-3507) with\n"
      "its observability verdict, outlier stations found and excluded, then the maximum-\n"
      "likelihood estimate with noise levels estimated from the data and its covariance.\n"
      "Exit codes: 0 ok (the verdict says what is determined), 2 bad input, 3 the data\n"
      "determine nothing (or not what --visp-yaml needs).");
  parser.AddPositionals(
      "INPUT",
      "a CSV file with the header fMe_tx,fMe_ty,fMe_tz,fMe_qw,fMe_qx,fMe_qy,fMe_qz,cMo_tx,...,"
      "cMo_qz\n      (metres, unit quaternions w x y z), a folder of ViSP pose files "
      "(pose_fPe_%d.yaml or\n      pose_rPe_%d.yaml with pose_cPo_%d.yaml), or MoveIt's "
      "pose_samples.json",
      &inputs, 1);
  parser.AddOption("method", "NAME",
                   "eyeloop | linear (the seed's method alone) | subset-mean (the seed's robust "
                   "mean of\n      subset estimates, 3.3) | opencv-tsai | opencv-park | "
                   "opencv-horaud | opencv-andreff |\n      opencv-daniilidis | visp",
                   &method);
  parser.AddFlag("eye-to-hand", "fixed camera, target on the end-effector: solve for fMc and eMo",
                 &eye_to_hand);
  parser.AddOption("scale", "MODEL",
                   "metric | common (camera translations up to one unknown factor, eq. 4.3) | "
                   "per-motion (one\n      factor per consecutive motion, eq. 4.4)",
                   &scale);
  parser.AddOption("json", "FILE", "write the result as JSON", &json_path);
  parser.AddOption("visp-yaml", "FILE",
                   "write eMc (fMc) as a vpPoseVector YAML that vpPoseVector::loadYAML reads",
                   &yaml_path);
  parser.AddFlag("keep-outliers", "do not look for wrong stations (eyeloop method)",
                 &keep_outliers);
  parser.AddOption("subset-size", "K", "stations per random subset (subset-mean, robust start)",
                   &subset_size);
  parser.AddOption("subsets", "N", "number of random subsets", &subset_count);
  parser.AddOption("average", "KIND", "subset-mean rotation averaging: rpy | axis-angle", &average);
  parser.AddOption("estimator", "NAME",
                   "subset-mean location estimator: mean | median | huber-newton | huber-irls",
                   &estimator);
  parser.AddOption("seed", "S", "seed of the random subsets", &seed);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;
  if (inputs.size() != 1)
    throw InputError("expected exactly one INPUT, got " + std::to_string(inputs.size()));

  calib::PipelineOptions options;
  options.scale = ParseScale(scale);
  options.reject_outliers = !keep_outliers;
  options.subsets.subset_size = static_cast<int>(ParseCount("subset-size", subset_size));
  options.subsets.subset_count = static_cast<int>(ParseCount("subsets", subset_count));
  options.subsets.seed = static_cast<std::uint32_t>(ParseCount("seed", seed));
  if (options.subsets.subset_size < 3) throw InputError("--subset-size: at least 3 stations");
  calib::RobustMeanOptions mean_options;
  mean_options.rotation = calib::ParseRotationParameterization(average);
  mean_options.estimator = calib::ParseLocationEstimator(estimator);
  const bool is_peer = method != "eyeloop" && method != "linear" && method != "subset-mean";
  const calib::PeerMethod peer =
      is_peer ? calib::ParsePeerMethod(method) : calib::PeerMethod::kVisp;
  if (is_peer && options.scale != calib::ScaleModel::kMetric) {
    throw InputError("--scale " + scale + " needs method eyeloop, linear or subset-mean; " +
                     method + " assumes metric camera poses");
  }

  const std::vector<calib::Station> input_stations = ReadStations(inputs[0]);
  const std::vector<calib::Station> stations =
      eye_to_hand ? calib::ToEyeInHandForm(input_stations) : input_stations;

  calib::HandEyeEstimate estimate;
  if (method == "eyeloop") {
    estimate = calib::Calibrate(stations, options);
  } else if (method == "linear") {
    calib::LinearOptions linear;
    linear.scale = options.scale;
    estimate = calib::SolveLinear(stations, linear);
  } else if (method == "subset-mean") {
    options.subsets.linear.scale = options.scale;
    estimate = calib::SubsetMean(stations, options.subsets, mean_options);
  } else {
    estimate = calib::CalibrateWithPeer(stations, peer);
  }

  EstimateJsonContext context;
  context.eye_to_hand = eye_to_hand;
  context.scale_requested = options.scale != calib::ScaleModel::kMetric;
  context.station_count = static_cast<int>(stations.size());
  PrintSummary(std::cout, estimate, context);
  if (!json_path.empty()) {
    calib::WriteFileAtomically(json_path, EstimateToJson(estimate, context).dump(2) + "\n");
    std::cout << "wrote " << json_path << "\n";
  }
  if (estimate.observability == calib::Observability::kUnobservable) return kExitUndetermined;
  if (!yaml_path.empty()) {
    if (!estimate.IsTranslationUsable()) {
      std::cerr << "eyeloop calibrate: not writing " << yaml_path
                << ": a vpPoseVector needs the whole transform, and the translation is not "
                   "determined\n";
      return kExitUndetermined;
    }
    calib::WriteVispPose(yaml_path, estimate.eMc);
    std::cout << "wrote " << yaml_path << "\n";
  }
  return kExitOk;
}

}  // namespace eyeloop::app
