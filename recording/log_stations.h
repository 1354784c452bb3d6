// Calibration stations from an LCM log of a mission (an lcm-logger recording, read by
// recording/lcm_log_reader.h, every event validated by messages/validated_decode.h):
// every image in which the tag is found, with the robot pose interpolated at the image's time.
//
// Frames (calib/station.h): f robot base, e end-effector, c camera, o the tag (the frame of
// vision/apriltag_estimator.h). Units: metres, radians; times are the messages' own utimes
// (microseconds; robot_state_t's measurement time, camera_image_t's exposure time), never the
// log's receive timestamps.
//
// Two passes over the file: the robot states first, all of them (a log is finite), then the
// images. Robot states arrive faster than images and not at the same instants: the pose at an
// image's time is interpolated between the two states around it along the SE(3) geodesic
// (calib::InterpolatePose, as calib::PoseHistory does online; PoseHistory keeps the last 2 s
// and extrapolates, a log keeps every state and never extrapolates); the screw motion between the
// states about 20 ms apart around it gives the end-effector's body twist there, kept with the
// station so that it can be re-timed cheaply (calib/time_offset.h).
#pragma once

#include "calib/time_offset.h"
#include "core/progress.h"
#include "messages/channels.h"
#include "messages/validated_decode.h"
#include "recording/lcm_log_reader.h"
#include "vision/apriltag_estimator.h"
#include "vision/camera_intrinsics.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace eyeloop::recording {

struct LogStationsOptions {
  /// The tag: tag_size_m (required, > 0) and tag_id (empty: the only tag in each image).
  vision::AprilTagOptions tag;
  /// Of the camera that took the images. When the log holds the camera's own statement of
  /// them (camera_info_t on info_channel, as eyeloop camera and simrobot publish it), the two
  /// must agree (vision/intrinsics_agreement.h) for the images of that camera session.
  vision::CameraIntrinsics intrinsics;
  /// The robot pose of an image stamped t is the one at t + time_offset_s (the sign convention
  /// of calib/time_offset.h), s.
  double time_offset_s = 0.0;
  /// Two robot states further apart than this around an image's time are a gap in the robot's
  /// stream: no pose is interpolated across it, s; > 0.
  double max_robot_gap_s = 0.05;
  /// The twist at an image's time is the screw motion between the robot states this far apart
  /// around it (or the two states around it, if further apart), s; >= 0. Wider than one state
  /// period so that encoder noise does not pass for motion: at 200 Hz, 1e-5 rad of joint noise
  /// is 2e-3 rad/s of twist between neighbouring states, 5 times less over 20 ms.
  double twist_window_s = 0.02;
  std::string robot_channel = messages::kRobotStateChannel;
  std::string image_channel = messages::kCameraImageChannel;
  std::string info_channel = messages::kCameraInfoChannel;
  /// Called per image of the second pass ("images", images read, images in the log); may be
  /// empty.
  ProgressCallback progress;
};

/// What happened to each event of the log.
struct LogCounts {
  long events = 0;
  long other_channel_events = 0;  ///< on neither channel: ignored
  long robot_states = 0;          ///< decoded and kept
  /// On the robot channel but refused by validation (messages/validated_decode.h: malformed,
  /// another version, not finite, not a rigid fMe), from a robot session other than the one
  /// followed (messages/session_lock.h, on the log's timestamps: foreign_session, replayed), or
  /// not after the previous state (duplicate or out of order).
  long robot_states_refused = 0;
  long images = 0;  ///< events on the image channel
  /// Refused by validation (messages/validated_decode.h), from a camera session other than the
  /// one followed (messages/session_lock.h), or not GRAY8.
  long images_undecodable = 0;
  /// Image time (+ offset) before the first robot state, after the last, or in a gap.
  long images_without_robot_pose = 0;
  long images_without_tag = 0;  ///< decoded, robot pose known, tag not found
  long detected = 0;            ///< = stations
  /// Valid camera_info_t on the info channel (refused ones are in `rejected`).
  long camera_infos = 0;
  /// Whether a camera session whose images were used stated intrinsics (all agreeing: one that
  /// disagrees, states invalid ones or another image size is an error).
  bool camera_intrinsics_confirmed = false;
  /// The events of the two channels refused by validation, by channel and kind.
  messages::DropCounts rejected;
};

/// One image's station.
struct LogStation {
  calib::TimedStation timed;  ///< fMe at image time + offset, cMo, time (image utime in s), twist
  std::int64_t image_utime = 0;
  std::int64_t image_seq = 0;
  double reprojection_rms_px = 0.0;
};

/// A robot state of the log: the end-effector pose fMe measured at `utime` (us).
struct RobotSample {
  std::int64_t utime = 0;
  Eigen::Isometry3d fMe = Eigen::Isometry3d::Identity();
};

struct LogStations {
  std::vector<LogStation> stations;  ///< in the log's order
  LogCounts counts;
  /// What the log reader skipped (recording/lcm_log_reader.h): garbage, a cut last event.
  LogReadCounts read;
  std::vector<RobotSample> robot_states;  ///< every state kept, in time order
  double time_offset_s = 0.0;             ///< LogStationsOptions::time_offset_s, applied
  double max_robot_gap_s = 0.0;           ///< LogStationsOptions::max_robot_gap_s
};

/// Reads the log at `path` (see the header).
/// @throws InputError naming `path` when it does not exist, is not a regular file, cannot be
///         read, does not start with an LCM log event, holds no robot state or no image on the
///         options' channels, or when the options are invalid (tag size, intrinsics) or an image
///         does not match the intrinsics' size (naming the image), or the camera session of an
///         image stated intrinsics that disagree with the options' (naming the session and
///         both models).
LogStations ReadLogStations(const std::string& path, const LogStationsOptions& options);

/// The stations re-timed by `extra_offset_s` on top of the applied offset: each robot pose
/// re-interpolated from the robot states at image utime + time_offset_s + extra_offset_s (exact
/// where the states cover that time), or moved along its twist where they do not (beyond the
/// log's ends, in a gap). A calib::StationsAtOffset for calib::EstimateTimeOffset.
std::vector<calib::Station> RetimedStations(const LogStations& log, double extra_offset_s);

/// The calib::TimedStation of each station.
std::vector<calib::TimedStation> TimedStations(const LogStations& log);

}  // namespace eyeloop::recording
