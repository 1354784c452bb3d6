// eyeloop's servo loop without transport: it takes robot states and camera images as plain
// values, detects the tag, runs the task-function servo (servo/visual_servo.h) through a mission
// of goals (with the excitation motions of Andreff et al., RR-3507, and the online recalibration
// of eMc when enabled), and answers each image with what to publish: a velocity command
// (end-effector frame), a servo status, a hand-eye estimate. servo/servo_node.h is its LCM adapter.
//
// Times are the messages' utime (microseconds, the camera's and robot's clock): the loop never
// reads a clock, so it behaves the same in real time and in a simulator's lockstep time.
#pragma once

#include "calib/online_handeye.h"
#include "calib/pose_history.h"
#include "servo/excitation.h"
#include "servo/mission.h"
#include "servo/tag_tracker.h"
#include "servo/visual_servo.h"
#include "vision/apriltag_estimator.h"
#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"

#include <Eigen/Geometry>

#include <cmath>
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
  /// While the mount drifts, the servo's eMc follows the estimated drift between refinements
  /// (about one a second), for at most this long after the last one (s, > 0): after a longer
  /// gap (the target lost) it holds, rather than trust a rate it has not checked since.
  double max_drift_extrapolation_s = 5.0;
  /// The updater's state file: restored at start when it exists (the servo then starts from its
  /// estimate when usable), saved atomically after each accepted motion. Empty: none.
  std::string state_path;
  /// The camera-to-robot time offset (calib/time_offset.h's convention): the robot pose of an
  /// image stamped t is the one at t + time_offset_s. `eyeloop calibrate --lcm-log FILE
  /// --estimate-time-offset` measures it on a recording of a mission.
  double time_offset_s = 0.0;
  /// When the updater has no usable estimate at the first detection (a fresh start, not a
  /// restart from a determined state), the servo first makes the two large motions of Andreff et
  /// al. (RR-3507) (servo/excitation.h), then goes through the mission; and again, from where it
  /// is, when the updater detects a changed eMc (a knocked camera), then resumes its goal.
  ExcitationOptions excitation;
  /// At the last goal, with no usable estimate since the start or the last change of the
  /// mount, or one whose one-sigma bounds exceed final_*_sigma (a tenth of a degree and 1 mm
  /// at three sigmas): the excitation is made again, at most this many times, before the
  /// mission ends.
  int max_final_excitations = 2;
  double final_rotation_sigma_rad = 0.033 * M_PI / 180.0;
  double final_translation_sigma_m = 3.3e-4;
};

/// What the loop needs: the servo, the tag, the camera, the mission and the timing rules.
struct ServoLoopOptions {
  VisualServoOptions servo;
  RecalibrationOptions recalibration;
  TagTrackerOptions tracker;
  /// The tag to servo on: tag_size_m (default 0.08 m, the simulator's), tag_id (default 0).
  vision::AprilTagOptions tag = DefaultTagOptions();
  /// Another target (a board, app/target_option.h): its pose and points in an image, in its own
  /// frame o; empty: the AprilTag of `tag`. The position-based servo uses the pose (from all the
  /// points seen); the image-based one the four points that span the part in view
  /// (servo/point_subset.h), their desired image positions from the goal cdMo.
  /// @throws InputError for an image it cannot read (counted as malformed).
  std::function<vision::TargetObservation(const vision::GrayImage&,
                                          const vision::CameraIntrinsics&)>
      target;
  /// Of the images received. When it states the image size, an image of another size is
  /// refused (counted as malformed): another camera's or another sender's.
  vision::CameraIntrinsics intrinsics;
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();  ///< the initial hand-eye estimate
  std::vector<Goal> mission;                              ///< at least one goal
  /// No robot state for this long (image time) before an image: the servo waits, commanding
  /// nothing, and restarts the goal's smooth start when the robot is back (seconds).
  double robot_timeout_s = 0.5;
  /// An image older than the newest robot state by more than this, or not newer than the last
  /// image, is late: dropped, no command (seconds). A jump back in time by more than
  /// robot_timeout_s is a restarted camera, not a late frame.
  double late_frame_s = 0.1;
  /// A numerical failure in the servo or recalibration step (a non-finite pose, error or
  /// interaction matrix: core/numerical_error.h) commands a zero twist and is counted; this many
  /// in a row end the run (GaveUp). At 30 images/s, 30 is one second without a usable step.
  int max_consecutive_failures = 30;

  static vision::AprilTagOptions DefaultTagOptions();
};

enum class ServoState { kWaiting, kServoing, kConverged, kTargetLost };

