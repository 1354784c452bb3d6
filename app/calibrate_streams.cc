#include "app/calibrate_streams.h"

#include "app/option_parser.h"
#include "calib/pose_streams.h"
#include "core/input_error.h"
#include "core/text.h"
#include "io/pose_stream_csv.h"
#include "io/station_checks.h"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace eyeloop::app {
namespace {

// A robot stream's gap longer than this has no pose inside it, s.
constexpr double kMaxRobotGapS = 0.2;
constexpr long long kMaxStations = 10000;

struct Candidates {
  std::vector<size_t> camera;          ///< camera samples with a robot pose over the whole search
  std::vector<Eigen::Isometry3d> fMe;  ///< at the coarse offset
};

// The camera samples whose robot pose exists at every offset the fine search may try.
Candidates CandidateSamples(const std::vector<calib::TimedPose>& robot,
                            const std::vector<calib::TimedPose>& camera, double offset_s,
                            double range_s) {
  Candidates candidates;
  for (size_t i = 0; i < camera.size(); ++i) {
    const double t = camera[i].t_s + offset_s;
    const auto low = calib::PoseAt(robot, t - range_s, kMaxRobotGapS);
    const auto high = calib::PoseAt(robot, t + range_s, kMaxRobotGapS);
    const auto at = calib::PoseAt(robot, t, kMaxRobotGapS);
    if (!low || !high || !at) continue;
    candidates.camera.push_back(i);
    candidates.fMe.push_back(*at);
  }
  return candidates;
}

}  // namespace

StreamCalibration CalibrateFromStreams(const StreamOptionText& text, double applied_s,
                                       double range_s, bool eye_to_hand, const StationSolver& solve,
                                       const ProgressCallback& progress) {
  if (text.robot_path.empty() || text.camera_path.empty()) {
    throw InputError("--robot-stream and --camera-stream go together");
  }
  const size_t wanted = static_cast<size_t>(
      ParseInteger("stream-stations", text.stations, io::kMinimumStations, kMaxStations));
  const std::vector<calib::TimedPose> robot = io::ReadPoseStreamCsv(text.robot_path);
  const std::vector<calib::TimedPose> camera = io::ReadPoseStreamCsv(text.camera_path);
  const double robot_start = robot.front().t_s, robot_end = robot.back().t_s;
  const double camera_start = camera.front().t_s, camera_end = camera.back().t_s;
  if (camera_end + applied_s + range_s < robot_start ||
      camera_start + applied_s - range_s > robot_end) {
    std::ostringstream message;
    message << std::setprecision(12) << "the streams do not overlap in time: the robot's covers "
            << robot_start << " to " << robot_end << " s, the camera's " << camera_start << " to "
            << camera_end << " s, and the offsets searched are " << applied_s << " +- " << range_s
            << " s";
    throw InputError(message.str());
  }
  calib::CoarseTimeOffsetOptions coarse_options;
  coarse_options.center_s = applied_s;
  coarse_options.range_s = range_s;
  const calib::CoarseTimeOffset coarse =
      calib::CorrelateAngularSpeeds(robot, camera, coarse_options);
  if (!coarse.found) throw InputError("the time offset: " + coarse.message);
  if (coarse.at_edge) {
    std::ostringstream message;
    message << std::setprecision(6) << "the streams' angular speeds agree best at "
            << coarse.offset_s << " s, the edge of the offsets searched (" << applied_s << " +- "
            << range_s << " s): the offset may lie beyond; widen --estimate-time-offset or give "
            << "--time-offset near it";
    throw InputError(message.str());
  }
  // The fine search stays within a few coarse steps of the coarse offset.
  const double fine_range = std::min(range_s, 0.05);
  const Candidates candidates = CandidateSamples(robot, camera, coarse.offset_s, fine_range);
  const std::vector<size_t> chosen = calib::SelectSpreadPoses(candidates.fMe, wanted);
  std::vector<size_t> samples;
  for (size_t k : chosen) samples.push_back(candidates.camera[k]);
  if (static_cast<int>(samples.size()) < io::kMinimumStations) {
    throw InputError("only " + std::to_string(samples.size()) +
                     " camera poses have a robot pose around them at the offset found; "
                     "calibration needs at least " +
                     std::to_string(io::kMinimumStations));
  }
  const calib::StationsAtOffset stations_at = [&](double d) {
    std::vector<calib::Station> stations;
    for (size_t i : samples) {
      // Within the candidates' span: every sample has a robot pose up to fine_range away.
      const double t =
          camera[i].t_s + coarse.offset_s + std::max(-fine_range, std::min(fine_range, d));
      stations.push_back({*calib::PoseAt(robot, t, kMaxRobotGapS), camera[i].pose});
    }
    return stations;
  };
  StreamCalibration calibration;
  calibration.stations = stations_at(0.0);
  calibration.estimate = solve(calibration.stations);
  TimeOffsetResolution resolved = ResolveAtEstimatedTimeOffset(
      stations_at, std::move(calibration.stations), std::move(calibration.estimate), solve,
      coarse.offset_s, fine_range, eye_to_hand, progress);
  calibration.stations = std::move(resolved.stations);
  calibration.estimate = std::move(resolved.estimate);

  std::ostringstream summary;
  summary << std::setprecision(6) << std::fixed;
  summary << "streams: robot " << text.robot_path << ": " << robot.size() << " poses over "
          << robot_end - robot_start << " s; camera " << text.camera_path << ": " << camera.size()
          << " poses over " << camera_end - camera_start << " s\n"
          << "time offset, coarse (angular speeds correlated " << coarse.correlation << " over "
          << coarse.overlap_s << " s): " << coarse.offset_s << " s\n";
  const calib::TimeOffsetEstimate* fine =
      resolved.report.estimate ? &*resolved.report.estimate : nullptr;
  if (fine && fine->determined) {
    summary << "time offset: " << *resolved.report.total_s() << " s +- " << *fine->sigma_s
            << " s (1-sigma; the robot pose of a camera pose stamped t is the one at t + "
               "offset)\n";
  } else {
    summary << (fine ? fine->message : std::string("time offset not determined"))
            << "; stations at the coarse offset " << coarse.offset_s << " s\n";
  }
  summary << samples.size() << " stations chosen among " << candidates.camera.size()
          << " camera poses with a robot pose around them\n";
  calibration.summary = summary.str();
  calibration.json = {{"robot_stream", text.robot_path},
                      {"camera_stream", text.camera_path},
                      {"robot_poses", robot.size()},
                      {"camera_poses", camera.size()},
                      {"candidate_camera_poses", candidates.camera.size()},
                      {"stations", samples.size()},
                      {"coarse_offset_s", coarse.offset_s},
                      {"coarse_correlation", coarse.correlation},
                      {"time_offset", TimeOffsetToJson(resolved.report)},
                      {"station_camera_times_s", nlohmann::ordered_json::array()}};
  for (size_t i : samples) calibration.json["station_camera_times_s"].push_back(camera[i].t_s);
  return calibration;
}

}  // namespace eyeloop::app
