#include "app/calibrate_log.h"

#include "app/calibrate_time_offset.h"
#include "app/drop_log.h"
#include "app/intrinsics_option.h"
#include "app/option_groups.h"
#include "app/option_parser.h"
#include "app/simulator_defaults.h"
#include "core/input_error.h"
#include "core/text.h"
#include "io/station_checks.h"
#include "recording/log_stations.h"
#include "vision/camera_intrinsics.h"

#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

namespace eyeloop::app {
namespace {

// A camera-to-robot time offset is a fraction of a second: a larger one, or a larger search,
// is a typing error, and would search a span no log covers (s).
constexpr double kMaxTimeOffsetS = 1.0;

recording::LogStationsOptions MakeLogStationsOptions(const LogOptionText& text) {
  recording::LogStationsOptions options;
  if (text.sim_camera == !text.intrinsics.empty()) {
    throw InputError(
        "--lcm-log needs the camera's intrinsics: give exactly one of --intrinsics "
        "FILE|PX,PY,U0,V0 and --sim-camera");
  }
  if (text.camera_name != kDefaultCameraName && text.intrinsics.empty()) {
    throw InputError("--camera-name applies only with --intrinsics FILE");
  }
  if (text.sim_camera) {
    options.intrinsics = SimulatorCameraIntrinsics();
    const vision::AprilTagOptions simulator_tag = SimulatorTag();
    options.tag.tag_size_m = simulator_tag.tag_size_m;
    options.tag.tag_id = simulator_tag.tag_id;
  } else {
    vision::IntrinsicsSelection selection;
    selection.camera_name = text.camera_name;
    options.intrinsics = ParseIntrinsicsOption(text.intrinsics, selection);
  }
  if (!text.tag_size.empty()) {
    options.tag.tag_size_m = ParseTagSize(text.tag_size);
  } else if (!text.sim_camera) {
    throw InputError("--lcm-log needs --tag-size M (or --sim-camera)");
  }
  if (!text.tag_id.empty()) options.tag.tag_id = ParseTagId(text.tag_id);
  options.time_offset_s =
      ParseNumberInRange("time-offset", text.time_offset, -kMaxTimeOffsetS, kMaxTimeOffsetS, "s");
  return options;
}

void PrintLogSummary(std::ostream& out, const std::string& path, const recording::LogStations& log,
                     const TimeOffsetReport& offset) {
  const recording::LogCounts& c = log.counts;
  out << "log: " << path << ": " << c.events << " events, " << c.robot_states << " robot states ("
      << c.robot_states_refused << " refused), " << c.images << " images: " << c.detected
      << " with the tag, " << c.images_without_tag << " without, " << c.images_without_robot_pose
      << " without a robot pose around, " << c.images_undecodable << " undecodable; "
      << c.other_channel_events << " events on other channels ignored\n";
  out << "camera intrinsics: "
      << (c.camera_intrinsics_confirmed
              ? "the camera stated its own (" + std::to_string(c.camera_infos) +
                    " camera_info), agreeing with --intrinsics"
              : std::string("not stated by the camera in the log; --intrinsics taken as they are"))
      << "\n";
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
          {"camera_infos", c.camera_infos},
          {"camera_intrinsics", c.camera_intrinsics_confirmed ? "confirmed" : "not_stated"},
          {"events_rejected", DropCountsToJson(c.rejected)},
          {"unreadable",
           {{"regions", log.read.unreadable_regions},
            {"bytes_skipped", log.read.bytes_skipped},
            {"events_lost", log.read.events_lost}}},
          {"first_robot_utime", log.robot_states.front().utime},
          {"last_robot_utime", log.robot_states.back().utime},
          {"time_offset", TimeOffsetToJson(offset)},
          {"station_image_utimes", image_utimes}};
}

}  // namespace

LogCalibration CalibrateFromLog(const LogOptionText& text, bool eye_to_hand,
                                const StationSolver& solve, std::ostream& out,
                                const ProgressCallback& progress) {
  recording::LogStationsOptions options = MakeLogStationsOptions(text);
  options.progress = progress;
  std::optional<double> range_s;
  if (!text.estimate_time_offset.empty()) {
    range_s = ParseNumber("estimate-time-offset", text.estimate_time_offset);
    if (!(*range_s > 0.0)) {
      throw InputError("--estimate-time-offset: the search range must be > 0 seconds");
    }
    if (!(*range_s <= kMaxTimeOffsetS)) {
      throw InputError("--estimate-time-offset: the search range must be at most " +
                       ShortNumber(kMaxTimeOffsetS) + " s (a camera-to-robot offset is a "
                       "fraction of a second), got " + text.estimate_time_offset);
    }
  }
  const recording::LogStations log = recording::ReadLogStations(text.path, options);
  if (log.read.any_skipped()) {
    std::cerr << "eyeloop calibrate: warning: " << text.path << ": "
              << recording::DescribeSkipped(log.read) << "; " << log.read.events
              << " readable events used\n";
  }
  LogCalibration calibration;
  calibration.stations = recording::RetimedStations(log, 0.0);
  if (static_cast<int>(calibration.stations.size()) < io::kMinimumStations) {
    PrintLogSummary(out, text.path, log, {});
    throw InputError(text.path + ": " + std::to_string(calibration.stations.size()) +
                     " images with the tag and a robot pose; calibration needs at least " +
                     std::to_string(io::kMinimumStations));
  }
  calibration.estimate = solve(calibration.stations);
  TimeOffsetReport offset;
  offset.applied_s = options.time_offset_s;
  if (range_s) {
    TimeOffsetResolution resolved = ResolveAtEstimatedTimeOffset(
        [&](double offset_s) { return recording::RetimedStations(log, offset_s); },
        std::move(calibration.stations), std::move(calibration.estimate), solve,
        options.time_offset_s, *range_s, eye_to_hand, progress);
    offset = resolved.report;
    calibration.stations = std::move(resolved.stations);
    calibration.estimate = std::move(resolved.estimate);
  }
  std::ostringstream summary;
  PrintLogSummary(summary, text.path, log, offset);
  calibration.summary = summary.str();
  calibration.json = LogToJson(text.path, log, offset);
  return calibration;
}

}  // namespace eyeloop::app
