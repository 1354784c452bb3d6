// The simulated robot and camera as an LCM node: SimRobot (sim/sim_robot.h) receiving velocity
// commands and publishing robot states and camera images on the channels of
// messages/channels.h, in lockstep simulated time (deterministic, as fast as the servo) or in
// real time.
#pragma once

#include "messages/validated_decode.h"
#include "sim/sim_robot.h"

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

namespace eyeloop::sim {

/// Why a Run method returned.
enum class RunEnd {
  kStopped,    ///< `stop` was set
  kLcmFailed,  ///< LCM could not receive any more (messages/lcm_wait.h)
};

/// What RunRealTime achieved. Rates are counted between the first and the last message of the
/// run by their utimes (the wall clock), so the images still being rendered at the stop do not
/// bias them.
struct RealTimeStatistics {
  double wall_s = 0.0;         ///< from the start to `stop` being seen, s
  int64_t states = 0;          ///< robot states published
  int64_t images = 0;          ///< camera images published
  double state_span_s = 0.0;   ///< from the first state's utime to the last's, s
  double image_span_s = 0.0;   ///< from the first image's utime to the last's, s
  int64_t images_skipped = 0;  ///< image slots missed because rendering fell behind
  double mean_render_s = 0.0;  ///< mean time to render one image, s
  double max_render_s = 0.0;   ///< longest time to render one image, s
  RunEnd end = RunEnd::kStopped;
  double state_rate_hz() const { return state_span_s > 0.0 ? (states - 1) / state_span_s : 0.0; }
  double image_rate_hz() const { return image_span_s > 0.0 ? (images - 1) / image_span_s : 0.0; }
};

/// The LCM glue of SimRobot. Subscribes messages::kVelocityCommandChannel (every message is
/// passed to SimRobot::ReceiveCommand at the robot's current time; one that is not a
/// well-formed velocity_command_t, messages/validated_decode.h's DecodeWellFormed, is refused as
/// malformed by the gate and counted in drops() by kind, before anything is allocated for it);
/// publishes eyeloop_msgs::robot_state_t on messages::kRobotStateChannel every 1 / state_rate_hz
/// and eyeloop_msgs::camera_image_t on messages::kCameraImageChannel every 1 / camera_rate_hz of
/// the robot's clock, both from its start (the first state and image at the clock's first instant),
/// at the first physics step at or after each due time.
///
/// Lockstep protocol (simulated time; the servo relies on it). The robot's clock starts at
/// SimRobot::kStartUtime and advances only in AdvanceToNextImage. An image's utime is the
/// robot's time when it was taken; the servo stamps each command with the utime of the image it
/// answers plus its own processing time, so that the command is fresh (not stale: within
/// kCommandTimeoutS) against the robot's clock, which has not moved since the image.
///  - In process: AdvanceToNextImage() steps the simulation, publishing states on schedule,
///    until the next image is due, publishes it and returns; it handles no LCM messages. The
///    caller shares one lcm::LCM (memq://) with the servo in the same thread and drains it,
///    messages::HandlePending(lcm) (messages/lcm_wait.h), between calls: the servo receives the
///    states and the image, publishes its command, and the node receives it at the image's time.
///  - In a separate process: RunLockstep() repeats AdvanceToNextImage(), then handles LCM until
///    an accepted command with utime >= that image's utime has arrived, or max_wait_s of wall
///    time has passed (then it goes on anyway, and without commands the watchdog stops the arm
///    watchdog_s later in simulated time).
///
/// Camera clock offset (SimRobotOptions::camera_time_offset_s): the image carries the skewed
/// stamp, capture time on the robot's clock + offset; the robot's clock stays the truth. The
/// protocol is unchanged: RunLockstep waits for a command stamped at or after the image's stamp
/// (both on the camera's clock, so the offset cancels) and AdvanceToNextImage returns the
/// stamp; the image slots, the states' utimes, the watchdog and the command gate run on the
/// robot's clock. A servo that stamps its commands with the image's utime plus its processing
/// time therefore sends them `offset` off the robot's clock: the gate accepts them while
/// -kCommandTimeoutS <= offset + processing time <= its future_s (1 s), and refuses them as
/// stale below (a fault the servo must be told of: the arm stays still, and RunLockstep waits
/// max_wait_s for each image in vain).
/// (eyeloop's servo also drops images more than its late_frame_s (0.1 s) older than the robot
/// state and waits for the robot when they differ by more than robot_timeout_s (0.5 s), so it
/// servos for offsets in about (-0.1, 0.5] s.)
///
/// Real time: RunRealTime() makes the robot's clock follow the wall clock (utime = microseconds
/// since the Unix epoch, so that a servo in another process stamping commands with the image's
/// utime plus its processing time is consistent). The calling thread steps the physics to the
/// wall clock, publishes states and handles commands. Images are rendered and published by
/// `render_threads` other threads (LCM's publish is thread-safe), each with its own TargetCamera:
/// at each image's due time one of them snapshots the camera pose and the time (the image's
/// utime), renders and publishes, in order; slots already a period late are skipped. Measured
/// on this project's 2-core machine (3 s runs, default options: 640x480, 16 rays per pixel):
/// rendering took 19 ms per image before TargetCamera's noise became a table lookup (now 11-15 ms,
/// docs/benchmarks/servo_loop.md), and both one and two rendering threads give 200.0 states/s
/// and 30.0 images/s; with two other processes keeping both cores busy, rendering took 32-40 ms and
/// one thread gives 29.7 images/s (a slot skipped), two threads 30.0 images/s (hence the default
/// 2). An image is published about one render time after its utime.
///
/// Faults (SimRobotOptions): the image slots DropsImage picks are neither rendered nor
/// published, in both modes (in lockstep the node goes on to the next slot); while the tag is
/// occluded the images show background and noise only; after a camera bump the images are
/// rendered from the bumped eMc (in real time from the first image snapshotted after it); the
/// images' stamps are shifted by camera_time_offset_s (above), in both modes.
///
/// Camera intrinsics: with the first image and then every messages::kCameraInfoPeriodS of the
/// images' stamps, the node publishes the camera's model (CameraIntrinsicsOf(options.camera))
/// as eyeloop_msgs::camera_info_t on messages::kCameraInfoChannel, in the images' session
/// (unless SimRobotOptions::publish_camera_info is false).
///
/// Without images (SimRobotOptions::publish_images false, real time only) the node is the arm
/// alone: no images, no camera_info_t; another node is the camera.
///
/// Images' seq counts the node's images from 1, in both modes. The rendering threads' cameras
/// have noise seeds camera.seed + i, so real-time images are not reproducible (lockstep ones
/// are).
///
/// Not thread-safe: one thread calls the Run and Advance methods (RunRealTime starts and joins
/// its own rendering threads). The lcm::LCM must outlive the node.
class SimRobotNode {
 public:
  /// @throws InputError when `lcm` is not good() or as SimRobot's constructor.
  /// (options.publish_images false is refused by RunLockstep and AdvanceToNextImage.)
  SimRobotNode(lcm::LCM& lcm, const SimRobotOptions& options = {});
  ~SimRobotNode();
  SimRobotNode(const SimRobotNode&) = delete;
  SimRobotNode& operator=(const SimRobotNode&) = delete;

