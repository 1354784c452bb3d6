// eyeloop calibrate: hand-eye calibration from robot and camera poses, or from an LCM log of a
// mission (with the camera-to-robot time offset).
#include "app/command.h"
#include "app/estimate_json.h"
#include "app/estimate_summary.h"
#include "app/intrinsics_option.h"
#include "app/option_parser.h"
#include "calib/kronecker.h"
#include "calib/pipeline.h"
#include "calib/robust_mean.h"
#include "calib/subset_estimates.h"
#include "calib/time_offset.h"
#include "core/file_io.h"
#include "core/input_error.h"
#include "io/moveit_samples.h"
#include "io/station_checks.h"
#include "io/stations_csv.h"
#include "io/visp_pose_yaml.h"
#include "peers/peer_methods.h"
#include "recording/log_stations.h"
#include "sim/tag_camera.h"
#include "vision/camera_intrinsics.h"

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>

namespace eyeloop::app {
namespace {

calib::ScaleModel ParseScale(const std::string& name) {
  if (name == "metric") return calib::ScaleModel::kMetric;
  if (name == "common") return calib::ScaleModel::kCommon;
  if (name == "per-motion") return calib::ScaleModel::kPerMotion;
  throw InputError("--scale: unknown value '" + name + "' (valid: metric, common, per-motion)");
}

std::vector<calib::Station> ReadStations(const std::string& input) {
  if (std::filesystem::is_directory(input)) return io::ReadVispPoseFolder(input);
  if (std::filesystem::path(input).extension() == ".json") return io::ReadMoveItSamples(input);
  return io::ReadStationsCsv(input);
}

// The options of an LCM log input (--lcm-log), as typed.
struct LogOptionText {
  std::string path;
  std::string camera_xml, camera_name = "Camera", intrinsics;
  bool sim_camera = false;
  std::string tag_size, tag_id;
  std::string time_offset = "0";
  std::string estimate_time_offset;  // the search range, s; empty: not asked
};

void AddLogOptions(OptionParser& parser, LogOptionText* text) {
  parser.AddOption("lcm-log", "FILE",
                   "instead of INPUT: an LCM log of a mission (lcm-logger's format): the tag is\n"
                   "      detected in every image on EYELOOP_CAMERA_IMAGE, and the robot pose\n"
                   "      (EYELOOP_ROBOT_STATE) interpolated on SE(3) at each image's utime (+ "
                   "--time-offset)",
                   &text->path);
  parser.AddOption("camera-xml", "FILE",
                   "--lcm-log: camera intrinsics, a ViSP camera XML file (images carry none)",
                   &text->camera_xml);
  parser.AddOption("camera-name", "NAME", "--lcm-log: the camera's name in the XML file",
                   &text->camera_name);
  parser.AddOption("intrinsics", "PX,PY,U0,V0",
                   "--lcm-log: camera intrinsics without distortion (pixels), instead of "
                   "--camera-xml",
                   &text->intrinsics);
  parser.AddFlag("sim-camera",
                 "--lcm-log: the simulator's camera (640x480, px = py = 600, principal point "
                 "(320, 240))\n      and tag (36h11 id 0, 0.08 m) instead of --camera-xml or "
                 "--intrinsics",
                 &text->sim_camera);
  parser.AddOption("tag-size", "M",
                   "--lcm-log: edge of the AprilTag 36h11's black border, metres (required "
                   "unless --sim-camera)",
                   &text->tag_size);
  parser.AddOption("tag-id", "N", "--lcm-log: the tag to use (default: the only tag in the image)",
                   &text->tag_id);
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
      {!text.camera_xml.empty(), "camera-xml"},
      {!text.intrinsics.empty(), "intrinsics"},
      {text.sim_camera, "sim-camera"},
      {!text.tag_size.empty(), "tag-size"},
      {!text.tag_id.empty(), "tag-id"},
      {text.time_offset != "0", "time-offset"},
      {!text.estimate_time_offset.empty(), "estimate-time-offset"},
      {text.camera_name != "Camera", "camera-name"}};
  for (const auto& [given, name] : log_only) {
    if (given) throw InputError(std::string("--") + name + " applies only with --lcm-log FILE");
  }
}

recording::LogStationsOptions MakeLogStationsOptions(const LogOptionText& text) {
  recording::LogStationsOptions options;
  if (text.sim_camera + !text.camera_xml.empty() + !text.intrinsics.empty() != 1) {
    throw InputError(
        "--lcm-log needs the camera's intrinsics: give exactly one of --camera-xml FILE, "
        "--intrinsics PX,PY,U0,V0 and --sim-camera");
  }
  if (text.camera_name != "Camera" && text.camera_xml.empty()) {
    throw InputError("--camera-name applies only with --camera-xml FILE");
  }
  const sim::TagCameraOptions simulator;
  if (text.sim_camera) {
    options.intrinsics = vision::MakeIntrinsicsWithoutDistortion(simulator.px, simulator.py,
                                                                 simulator.u0, simulator.v0);
    options.intrinsics.image_width = static_cast<unsigned>(simulator.width);
    options.intrinsics.image_height = static_cast<unsigned>(simulator.height);
    options.tag.tag_size_m = simulator.tag_size_m;
    options.tag.tag_id = simulator.tag_id;
  } else if (!text.intrinsics.empty()) {
    options.intrinsics = ParseIntrinsicsOption(text.intrinsics);
  } else {
    options.intrinsics = vision::LoadCameraIntrinsicsXml(text.camera_xml, text.camera_name);
  }
  if (!text.tag_size.empty()) {
    options.tag.tag_size_m = ParseNumber("tag-size", text.tag_size);
  } else if (!text.sim_camera) {
    throw InputError("--lcm-log needs --tag-size M (or --sim-camera)");
  }
  if (!(options.tag.tag_size_m > 0.0)) throw InputError("--tag-size: must be > 0 metres");
  if (!text.tag_id.empty()) {
    const long id = ParseCount("tag-id", text.tag_id);
    if (id > 586) throw InputError("--tag-id: AprilTag 36h11 ids are 0..586, got " + text.tag_id);
    options.tag.tag_id = static_cast<int>(id);
  }
  options.time_offset_s = ParseNumber("time-offset", text.time_offset);
  return options;
}

// The time offset as asked and as found, for the summary and the JSON.
struct TimeOffsetReport {
  double applied_s = 0.0;  ///< --time-offset
  std::optional<calib::TimeOffsetEstimate> estimate;
  /// applied_s + the estimate when determined.
  std::optional<double> total_s() const {
    if (!estimate || !estimate->offset_s) return std::nullopt;
    return applied_s + *estimate->offset_s;
  }
};

void PrintLogSummary(std::ostream& out, const std::string& path, const recording::LogStations& log,
                     const TimeOffsetReport& offset) {
  const recording::LogCounts& c = log.counts;
  out << "log: " << path << ": " << c.events << " events, " << c.robot_states << " robot states ("
      << c.robot_states_refused << " refused), " << c.images << " images: " << c.detected
      << " with the tag, " << c.images_without_tag << " without, " << c.images_without_robot_pose
      << " without a robot pose around, " << c.images_undecodable << " undecodable; "
      << c.other_channel_events << " events on other channels ignored\n";
  const std::ios::fmtflags flags = out.flags();
  out << std::setprecision(6) << std::fixed;
  if (offset.estimate) {
    const calib::TimeOffsetEstimate& estimate = *offset.estimate;
    if (estimate.determined) {
      out << "time offset: " << *offset.total_s() << " s +- " << *estimate.sigma_s
          << " s (1-sigma; the robot pose of an image stamped t is the one at t + offset)\n";
    } else {
      out << estimate.message << "; stations at the applied offset " << offset.applied_s << " s\n";
    }
  } else if (offset.applied_s != 0.0) {
    out << "time offset: " << offset.applied_s << " s (applied, not estimated)\n";
  }
  out.flags(flags);
}

nlohmann::ordered_json LogToJson(const std::string& path, const recording::LogStations& log,
                                 const TimeOffsetReport& offset) {
  const recording::LogCounts& c = log.counts;
  nlohmann::ordered_json time_offset = {{"applied_s", offset.applied_s},
                                        {"estimated", offset.estimate.has_value()}};
  if (offset.estimate) {
    const calib::TimeOffsetEstimate& estimate = *offset.estimate;
    const std::optional<double> total = offset.total_s();
    time_offset["determined"] = estimate.determined;
    time_offset["offset_s"] = total ? nlohmann::ordered_json(*total) : nlohmann::ordered_json();
    time_offset["sigma_s"] =
        estimate.sigma_s ? nlohmann::ordered_json(*estimate.sigma_s) : nlohmann::ordered_json();
    time_offset["search_range_s"] = estimate.range_s;
    time_offset["cost_decrease"] = estimate.cost_decrease;
    time_offset["message"] = estimate.message;
  }
  time_offset["sign"] =
      "the robot pose of an image stamped t is the one at t + offset (robot clock)";
  std::vector<std::int64_t> image_utimes;
  for (const recording::LogStation& station : log.stations) image_utimes.push_back(station.image_utime);
  return {{"file", path},
          {"events", c.events},
          {"robot_states", c.robot_states},
          {"robot_states_refused", c.robot_states_refused},
          {"images", c.images},
          {"images_with_tag", c.detected},
          {"images_without_tag", c.images_without_tag},
          {"images_without_robot_pose", c.images_without_robot_pose},
          {"images_undecodable", c.images_undecodable},
          {"other_channel_events", c.other_channel_events},
          {"first_robot_utime", log.robot_states.front().utime},
          {"last_robot_utime", log.robot_states.back().utime},
          {"time_offset", time_offset},
          {"station_image_utimes", image_utimes}};
}

}  // namespace

