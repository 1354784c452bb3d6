// eyeloop calibrate: hand-eye calibration from robot and camera poses, or from an LCM log of a
// mission (with the camera-to-robot time offset).
#include "app/calibrate_command.h"
#include "app/calibrate_log.h"
#include "app/calibrate_streams.h"
#include "app/command.h"
#include "app/estimate_json.h"
#include "app/estimate_summary.h"
#include "app/export_option.h"
#include "app/option_groups.h"
#include "app/option_parser.h"
#include "app/progress_line.h"
#include "app/station_detections.h"
#include "app/station_residuals_report.h"
#include "calib/kronecker.h"
#include "calib/pipeline.h"
#include "calib/robust_mean.h"
#include "calib/subset_estimates.h"
#include "core/file_io.h"
#include "core/input_error.h"
#include "core/json_file.h"
#include "core/text.h"
#include "io/moveit_samples.h"
#include "io/station_checks.h"
#include "io/stations_csv.h"
#include "io/visp_pose_yaml.h"

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>

namespace eyeloop::app {
namespace {

// The bounds of the options' values: beyond them a value is a typing error, and would cost
// time and memory in proportion.
constexpr long long kMaxSubsetSize = 1000;
constexpr long long kMaxSubsets = 100000;

calib::ScaleModel ParseScale(const std::string& name) {
  if (name == "metric") return calib::ScaleModel::kMetric;
  if (name == "common") return calib::ScaleModel::kCommon;
  if (name == "per-motion") return calib::ScaleModel::kPerMotion;
  throw InputError("--scale: unknown value '" + name + "' (valid: metric, common, per-motion)");
}

// The stations of INPUT and, for a pose folder that `eyeloop poses` wrote, what it saw in each
// station's image.
std::vector<calib::Station> ReadStations(const std::string& input,
                                         const io::PoseFolderPatterns& patterns,
                                         std::optional<StationDetections>* detections) {
  if (std::filesystem::is_directory(input)) {
    std::vector<long> indices;
    std::vector<calib::Station> stations = io::ReadVispPoseFolder(input, &indices, patterns);
    *detections = ReadStationDetections(input, indices);
    return stations;
  }
  if (!patterns.robot.empty() || !patterns.camera.empty()) {
    throw InputError(input +
                     ": --robot-pattern and --camera-pattern name the files of a folder, "
                     "and this is not one");
  }
  if (std::filesystem::path(input).extension() == ".json") return io::ReadMoveItSamples(input);
  return io::ReadStationsCsv(input);
}

void AddLogOptions(OptionParser& parser, LogOptionText* text) {
  parser.AddOption("lcm-log", "FILE",
                   "instead of INPUT: an LCM log of a mission (lcm-logger's format): the tag is\n"
                   "      detected in every image on EYELOOP_CAMERA_IMAGE, and the robot pose\n"
                   "      (EYELOOP_ROBOT_STATE) interpolated on SE(3) at each image's utime (+ "
                   "--time-offset)",
                   &text->path);
  const std::string context = "--lcm-log: ";
  AddIntrinsicsOption(parser, &text->intrinsics, context);
  AddCameraNameOption(parser, &text->camera_name, context);
  AddSimCameraFlag(parser, &text->sim_camera, context);
  AddTagSizeOption(parser, &text->tag_size, context, "required unless --sim-camera");
  AddTagIdOption(parser, &text->tag_id, context);
  parser.AddOption("time-offset", "S",
                   "--lcm-log: the robot pose of an image stamped t is the one at t + S "
                   "(seconds; positive:\n      the images are stamped early)",
                   &text->time_offset);
  parser.AddOption("estimate-time-offset", "RANGE_S",
                   "--lcm-log: also estimate the camera-to-robot time offset within "
                   "+-RANGE_S seconds of\n      --time-offset (e.g. 0.1), then calibrate at "
                   "the estimated offset",
                   &text->estimate_time_offset);
}

void ForbidWithoutLog(const LogOptionText& text) {
  const std::pair<bool, const char*> log_only[] = {
      {!text.intrinsics.empty(), "intrinsics"},
      {text.sim_camera, "sim-camera"},
      {!text.tag_size.empty(), "tag-size"},
      {!text.tag_id.empty(), "tag-id"},
      {text.time_offset != "0", "time-offset"},
      {!text.estimate_time_offset.empty(), "estimate-time-offset"},
      {text.camera_name != kDefaultCameraName, "camera-name"}};
  for (const auto& [given, name] : log_only) {
    if (given) throw InputError(std::string("--") + name + " applies only with --lcm-log FILE");
  }
}

// Every option of the command, as typed.
struct CalibrateOptionText {
  std::vector<std::string> inputs;
  std::string method = "eyeloop", scale = "metric", json_path, yaml_path;
  std::string subset_size = "3", subset_count = "30", average = "axis-angle",
              estimator = "huber-irls", seed;
  bool eye_to_hand = false, keep_outliers = false, quiet = false;
  LogOptionText log;
  ExportOptionText exports;
  io::PoseFolderPatterns patterns;
  StreamOptionText streams;
};

void AddCalibrateOptions(OptionParser& parser, CalibrateOptionText* text) {
  parser.AddPositionals(
      "INPUT",
      "a CSV file with the header fMe_tx,fMe_ty,fMe_tz,fMe_qw,fMe_qx,fMe_qy,fMe_qz,cMo_tx,...,"
      "cMo_qz\n      (metres, unit quaternions w x y z), a folder of ViSP pose files "
      "(pose_fPe_%d.yaml or\n      pose_rPe_%d.yaml with pose_cPo_%d.yaml, any prefix, or "
      "--robot-pattern and --camera-pattern), or MoveIt's "
      "pose_samples.json; or none with --lcm-log",
      &text->inputs, 0);
  parser.AddOption("robot-pattern", "PATTERN",
                   "INPUT a folder: the robot pose files, one %d for the index, e.g. "
                   "'franka_pose_rPe_%d.yaml'\n      (default: the folder's one series "
                   "<prefix>pose_fPe_%d.yaml or <prefix>pose_rPe_%d.yaml)",
                   &text->patterns.robot);
  parser.AddOption("camera-pattern", "PATTERN",
                   "INPUT a folder: the camera pose files, e.g. 'franka_pose_cPo_%d.yaml' "
                   "(default: the folder's\n      <prefix>pose_cPo_%d.yaml, the robot files' "
                   "prefix first)",
                   &text->patterns.camera);
  parser.AddOption("method", "NAME",
                   "eyeloop | linear (RR-3507's method alone) | subset-mean (RR-3507's robust "
                   "mean of\n      subset estimates, 3.3) | opencv-tsai | opencv-park | "
                   "opencv-horaud | opencv-andreff |\n      opencv-daniilidis | visp",
                   &text->method);
  parser.AddFlag("eye-to-hand", "fixed camera, target on the end-effector: solve for fMc and eMo",
                 &text->eye_to_hand);
  parser.AddOption("scale", "MODEL",
                   "metric | common (camera translations up to one unknown factor, eq. 4.3) | "
                   "per-motion (one\n      factor per consecutive motion, eq. 4.4)",
                   &text->scale);
  parser.AddOption("json", "FILE", "write the result as JSON", &text->json_path);
  parser.AddOption("visp-yaml", "FILE",
                   "write eMc (fMc) as a vpPoseVector YAML that vpPoseVector::loadYAML reads",
                   &text->yaml_path);
  AddExportOptions(parser, &text->exports);
  parser.AddFlag("quiet",
                 "no progress line on standard error (shown only when it is a terminal: "
                 "--lcm-log's images, the time-offset search)",
                 &text->quiet);
  parser.AddFlag("keep-outliers", "do not look for wrong stations (eyeloop method)",
                 &text->keep_outliers);
  parser.AddOption("subset-size", "K", "stations per random subset (subset-mean, robust start)",
                   &text->subset_size);
  parser.AddOption("subsets", "N", "number of random subsets", &text->subset_count);
  parser.AddOption("average", "KIND", "subset-mean rotation averaging: rpy | axis-angle",
                   &text->average);
  parser.AddOption("estimator", "NAME",
                   "subset-mean location estimator: mean | median | huber-newton | huber-irls",
                   &text->estimator);
  AddSeedOption(parser, &text->seed, "the random subsets");
  AddLogOptions(parser, &text->log);
  parser.AddOption("robot-stream", "FILE",
                   "instead of INPUT: the robot's time-stamped poses fMe, a CSV (the ETH "
                   "hand_eye_calibration layout\n      t,x,y,z,qx,qy,qz,qw without a header, or "
                   "named columns t_s|t_us|t_ns, x, y, z, qw, qx, qy, qz),\n      with "
                   "--camera-stream: the camera-to-robot time offset is estimated (within "
                   "--time-offset +-\n      --estimate-time-offset, default 1 s), and the "
                   "stations chosen among the camera's poses",
                   &text->streams.robot_path);
  parser.AddOption("camera-stream", "FILE",
                   "the camera's time-stamped target poses cMo, in the same layouts, at its own "
                   "rate and clock",
                   &text->streams.camera_path);
  parser.AddOption("stream-stations", "N",
                   "with the streams: how many stations to choose, spread over the poses",
                   &text->streams.stations);
}

// The options checked and converted, before any input is read.
struct CalibrateSettings {
  std::string input;     ///< empty with --lcm-log
  std::string log_path;  ///< --lcm-log
  std::string method;
  std::string json_path, yaml_path;
  bool eye_to_hand = false;
  bool quiet = false;
  calib::PipelineOptions pipeline;
  calib::RobustMeanOptions mean;
  PeerSolver peer;  ///< set for a peer method
  LogOptionText log;
  ExportOptionText exports;
  io::PoseFolderPatterns patterns;
  StreamOptionText streams;  ///< set with --robot-stream and --camera-stream
  double stream_offset_s = 0.0, stream_range_s = 1.0;
};

CalibrateSettings MakeCalibrateSettings(const CalibrateOptionText& text,
                                        const CalibrateBackends& backends) {
  CalibrateSettings settings;
  const bool from_log = !text.log.path.empty();
  if (from_log && !backends.log) throw NeedsFullExecutable();
  if (from_log && !text.inputs.empty()) {
    throw InputError("give either INPUT or --lcm-log FILE, not both");
  }
  const bool from_streams = !text.streams.robot_path.empty() || !text.streams.camera_path.empty();
  if (from_streams) {
    if (from_log || !text.inputs.empty()) {
      throw InputError("give either INPUT, --lcm-log FILE or --robot-stream and --camera-stream");
    }
    LogOptionText others = text.log;
    others.time_offset = "0";
    others.estimate_time_offset.clear();
    ForbidWithoutLog(others);
    settings.streams = text.streams;
    settings.stream_offset_s =
        ParseNumberInRange("time-offset", text.log.time_offset, -1e6, 1e6, "s");
    settings.stream_range_s =
        text.log.estimate_time_offset.empty()
            ? 1.0
            : ParseNumberInRange("estimate-time-offset", text.log.estimate_time_offset, 0.01, 100.0,
                                 "s");
  } else if (text.streams.stations != StreamOptionText().stations) {
    throw InputError("--stream-stations applies only with --robot-stream and --camera-stream");
  }
  if (!from_log && !from_streams) {
    if (text.inputs.size() != 1) {
      throw InputError("expected exactly one INPUT (or --lcm-log FILE), got " +
                       std::to_string(text.inputs.size()));
    }
    ForbidWithoutLog(text.log);
    settings.input = text.inputs[0];
  }
  settings.log_path = text.log.path;
  settings.method = text.method;
  settings.json_path = text.json_path;
  settings.yaml_path = text.yaml_path;
  settings.eye_to_hand = text.eye_to_hand;
  settings.quiet = text.quiet;

  calib::PipelineOptions& options = settings.pipeline;
  options.scale = ParseScale(text.scale);
  options.reject_outliers = !text.keep_outliers;
  options.subsets.subset_size = static_cast<int>(
      ParseInteger("subset-size", text.subset_size, 3, kMaxSubsetSize, "stations"));
  // One subset has no spread to average over: the subset mean needs two at least.
  options.subsets.subset_count =
      static_cast<int>(ParseInteger("subsets", text.subset_count, 2, kMaxSubsets));
  options.subsets.seed = ParseSeed(text.seed);
  settings.mean.rotation = calib::ParseRotationParameterization(text.average);
  settings.mean.estimator = calib::ParseLocationEstimator(text.estimator);
  const std::string& method = text.method;
  if (method != "eyeloop" && method != "linear" && method != "subset-mean") {
    if (!backends.peer) throw NeedsFullExecutable();
    settings.peer = backends.peer(method);
    if (options.scale != calib::ScaleModel::kMetric) {
      throw InputError("--scale " + text.scale + " needs method eyeloop, linear or subset-mean; " +
                       method + " assumes metric camera poses");
    }
  }
  settings.log = text.log;
  CheckExportOptions(text.exports);
  settings.exports = text.exports;
  if (from_log && (!text.patterns.robot.empty() || !text.patterns.camera.empty())) {
    throw InputError(
        "--robot-pattern and --camera-pattern name the files of a folder INPUT, not "
        "of --lcm-log");
  }
  settings.patterns = text.patterns;
  return settings;
}

// One solve of the chosen method.
calib::HandEyeEstimate Solve(const CalibrateSettings& settings,
                             const std::vector<calib::Station>& input_stations) {
  const std::vector<calib::Station> stations =
      settings.eye_to_hand ? calib::ToEyeInHandForm(input_stations) : input_stations;
  if (settings.peer) return settings.peer(stations);
  if (settings.method == "eyeloop") return calib::Calibrate(stations, settings.pipeline);
  if (settings.method == "linear") {
    calib::LinearOptions linear;
    linear.scale = settings.pipeline.scale;
    return calib::SolveLinear(stations, linear);
  }
  calib::SubsetOptions subsets = settings.pipeline.subsets;
  subsets.linear.scale = settings.pipeline.scale;
  return calib::SubsetMean(stations, subsets, settings.mean);
}

// What the command found: the stations solved, the estimate, and with --lcm-log the log's
// summary and JSON.
struct Calibration {
  std::vector<calib::Station> stations;
  std::optional<StationDetections> detections;
  calib::HandEyeEstimate estimate;
  std::optional<LogCalibration> log;
  std::optional<StreamCalibration> streams;
};

Calibration CalibrateFromInput(const CalibrateSettings& settings,
                               const CalibrateBackends& backends) {
  Calibration calibration;
  ProgressLine progress(std::cerr, "eyeloop calibrate", ProgressLine::ForTerminal(settings.quiet));
  if (!settings.streams.robot_path.empty() || !settings.streams.camera_path.empty()) {
    StreamCalibration& streams = calibration.streams.emplace(CalibrateFromStreams(
        settings.streams, settings.stream_offset_s, settings.stream_range_s, settings.eye_to_hand,
        [&](const std::vector<calib::Station>& stations) { return Solve(settings, stations); },
        progress.Callback()));
    calibration.stations = streams.stations;
    calibration.estimate = streams.estimate;
    return calibration;
  }
  if (settings.log_path.empty()) {
    calibration.stations = ReadStations(settings.input, settings.patterns, &calibration.detections);
    calibration.estimate = Solve(settings, calibration.stations);
    return calibration;
  }
  LogCalibration& log = calibration.log.emplace(backends.log(
      settings.log, settings.eye_to_hand,
      [&](const std::vector<calib::Station>& stations) { return Solve(settings, stations); },
      std::cout, progress.Callback()));
  calibration.stations = log.stations;
  calibration.estimate = log.estimate;
  return calibration;
}

// The summary, the JSON and the ViSP YAML; returns the exit code.
int Report(const CalibrateSettings& settings, const Calibration& calibration) {
  const calib::HandEyeEstimate& estimate = calibration.estimate;
  EstimateJsonContext context;
  context.eye_to_hand = settings.eye_to_hand;
  context.scale_requested = settings.pipeline.scale != calib::ScaleModel::kMetric;
  context.station_count = static_cast<int>(calibration.stations.size());
  if (calibration.log) std::cout << calibration.log->summary;
  if (calibration.streams) std::cout << calibration.streams->summary;
  PrintSummary(std::cout, estimate, context);
  if (calibration.detections) {
    PrintStationDetections(std::cout, *calibration.detections, estimate.outliers);
  }
  const std::vector<calib::StationResidual> residuals = calib::StationResiduals(
      settings.eye_to_hand ? calib::ToEyeInHandForm(calibration.stations) : calibration.stations,
      estimate);
  PrintStationResiduals(std::cout, residuals);
  if (!settings.json_path.empty()) {
    nlohmann::ordered_json json = EstimateToJson(estimate, context);
    if (calibration.log) json["log"] = calibration.log->json;
    if (calibration.streams) json["streams"] = calibration.streams->json;
    if (!residuals.empty()) json["station_residuals"] = StationResidualsToJson(residuals);
    if (calibration.detections) {
      json["detections"] = StationDetectionsToJson(*calibration.detections, estimate.outliers);
    }
    eyeloop::WriteFileAtomically(settings.json_path, JsonFileText(json));
    std::cout << "wrote " << settings.json_path << "\n";
  }
  if (!estimate.IsRotationUsable()) return kExitUndetermined;
  if (!settings.yaml_path.empty()) {
    if (!estimate.IsTranslationUsable()) {
      std::cerr << "eyeloop calibrate: not writing " << settings.yaml_path
                << ": a vpPoseVector needs the whole transform, and the translation is not "
                   "determined\n";
      return kExitUndetermined;
    }
    io::WriteVispPose(settings.yaml_path, estimate.eMc);
    std::cout << "wrote " << settings.yaml_path << "\n";
  }
  if (!WriteExports(settings.exports, estimate, settings.eye_to_hand, std::cout, std::cerr)) {
    return kExitUndetermined;
  }
  return kExitOk;
}

}  // namespace

int RunCalibrateWith(const Arguments& arguments, const CalibrateBackends& backends) {
  CalibrateOptionText text;
  OptionParser parser(
      "calibrate [options] INPUT\n   or: eyeloop calibrate [options] --lcm-log FILE "
      "(--intrinsics FILE|PX,PY,U0,V0 |\n           --sim-camera) [--tag-size M] "
      "[--time-offset S] [--estimate-time-offset RANGE_S]",
      "Estimates the hand-eye transform eMc (camera pose in the end-effector frame), or fMc and\n"
      "eMo with --eye-to-hand, from robot poses fMe and target poses cMo. The default method is\n"
      "eyeloop's pipeline: the linear method of Andreff, Espiau and Horaud (INRIA RR-3507) with\n"
      "its observability verdict, outlier stations found and excluded, then the maximum-\n"
      "likelihood estimate with noise levels estimated from the data and its covariance.\n"
      "With --lcm-log, the stations come from a recorded mission: one per image in which the\n"
      "tag is found, with the robot pose interpolated at the image's time; the JSON then has a\n"
      "\"log\" section (counts, time offset). --estimate-time-offset finds the constant offset\n"
      "between the camera's and the robot's stamps that makes the stations most consistent,\n"
      "with its 1-sigma, or says that the motion does not determine it.\n"
      "Exit codes: 0 ok (the verdict says what is determined), 2 bad input, 3 the data\n"
      "determine nothing (or not what --visp-yaml or --export needs).");
  AddCalibrateOptions(parser, &text);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;
  const CalibrateSettings settings = MakeCalibrateSettings(text, backends);
  return Report(settings, CalibrateFromInput(settings, backends));
}

}  // namespace eyeloop::app