/// What happened for one image; given to the iteration callback (logs, the online updater).
struct ServoIteration {
  std::int64_t image_utime = 0;
  std::int64_t image_seq = 0;
  int goal_index = 0;  ///< into ServoLoopOptions::mission, when the image arrived
  /// During the initial motions of RR-3507 (recalibration): which one (0, 1), the mission's goal
  /// `goal_index` coming after them; -1 otherwise.
  int excitation = -1;
  ServoState state = ServoState::kWaiting;
  bool detected = false;
  std::string reason;  ///< why not detected / late / waiting; empty otherwise
  TrackedTag tag;      ///< the chosen tag pose when detected
  ServoStep step;      ///< the control when detected and servoing
  /// The decoded image and the tag's corners in it (pixels, empty when not detected). The image
  /// is the loop's: valid until the next image is handled (a live display).
  const vision::GrayImage* image = nullptr;
  std::vector<Eigen::Vector2d> corners_px;
  std::vector<Eigen::Vector3d> model_points_o;  ///< the corners in the tag frame o, m
  bool commanded = false;                       ///< a command was published for this image
  /// Recalibration: a motion was accepted by the updater for this image, or its window refined
  /// while the mount drifts (`online`, the updater's answer after either), and its estimate (the
  /// refined one when usable, else the linear one) was usable: it became the eMc the servo moves
  /// to, in bounded steps, and was published.
  bool motion_accepted = false;
  bool handeye_updated = false;
  /// Recalibration: the updater found the camera knocked (its mount changed) with this image;
  /// `change` is set when its change detector found it (calib/change_detector.h), unset when
  /// the window's test against its settled estimate did. The servo then holds its eMc and makes
  /// the excitation motions again.
  bool handeye_changed = false;
  std::optional<calib::DetectedChange> change;
  /// Recalibration: the updater started (or ended) modelling the mount as drifting with this
  /// image (calib/station_window.h): the eMc the servo uses then follows the estimated drift.
  bool drift_changed = false;
  /// Recalibration: the station given to the updater for this image (the robot pose at the
  /// image's time and the tag pose), when there was one.
  std::optional<calib::Station> station;
  std::optional<calib::OnlineEstimate> online;
  Eigen::Isometry3d eMc_used = Eigen::Isometry3d::Identity();  ///< the servo's eMc after this image
  std::optional<Eigen::Isometry3d> fMe;  ///< the newest robot state's end-effector pose
  std::int64_t robot_utime = 0;
  /// Image received to command published, wall seconds: the transport's measure (ServoNode),
  /// 0 from the loop itself.
  double processing_s = 0.0;
};

/// Counts since construction.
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
  long handeye_changes = 0;   ///< knocks (changed eMc) the updater found
  long final_excitations = 0;   ///< excitations made again at the mission's end (no usable eMc)
  long numerical_failures = 0;  ///< servo or recalibration steps that failed (zero commanded)
  long malformed_robot_states = 0;  ///< robot states dropped: fMe not a finite rigid transform
};

/// One camera image as the loop takes it.
struct ImageInput {
  std::int64_t utime = 0;  ///< when it was taken, camera clock, us
  std::int64_t seq = 0;    ///< the camera's image number
  /// Gives the image's pixels. Called only for an image that passes the timing gates (not late,
  /// a recent robot state), so a dropped frame costs no decoding.
  /// @throws InputError for a malformed image (counted as malformed, nothing published).
  std::function<vision::GrayImage()> decode;
};

/// The servo status to publish for an image.
struct ServoStatusReport {
  ServoState state = ServoState::kWaiting;
  double error_norm = 0.0;  ///< ServoStep::error_norm (0 when not servoing)
  int task_rank = 0;        ///< ServoStep::task_rank (0 when not servoing)
  std::string goal_name;    ///< the goal being servoed to after this image (the last when done)
};

/// A usable hand-eye estimate to publish.
struct HandEyeReport {
  std::int64_t utime = 0;  ///< of the image whose motion made it, us
  calib::OnlineEstimate online;
  std::int64_t motions_used = 0;  ///< motions the updater had added when it solved
};

/// The loop's answer to one image, in the order to publish: `handeye`, `e_twist`, `status`.
struct ServoLoopOutput {
  ServoIteration iteration;  ///< what happened (ServoNode then sets processing_s)
  /// A usable hand-eye estimate made from this image's motion; none otherwise.
  std::optional<HandEyeReport> handeye;
  /// The velocity command answering this image: the end-effector twist (v, w) in frame e, m/s
  /// and rad/s (zero when the tag is lost or the mission is complete). None for an image that is
  /// late, malformed, or has no recent robot state: nothing is commanded.
  std::optional<Vector6d> e_twist;
  /// The status to publish; none for a late or malformed image. Always set with `e_twist`.
  std::optional<ServoStatusReport> status;
};

/// The servo's state machine, transport-free: feed it robot states and images in arrival order.
/// Not thread-safe.
class ServoLoop {
 public:
  /// @throws InputError on invalid options (no goal, timeouts, bad intrinsics, tag size, hand-eye
  ///         step bounds, time offset) or an unreadable recalibration state file.
  explicit ServoLoop(ServoLoopOptions options);