int RunCalibrate(const Arguments& arguments) {
  std::vector<std::string> inputs;
  std::string method = "eyeloop", scale = "metric", json_path, yaml_path;
  std::string subset_size = "3", subset_count = "30", average = "axis-angle",
              estimator = "huber-irls", seed = "1";
  bool eye_to_hand = false, keep_outliers = false;
  LogOptionText log_text;
  OptionParser parser(
      "calibrate [options] INPUT\n   or: eyeloop calibrate [options] --lcm-log FILE "
      "(--camera-xml FILE | --intrinsics PX,PY,U0,V0 |\n           --sim-camera) [--tag-size M] "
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
      "determine nothing (or not what --visp-yaml needs).");
  parser.AddPositionals(
      "INPUT",
      "a CSV file with the header fMe_tx,fMe_ty,fMe_tz,fMe_qw,fMe_qx,fMe_qy,fMe_qz,cMo_tx,...,"
      "cMo_qz\n      (metres, unit quaternions w x y z), a folder of ViSP pose files "
      "(pose_fPe_%d.yaml or\n      pose_rPe_%d.yaml with pose_cPo_%d.yaml), or MoveIt's "
      "pose_samples.json; or none with --lcm-log",
      &inputs, 0);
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
  AddLogOptions(parser, &log_text);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;
  const bool from_log = !log_text.path.empty();
  if (from_log && !inputs.empty()) {
    throw InputError("give either INPUT or --lcm-log FILE, not both");
  }
  if (!from_log) {
    if (inputs.size() != 1) {
      throw InputError("expected exactly one INPUT (or --lcm-log FILE), got " +
                       std::to_string(inputs.size()));
    }
    ForbidWithoutLog(log_text);
  }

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
  const peers::PeerMethod peer =
      is_peer ? peers::ParsePeerMethod(method) : peers::PeerMethod::kVisp;
  if (is_peer && options.scale != calib::ScaleModel::kMetric) {
    throw InputError("--scale " + scale + " needs method eyeloop, linear or subset-mean; " +
                     method + " assumes metric camera poses");
  }
  std::optional<recording::LogStationsOptions> log_options;
  std::optional<double> offset_range_s;
  if (from_log) {
    log_options = MakeLogStationsOptions(log_text);
    if (!log_text.estimate_time_offset.empty()) {
      offset_range_s = ParseNumber("estimate-time-offset", log_text.estimate_time_offset);
      if (!(*offset_range_s > 0.0)) {
        throw InputError("--estimate-time-offset: the search range must be > 0 seconds");
      }
    }
  }

  const auto solve = [&](const std::vector<calib::Station>& input_stations) {
    const std::vector<calib::Station> stations =
        eye_to_hand ? calib::ToEyeInHandForm(input_stations) : input_stations;
    if (method == "eyeloop") return calib::Calibrate(stations, options);
    if (method == "linear") {
      calib::LinearOptions linear;
      linear.scale = options.scale;
      return calib::SolveLinear(stations, linear);
    }
    if (method == "subset-mean") {
      calib::SubsetOptions subsets = options.subsets;
      subsets.linear.scale = options.scale;
      return calib::SubsetMean(stations, subsets, mean_options);
    }
    return peers::CalibrateWithPeer(stations, peer);
  };

  std::optional<recording::LogStations> log;
  std::vector<calib::Station> stations;
  if (from_log) {
    log = recording::ReadLogStations(log_text.path, *log_options);
    stations = recording::RetimedStations(*log, 0.0);
    if (static_cast<int>(stations.size()) < io::kMinimumStations) {
      PrintLogSummary(std::cout, log_text.path, *log, {});
      throw InputError(log_text.path + ": " + std::to_string(stations.size()) +
                       " images with the tag and a robot pose; calibration needs at least " +
                       std::to_string(io::kMinimumStations));
    }
  } else {
    stations = ReadStations(inputs[0]);
  }
  calib::HandEyeEstimate estimate = solve(stations);

  TimeOffsetReport offset;
  if (log_options) offset.applied_s = log_options->time_offset_s;
  if (offset_range_s) {
    if (!estimate.IsTranslationUsable()) {
      calib::TimeOffsetEstimate undetermined;
      undetermined.range_s = *offset_range_s;
      undetermined.message =
          "time offset not determined: it needs the hand-eye transform fully determined at the "
          "applied offset, and the verdict there is " +
          calib::ToString(estimate.observability);
      offset.estimate = undetermined;
    } else {
      // The inliers at the applied offset, their robot poses re-interpolated at each offset.
      std::vector<int> inliers = estimate.inliers;
      if (inliers.empty()) {  // the method does not say
        for (int i = 0; i < static_cast<int>(stations.size()); ++i) inliers.push_back(i);
      }
      const calib::StationsAtOffset inliers_at = [&](double offset_s) {
        const std::vector<calib::Station> all = recording::RetimedStations(*log, offset_s);
        std::vector<calib::Station> selected;
        for (const int i : inliers) selected.push_back(all[i]);
        return selected;
      };
      calib::TimeOffsetOptions offset_options;
      offset_options.range_s = *offset_range_s;
      offset_options.eye_to_hand = eye_to_hand;
      offset.estimate = calib::EstimateTimeOffset(inliers_at, estimate.eMc, offset_options);
      if (offset.estimate->determined) {
        stations = recording::RetimedStations(*log, *offset.estimate->offset_s);
        estimate = solve(stations);
      }
    }
  }

  EstimateJsonContext context;
  context.eye_to_hand = eye_to_hand;
  context.scale_requested = options.scale != calib::ScaleModel::kMetric;
  context.station_count = static_cast<int>(stations.size());
  if (log) PrintLogSummary(std::cout, log_text.path, *log, offset);
  PrintSummary(std::cout, estimate, context);
  if (!json_path.empty()) {
    nlohmann::ordered_json json = EstimateToJson(estimate, context);
    if (log) json["log"] = LogToJson(log_text.path, *log, offset);
    eyeloop::WriteFileAtomically(json_path, json.dump(2) + "\n");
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
    io::WriteVispPose(yaml_path, estimate.eMc);
    std::cout << "wrote " << yaml_path << "\n";
  }
  return kExitOk;
}

}  // namespace eyeloop::app