  /// Lockstep, in process: steps until the next image is due, publishing the states due on the
  /// way, publishes the image and returns its utime (the stamp it carries: the robot's time at
  /// capture plus camera_time_offset_s). The first call publishes the first state and image
  /// without stepping. Slots DropsImage picks are stepped past, not published.
  int64_t AdvanceToNextImage();

  /// Lockstep, for a separate process: until `stop` (or LCM fails), AdvanceToNextImage() and
  /// then handle LCM until an accepted command stamped at or after that image has arrived, at
  /// most `max_wait_s` (> 0) of wall time per image. A signal interrupting the wait is not a
  /// failure.
  RunEnd RunLockstep(const std::atomic<bool>& stop, double max_wait_s = 1.0);

  /// Real time until `stop` or an LCM failure (RealTimeStatistics::end; see the class comment), rendering with `render_threads` (1..8)
  /// threads. Restarts the robot's clock at the wall clock (SimRobot::RestartClockAt: the arm
  /// starts at rest).
  /// @throws InputError when render_threads is out of range.
  RealTimeStatistics RunRealTime(const std::atomic<bool>& stop, int render_threads = 2);

  /// The simulation, for truth and counters. Not while RunRealTime runs in another thread.
  const SimRobot& robot() const { return robot_; }
  SimRobot& robot() { return robot_; }

  int64_t states_published() const { return states_published_; }
  int64_t images_published() const { return images_published_; }
  /// Image slots not published because of SimRobotOptions::image_drop_fraction (DropsImage).
  int64_t images_dropped() const { return images_dropped_; }
  /// Images published with the tag occluded (SimRobot::TagOccluded when taken).
  int64_t images_occluded() const { return images_occluded_; }
  /// Messages on the command channel that were not well-formed velocity commands, by kind.
  messages::DropCounts drops() const;
  /// The utime of the latest accepted command, or 0 before the first.
  int64_t last_accepted_command_utime() const { return last_accepted_command_utime_; }

 private:
  void HandleCommand(const lcm::ReceiveBuffer* buffer, const std::string& channel);
  void RestartSchedules();
  void PublishStateIfDue();  // caller holds mutex_
  // The camera_info_t of the images, before the image stamped `utime` when one is due; the
  // caller publishes images in order (holds mutex_ in lockstep, the slots' mutex in real time).
  void PublishCameraInfoIfDue(int64_t utime);
  int64_t DueUtime(int64_t start_utime, int64_t index, double rate_hz) const;

  lcm::LCM& lcm_;
  SimRobot robot_;
  lcm::Subscription* subscription_ = nullptr;
  mutable std::mutex mutex_;  // guards robot_ (but its camera) and drops_ while RunRealTime runs
  messages::DropCounts drops_;
  int64_t schedule_start_utime_ = 0;
  int64_t state_index_ = 0;  // states published since schedule_start_utime_
  int64_t image_index_ = 0;  // images published since schedule_start_utime_
  int64_t last_state_utime_ = 0;
  int64_t infos_published_ = 0;
  int64_t last_info_utime_ = 0;
  std::atomic<int64_t> states_published_{0};
  std::atomic<int64_t> images_published_{0};
  std::atomic<int64_t> images_dropped_{0};
  std::atomic<int64_t> images_occluded_{0};
  std::atomic<int64_t> last_accepted_command_utime_{0};
};

}  // namespace eyeloop::sim