  /// A robot state: the end-effector pose fMe (frame e in the robot base f, m) measured at
  /// `utime` (robot clock, us). One that is not a finite rigid transform (ValidatePose) is
  /// dropped and counted (ServoNodeCounters::malformed_robot_states).
  void AddRobotState(std::int64_t utime, const Eigen::Isometry3d& fMe);
  /// Forgets the robot states received so far (another robot session: a restarted robot), so
  /// that no image is matched with a pose of the robot before; the loop waits for the next one.
  void ForgetRobotStates();

  /// Handles one image: the timing gates, decoding, detection, the servo step, the mission and
  /// excitation sequence, the recalibration step. Nothing escapes: a malformed image is counted.
  ServoLoopOutput HandleImage(const ImageInput& image);

  /// The servo itself: its hand-eye estimate can be replaced at any time (SetHandEye).
  VisualServo& servo() { return servo_; }
  const ServoLoopOptions& options() const { return options_; }
  /// The mission goal being servoed to, or resumed after the excitation; the last when complete.
  int goal_index() const { return sequence_.goal_index; }
  /// Every goal reached; the loop then commands zero twists.
  bool MissionComplete() const { return sequence_.phase == Phase::kComplete; }
  /// ServoLoopOptions::max_consecutive_failures numerical failures in a row: the run must end
  /// (the loop keeps commanding zero twists).
  bool GaveUp() const { return consecutive_failures_ >= options_.max_consecutive_failures; }
  const ServoNodeCounters& counters() const { return counters_; }
  /// The online updater, when recalibration is enabled.
  const calib::OnlineHandEye* updater() const { return updater_ ? &*updater_ : nullptr; }

 private:
  /// Where the servo is in its sequence of goals.
  enum class Phase {
    kMission,            ///< servoing mission goal goal_index
    kExcitationPending,  ///< as kMission; the excitation starts at the next detection
    kExcitation,         ///< making excitation_goals[excitation_index], then mission goal_index
    kComplete,           ///< every mission goal reached
  };
  struct Sequence {
    Phase phase = Phase::kMission;
    int goal_index = 0;  ///< into options_.mission
    std::vector<Goal> excitation_goals;      ///< kExcitation: made from the view where it began
    int excitation_index = 0;                ///< kExcitation: into excitation_goals
    std::int64_t excitation_start_utime = 0;  ///< kExcitation: image time the current one began
  };

  // The late-frame reason when the image at `utime` is dropped; notes a time jump.
  std::optional<std::string> TimingGate(std::int64_t utime);
  // The servo step and the sequence for a detected tag; the twist to command.
  Vector6d ServoDetected(const vision::TargetObservation& observation, std::int64_t utime,
                         ServoLoopOutput* output);
  const Goal& CurrentGoal() const;
  void RestartGoal();
  // The step converged on the current goal: the next excitation goal, the next mission goal, or
  // the end of the mission.
  void NextGoal(std::int64_t utime);
  // With recalibration, the mission ends only on a settled eMc: the servo's eMc equal to the
  // updater's usable estimate. Without one (none yet, or none since the mount changed), starts
  // the excitation again (at most max_final_excitations times) and returns false.
  bool FinalHandEyeSettled();
  void Recalibrate(const Eigen::Isometry3d& cMo, std::int64_t utime, ServoLoopOutput* output);
  // A failed step: zero twist, counted, the goal restarted at the next detection.
  void Failed(const std::string& what, ServoLoopOutput* output);
  // One bounded step of the servo's eMc towards target_eMc_.
  void StepHandEye();
  ServoStatusReport Status(const ServoIteration& iteration) const;

  ServoLoopOptions options_;
  VisualServo servo_;
  TagTracker tracker_;
  vision::AprilTagEstimator estimator_;
  calib::PoseHistory robot_poses_;
  std::optional<calib::OnlineHandEye> updater_;
  std::optional<Eigen::Isometry3d> target_eMc_;  ///< the latest usable estimate
  /// The latest usable estimate when it models a drifting mount: target_eMc_ follows its drift
  /// on every image until the next refinement.
  std::optional<calib::WindowRefinement> drift_;
  ServoNodeCounters counters_;
  Sequence sequence_;
  bool restart_goal_ = true;  ///< restart the law's smooth start at the next detection
  int consecutive_failures_ = 0;
  /// Added to the images' times for the updater, whose clock never goes back (Recalibrate).
  double updater_clock_offset_s_ = 0.0;
  std::optional<std::int64_t> last_image_utime_;
  std::optional<std::int64_t> robot_utime_;
  Eigen::Isometry3d fMe_ = Eigen::Isometry3d::Identity();
  vision::GrayImage image_;  ///< the last decoded image (ServoIteration::image)
};

}  // namespace eyeloop::servo
