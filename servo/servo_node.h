// eyeloop's servo as an LCM node: it subscribes the camera images and the robot state, detects
// the tag, runs the task-function servo (servo/visual_servo.h) through a mission of goals, and
// publishes a velocity command (end-effector frame) and a servo status per image.
//
// Channels and rates: messages/channels.h. Timing: each command is stamped with the utime of the
// image it answers plus the node's processing time, so it is consistent with the camera's clock
// both in real time and in a simulator's lockstep time (sim/sim_robot_node.h).
#pragma once

#include "calib/online_handeye.h"
#include "calib/pose_history.h"
#include "servo/excitation.h"
#include "servo/mission.h"
#include "servo/tag_tracker.h"
#include "servo/visual_servo.h"
#include "vision/apriltag_estimator.h"
#include "vision/camera_intrinsics.h"

#include <eyeloop_msgs/camera_image_t.hpp>
#include <eyeloop_msgs/robot_state_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <Eigen/Geometry>

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace eyeloop::servo {

/// Online recalibration of eMc from the servo's own motions (calib/online_handeye.h): each image
/// with the tag gives a station (the robot pose fMe interpolated at the image's time, the tag
/// pose cMo); the updater keeps the keyframe motions that pass its gates; each estimate it
/// judges usable moves the servo's eMc towards it by a bounded step and is published.
struct RecalibrationOptions {
  bool enabled = false;
  calib::OnlineOptions updater;
  /// Each image with the tag moves the servo's eMc towards the latest usable estimate by at most
  /// these (rad, m): at 30 images/s, 3 deg/s and 15 mm/s.
  double max_rotation_step_rad = 0.1 * M_PI / 180.0;
  double max_translation_step_m = 0.0005;
  /// The updater's state file: restored at start when it exists (the servo then starts from its
  /// estimate when usable), saved atomically after each accepted motion. Empty: none.
  std::string state_path;
  /// The camera-to-robot time offset (calib/time_offset.h's convention): the robot pose of an
  /// image stamped t is the one at t + time_offset_s. `eyeloop calibrate --lcm-log FILE
  /// --estimate-time-offset` measures it on a recording of a mission.
  double time_offset_s = 0.0;
  /// When the updater has no usable estimate at the first detection (a fresh start, not a
  /// restart from a determined state), the servo first makes the seed's two large motions
  /// (servo/excitation.h), then goes through the mission; and again, from where it is, when the
  /// updater detects a changed eMc (a knocked camera), then resumes its goal.
  ExcitationOptions excitation;
};

struct ServoNodeOptions {
  VisualServoOptions servo;
  RecalibrationOptions recalibration;
  TagTrackerOptions tracker;
  /// The tag to servo on: tag_size_m (default 0.08 m, the simulator's), tag_id (default 0).
  vision::AprilTagOptions tag = DefaultTagOptions();
  vision::CameraIntrinsics intrinsics;  ///< of the images received; their size must match
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();  ///< the initial hand-eye estimate
  std::vector<Goal> mission;                              ///< at least one goal
  /// No robot state for this long (image time) before an image: the servo waits, commanding
  /// nothing, and restarts the goal's smooth start when the robot is back (seconds).
  double robot_timeout_s = 0.5;
  /// An image older than the newest robot state by more than this, or not newer than the last
  /// image, is late: dropped, no command (seconds). A jump back in time by more than
  /// robot_timeout_s is a restarted camera, not a late frame.
  double late_frame_s = 0.1;
  /// The session id stamped on every command. Empty: "servo-<pid>-<start utime>".
  std::string session_id;

  static vision::AprilTagOptions DefaultTagOptions();
};

enum class ServoState { kWaiting, kServoing, kConverged, kTargetLost };

/// What happened for one image; given to the iteration callback (logs, the online updater).
struct ServoIteration {
  std::int64_t image_utime = 0;
  std::int64_t image_seq = 0;
  int goal_index = 0;  ///< into ServoNodeOptions::mission
  /// During the seed's initial motions (recalibration): which one (0, 1), the mission's goal
  /// `goal_index` coming after them; -1 otherwise.
  int excitation = -1;
  ServoState state = ServoState::kWaiting;
  bool detected = false;
  std::string reason;  ///< why not detected / late / waiting; empty otherwise
  TrackedTag tag;      ///< the chosen tag pose when detected
  ServoStep step;      ///< the control when detected and servoing
  /// The decoded image and the tag's corners in it (pixels, empty when not detected): valid
  /// only during the callback (a live display).
  const vision::GrayImage* image = nullptr;
  std::vector<Eigen::Vector2d> corners_px;
  std::vector<Eigen::Vector3d> model_points_o;  ///< the corners in the tag frame o, m
  bool commanded = false;                       ///< a command was published for this image
  /// Recalibration: a motion was accepted by the updater for this image (`online`, the
  /// updater's answer after it), and its estimate (the refined one when usable, else the linear
  /// one) was usable: it became the eMc the servo moves to, in bounded steps, and was published.
  bool motion_accepted = false;
  bool handeye_updated = false;
  std::optional<calib::OnlineEstimate> online;
  Eigen::Isometry3d eMc_used = Eigen::Isometry3d::Identity();  ///< the servo's eMc after this image
  std::optional<Eigen::Isometry3d> fMe;  ///< the newest robot state's end-effector pose
  std::int64_t robot_utime = 0;
  double processing_s = 0.0;  ///< image received to command published, wall seconds
};

struct ServoNodeCounters {
  long images = 0;
  long detected = 0;
  long not_detected = 0;
  long late = 0;
  long malformed = 0;  ///< images that could not be decoded (wrong size, format)
  long waiting = 0;    ///< images with no recent robot state
  long commands = 0;
  long robot_states = 0;
  long motions_accepted = 0;  ///< by the online updater
  long handeye_updates = 0;   ///< usable estimates applied to the servo
};

class ServoNode {
 public:
  /// Subscribes on `lcm` (kept by reference; it must outlive the node).
  /// @throws InputError on invalid options (no goal, bad intrinsics, tag size).
  ServoNode(lcm::LCM& lcm, ServoNodeOptions options);
  ~ServoNode();
  ServoNode(const ServoNode&) = delete;
  ServoNode& operator=(const ServoNode&) = delete;

  /// Called after each image is handled, in the thread that handles LCM.
  void OnIteration(std::function<void(const ServoIteration&)> callback) {
    on_iteration_ = std::move(callback);
  }

  /// The servo itself: its hand-eye estimate can be replaced at any time (SetHandEye).
  VisualServo& servo() { return servo_; }
  const std::string& session_id() const { return options_.session_id; }
  int goal_index() const { return goal_index_; }
  /// Every goal reached; the node then commands zero twists.
  bool MissionComplete() const { return mission_complete_; }
  const ServoNodeCounters& counters() const { return counters_; }
  /// The online updater, when recalibration is enabled.
  const calib::OnlineHandEye* updater() const { return updater_ ? &*updater_ : nullptr; }

  enum class RunResult { kMissionComplete, kStopped, kTimedOut, kLcmFailed };
  /// Handles LCM messages until the mission is complete and `linger_s` more seconds have
  /// passed (wall time, zero commands holding the arm), `stop` is set, or `timeout_s` wall
  /// seconds have passed (0: no timeout).
  RunResult Run(const std::atomic<bool>& stop, double linger_s = 0.2, double timeout_s = 0.0);

 private:
  void HandleImage(const lcm::ReceiveBuffer*, const std::string&,
                   const eyeloop_msgs::camera_image_t* image);
  void HandleRobotState(const lcm::ReceiveBuffer*, const std::string&,
                        const eyeloop_msgs::robot_state_t* state);
  void Publish(const ServoIteration& iteration, const Eigen::Matrix<double, 6, 1>& e_twist,
               std::int64_t command_utime);
  void RestartGoal();
  const Goal& CurrentGoal() const;
  // The step converged on the current goal: the next excitation goal, the next mission goal, or
  // the end of the mission.
  void NextGoal();
  void Recalibrate(const Eigen::Isometry3d& cMo, std::int64_t utime, ServoIteration* iteration);
  // One bounded step of the servo's eMc towards target_eMc_.
  void StepHandEye();
  void PublishHandEye(const calib::OnlineEstimate& online, std::int64_t utime);

  lcm::LCM& lcm_;
  ServoNodeOptions options_;
  VisualServo servo_;
  TagTracker tracker_;
  vision::AprilTagEstimator estimator_;
  calib::PoseHistory robot_poses_;
  std::optional<calib::OnlineHandEye> updater_;
  std::optional<Eigen::Isometry3d> target_eMc_;  ///< the latest usable estimate
  std::vector<lcm::Subscription*> subscriptions_;
  std::function<void(const ServoIteration&)> on_iteration_;
  ServoNodeCounters counters_;
  int goal_index_ = 0;
  std::vector<Goal> excitation_goals_;  ///< the seed's initial motions, made from the first view
  int excitation_index_ = -1;           ///< into excitation_goals_ while making them
  std::int64_t excitation_start_utime_ = 0;  ///< image time the current one began
  bool excitation_pending_ = false;          ///< make them at the next detection
  bool mission_complete_ = false;
  bool restart_goal_ = true;  ///< restart the law's smooth start at the next detection
  std::int64_t command_seq_ = 0;
  std::int64_t iteration_ = 0;
  std::optional<std::int64_t> last_image_utime_;
  std::optional<std::int64_t> robot_utime_;
  Eigen::Isometry3d fMe_ = Eigen::Isometry3d::Identity();
};

}  // namespace eyeloop::servo
