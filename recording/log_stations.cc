#include "recording/log_stations.h"

#include "calib/pose_history.h"
#include "core/input_error.h"
#include "core/pose.h"
#include "messages/camera_info_message.h"
#include "messages/image_message.h"
#include "messages/session_lock.h"
#include "messages/validated_decode.h"
#include "recording/lcm_log_reader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>

namespace eyeloop::recording {
namespace {

// A robot or camera session silent for this long in the log's timestamps is released (the
// servo's default, servo/servo_node.h). Unlike the servo, the log's first message of a session
// takes a free lock: a log is read whole, and its first states and images are the mission's.
constexpr std::int64_t kRobotSessionReleaseUs = 500'000;
constexpr int kRobotSessionTakeoverStates = 1;
constexpr int kCameraSessionTakeoverImages = 1;

// Every event of an LCM log starts with this sync word, big-endian (lcm/eventlog.c).
constexpr std::array<unsigned char, 4> kLogSyncWord = {0xED, 0xA1, 0xDA, 0x01};

void CheckIsLcmLog(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw InputError(path + ": no such file");
  if (!std::filesystem::is_regular_file(path, error)) {
    throw InputError(path + ": not a regular file (expected an LCM log)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot be read");
  std::array<unsigned char, 4> start{};
  in.read(reinterpret_cast<char*>(start.data()), start.size());
  if (in.gcount() == 0) throw InputError(path + ": empty file (expected an LCM log)");
  if (in.gcount() != 4 || start != kLogSyncWord) {
    throw InputError(path + ": not an LCM log (it does not start with an LCM log event)");
  }
}

struct RobotMotion {
  Eigen::Isometry3d fMe;
  Eigen::Matrix<double, 6, 1> e_twist;
};

// The index of the first state after base_utime + offset_us (states.size() when none).
std::size_t FirstAfter(const std::vector<RobotSample>& states, std::int64_t base_utime,
                       double offset_us) {
  return std::upper_bound(states.begin(), states.end(), offset_us,
                          [base_utime](double offset, const RobotSample& state) {
                            return offset < static_cast<double>(state.utime - base_utime);
                          }) -
         states.begin();
}

// The robot at base_utime + offset_us (a time relative to base_utime keeps sub-microsecond
// offsets exact): the pose interpolated between the two states around it, and the body twist
// between the states about window_us apart around it (fewer at the log's ends, or the two
// states around it when the window spans a gap). Empty outside the states' span, or when the
// two states around it are more than max_gap_us apart.
std::optional<RobotMotion> MotionAt(const std::vector<RobotSample>& states, std::int64_t base_utime,
                                    double offset_us, double max_gap_us, double window_us) {
  const auto since = [&](std::size_t i) {
    return static_cast<double>(states[i].utime - base_utime);
  };
  if (states.size() < 2 || offset_us < since(0) || offset_us > since(states.size() - 1)) {
    return std::nullopt;
  }
  std::size_t after = FirstAfter(states, base_utime, offset_us);
  if (after == states.size()) --after;  // at the last state
  const std::size_t before = after - 1;
  const double span_us = since(after) - since(before);
  if (span_us > max_gap_us) return std::nullopt;
  // The last state at or before the window's start, the first after its end.
  const std::size_t after_start = FirstAfter(states, base_utime, offset_us - 0.5 * window_us);
  std::size_t low = after_start == 0 ? 0 : std::min(before, after_start - 1);
  std::size_t high = std::clamp(FirstAfter(states, base_utime, offset_us + 0.5 * window_us), after,
                                states.size() - 1);
  if (since(high) - since(low) > window_us + 2.0 * max_gap_us) {
    low = before;
    high = after;
  }
  return RobotMotion{
      calib::InterpolatePose(states[before].fMe, states[after].fMe, (offset_us - since(before)) / span_us),
      calib::BodyTwistBetween(states[low].fMe, states[high].fMe,
                              (since(high) - since(low)) * 1e-6)};
}

// The robot pose of a robot_state_t event that passes validation and comes from the robot session
// `session` follows (by the log's timestamps: a robot restarted in the log is followed, a second
// robot publishing meanwhile is not); counts a refusal in `drops`.
std::optional<Eigen::Isometry3d> DecodeRobotPose(const LogEvent& event, std::int64_t* utime,
                                                 messages::SessionLock* session,
                                                 messages::DropCounts* drops) {
  const messages::Decoded<eyeloop_msgs::robot_state_t> decoded =
      messages::DecodeValid<eyeloop_msgs::robot_state_t>(event.data.data(), event.data.size());
  if (!decoded) {
    drops->Add(event.channel, decoded.rejection.kind);
    return std::nullopt;
  }
  const eyeloop_msgs::robot_state_t& state = *decoded.message;
  if (const std::optional<messages::RejectionKind> refused =
          messages::RefusalKind(session->Admit(state.session_id, state.seq, event.timestamp))) {
    drops->Add(event.channel, *refused);
    return std::nullopt;
  }
  *utime = state.utime;
  return eyeloop::PoseFromTranslationQuaternion(
      Eigen::Vector3d(state.fMe_translation[0], state.fMe_translation[1],
                      state.fMe_translation[2]),
      Eigen::Vector4d(state.fMe_quaternion_wxyz[0], state.fMe_quaternion_wxyz[1],
                      state.fMe_quaternion_wxyz[2], state.fMe_quaternion_wxyz[3]));
}

}  // namespace

LogStations ReadLogStations(const std::string& path, const LogStationsOptions& options) {
  if (!(options.max_robot_gap_s > 0.0) || !(options.twist_window_s >= 0.0)) {
    throw InputError(
        "log stations: the largest robot-state gap must be positive and the twist window >= 0");
  }
  vision::ValidateIntrinsics(options.intrinsics, "log stations: intrinsics");
  CheckIsLcmLog(path);
  vision::AprilTagEstimator estimator(options.tag);  // checks the tag options

  LogStations result;
  // Camera sessions that stated their intrinsics: why they disagree with the options', or none.
  std::map<std::string, messages::CameraStatement> camera_statements;
  result.time_offset_s = options.time_offset_s;
  result.max_robot_gap_s = options.max_robot_gap_s;
  LogCounts& counts = result.counts;
  std::vector<RobotSample>& states = result.robot_states;
  {
    LcmLogReader log(path);
    messages::SessionLock robot_session(kRobotSessionReleaseUs, kRobotSessionTakeoverStates);
    while (const LogEvent* event = log.Next()) {
      ++counts.events;
      if (event->channel == options.image_channel) {
        ++counts.images;
      } else if (event->channel == options.info_channel) {
        std::optional<messages::Rejection> rejection;
        std::optional<messages::CameraStatement> statement = messages::JudgeCameraInfo(
            event->data.data(), event->data.size(), options.intrinsics, &rejection);
        if (rejection) {
          counts.rejected.Add(event->channel, rejection->kind);
        } else {
          ++counts.camera_infos;
        }
        if (!statement) continue;
        // A session's first disagreement is kept (one is enough to refuse its images).
        const auto [kept, first] = camera_statements.emplace(statement->session_id, *statement);
        if (!first && !kept->second.disagreement) kept->second = std::move(*statement);
      } else if (event->channel != options.robot_channel) {
        ++counts.other_channel_events;
      } else {
        std::int64_t utime = 0;
        const std::optional<Eigen::Isometry3d> fMe =
            DecodeRobotPose(*event, &utime, &robot_session, &counts.rejected);
        if (fMe && (states.empty() || utime > states.back().utime)) {
          states.push_back({utime, *fMe});
          ++counts.robot_states;
        } else {
          ++counts.robot_states_refused;  // malformed, or not after the previous state
        }
      }
    }
    result.read = log.counts();
  }
  if (counts.events == 0) throw InputError(path + ": not an LCM log (no readable event)");
  if (states.empty()) {
    throw InputError(path + ": no robot state on channel " + options.robot_channel + " (" +
                     std::to_string(counts.events) + " events read)");
  }
  if (counts.images == 0) {
    throw InputError(path + ": no image on channel " + options.image_channel + " (" +
                     std::to_string(counts.events) + " events read)");
  }

  const double offset_us = options.time_offset_s * 1e6;
  const double max_gap_us = options.max_robot_gap_s * 1e6;
  const double window_us = options.twist_window_s * 1e6;
  LcmLogReader log(path);
  messages::SessionLock camera_session(kRobotSessionReleaseUs, kCameraSessionTakeoverImages);
  long event_index = 0;
  long images_read = 0;
  while (const LogEvent* event = log.Next()) {
    ++event_index;
    if (event->channel != options.image_channel) continue;
    if (options.progress) options.progress("images", images_read, counts.images);
    ++images_read;
    const messages::Decoded<eyeloop_msgs::camera_image_t> decoded =
        messages::DecodeValid<eyeloop_msgs::camera_image_t>(event->data.data(),
                                                            event->data.size());
    if (!decoded) {
      counts.rejected.Add(event->channel, decoded.rejection.kind);
      ++counts.images_undecodable;
      continue;
    }
    const eyeloop_msgs::camera_image_t& message = *decoded.message;
    if (const std::optional<messages::RejectionKind> refused = messages::RefusalKind(
            camera_session.Admit(message.session_id, message.seq, event->timestamp))) {
      counts.rejected.Add(event->channel, *refused);
      ++counts.images_undecodable;
      continue;
    }
    const auto statement = camera_statements.find(message.session_id);
    if (statement != camera_statements.end()) {
      if (const std::optional<std::string> reason =
              statement->second.ForImage(message.width, message.height)) {
        throw InputError(path + ": event " + std::to_string(event_index) + ": camera session " +
                         message.session_id + ": " + *reason +
                         "; give the camera's own --intrinsics");
      }
      counts.camera_intrinsics_confirmed = true;
    }
    vision::GrayImage image;
    try {
      image = messages::DecodeCameraImage(message);  // GRAY8 only
    } catch (const InputError&) {
      ++counts.images_undecodable;
      continue;
    }
    const std::optional<RobotMotion> robot =
        MotionAt(states, message.utime, offset_us, max_gap_us, window_us);
    if (!robot) {
      ++counts.images_without_robot_pose;
      continue;
    }
    vision::TargetObservation observation;
    try {
      observation = estimator.Estimate(image, options.intrinsics);
    } catch (const InputError& error) {
      throw InputError(path + ": event " + std::to_string(event_index) + ": " + error.what());
    }
    if (!observation.detected) {
      ++counts.images_without_tag;
      continue;
    }
    ++counts.detected;
    LogStation station;
    station.timed.station = {robot->fMe, observation.cMo};
    station.timed.time_s = static_cast<double>(message.utime) * 1e-6;
    station.timed.e_twist = robot->e_twist;
    station.image_utime = message.utime;
    station.image_seq = message.seq;
    station.reprojection_rms_px = observation.reprojection_rms_px;
    result.stations.push_back(station);
  }
  return result;
}

std::vector<calib::Station> RetimedStations(const LogStations& log, double extra_offset_s) {
  std::vector<calib::Station> stations;
  stations.reserve(log.stations.size());
  const double offset_us = (log.time_offset_s + extra_offset_s) * 1e6;
  for (const LogStation& station : log.stations) {
    const calib::TimedStation& timed = station.timed;
    const std::optional<RobotMotion> robot =
        MotionAt(log.robot_states, station.image_utime, offset_us, log.max_robot_gap_s * 1e6, 0.0);
    stations.push_back(
        {robot ? robot->fMe
               : calib::MoveByBodyTwist(timed.station.fMe, timed.e_twist, extra_offset_s),
         timed.station.cMo});
  }
  return stations;
}

std::vector<calib::TimedStation> TimedStations(const LogStations& log) {
  std::vector<calib::TimedStation> timed;
  timed.reserve(log.stations.size());
  for (const LogStation& station : log.stations) timed.push_back(station.timed);
  return timed;
}

}  // namespace eyeloop::recording
