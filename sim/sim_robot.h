// The simulated robot and camera, without LCM: a Viper 850 arm (ViperArm) driven by velocity
// commands through the command gate, integrated at a fixed rate in simulated time, with a
// command latency, a watchdog and encoder noise, and a TargetCamera on its flange at the true
// hand-eye transform eMc. SimRobotNode (sim/sim_robot_node.h) puts it on LCM.
//
// Frames (ViSP's aMb): f robot base, e end-effector (flange), c camera, o the AprilTag (the
// frame of sim/target_camera.h). Truth: fMe(q) * eMc * cMo = fMo. Twists are (v, w), m/s and rad/s.
// Times are int64 microseconds (LCM utime) of the robot's clock.
#pragma once

#include "messages/channels.h"
#include "sim/command_gate.h"
#include "sim/station_simulator.h"
#include "sim/target_camera.h"
#include "sim/viper_arm.h"

#include <eyeloop_msgs/camera_image_t.hpp>
#include <eyeloop_msgs/robot_state_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace eyeloop::sim {

/// A Viper 850 pose with the flange pointing straight down (fRe = diag(-1, 1, -1)), 0.69 m in
/// front of the base and 0.48 m above it, elbow bent (q3 = 2.75 rad, the arm is stretched at
/// about 1.75 rad) and wrist away from its singularity (q5 = 1.39 rad), every joint at least
/// 0.7 rad inside its limits. Radians.
Vector6d HomeJoints();

/// The pose of the tag in the camera frame that SimRobotOptions' default fMo puts the camera at
/// in HomeJoints: the tag upright and centred in the image, 0.5 m in front of the camera:
/// cto = (0, 0, 0.5) m, cRo = diag(1, -1, -1).
Eigen::Isometry3d NominalTagInCamera();

/// A knock that moves the camera on its mount during a run (a fault, for testing a servo that
/// recalibrates online). From the bump on, the camera's true pose on the flange is
/// BumpedHandEye(eMc before the bump, bump): the camera renders from there and
/// SimRobot::TrueHandEye() returns it. The arm, fMo and the controller's tool_eMc do not change
/// (the controller is not told of the knock).
struct CameraBump {
  /// When: simulated seconds after the clock's start (SimRobot::clock_start_utime), rounded to
  /// whole microseconds; the bump takes effect at the first physics step at or after it (at the
  /// construction for 0); >= 0.
  double time_s = 0.0;
  /// The camera turned about its own optical centre, as an angle-axis vector (axis * angle) in
  /// the end-effector frame e: eRc_new = exp([rotation_e]x) * eRc, rad; angle <= pi.
  Eigen::Vector3d rotation_e = Eigen::Vector3d::Zero();
  /// The optical centre moved, in the end-effector frame e: etc_new = etc + translation_e, m.
  Eigen::Vector3d translation_e = Eigen::Vector3d::Zero();
  /// Instead of the change above (then both zero): the camera's new pose on the flange itself.
  std::optional<Eigen::Isometry3d> eMc;
};

/// The camera's pose on the flange after `bump` (its time_s is not used), from `eMc` before it:
/// *bump.eMc when given; otherwise the rotation exp([rotation_e]x) * eRc and the translation
/// etc + translation_e (as a composition, eMc_new = T(etc + translation_e) * R(rotation_e) *
/// T(-etc) * eMc, T a translation and R a rotation in e). Precondition: `bump` passes
/// ValidateSimRobotOptions' checks of camera_bumps.
Eigen::Isometry3d BumpedHandEye(const Eigen::Isometry3d& eMc, const CameraBump& bump);

/// A camera creeping on its mount (a clamp coming loose): from `start_s` on, the camera turns
/// about its optical centre at a constant rate and its optical centre moves at a constant
/// velocity, both in the end-effector frame; over a physics step of dt the true eMc changes as by
/// a CameraBump of (rotation_rate_e dt, translation_rate_e dt). Not a bump: camera_bumps_applied
/// does not count it, and a servo should track it rather than find a knock.
struct CameraDrift {
  double start_s = 0.0;                                          ///< simulated s, >= 0
  Eigen::Vector3d rotation_rate_e = Eigen::Vector3d::Zero();     ///< axis * rate, rad/s, <= 0.1
  Eigen::Vector3d translation_rate_e = Eigen::Vector3d::Zero();  ///< m/s, norm <= 0.01
};

/// A drift from `start_s` at `rad_per_s` (in [0, 0.1]) about an axis and `m_per_s` (in [0, 0.01])
/// along a direction, both drawn from `seed` as RandomCameraBump draws them.
/// @throws InputError "RandomCameraDrift: ..." naming an argument out of range or not finite.
CameraDrift RandomCameraDrift(double start_s, double rad_per_s, double m_per_s, std::uint32_t seed);

/// A bump at `time_s` (s) that turns the camera by `angle_rad` (rad, [0, pi]) about an axis and
/// moves its optical centre by `translation_m` (m, >= 0) along a direction, the axis and the
/// direction independent and uniform on the unit sphere of the end-effector frame, drawn from
/// (`seed`, `index`) alone (std::seed_seq and std::mt19937, no std distribution): the same
/// arguments give the same bump on every platform. `index` tells apart the bumps of one list.
/// @throws InputError "RandomCameraBump: ..." naming an argument out of range or not finite.
CameraBump RandomCameraBump(double time_s, double angle_rad, double translation_m,
                            std::uint32_t seed, int index = 0);

/// How the simulated robot and camera are built and run. The defaults make a working scene:
/// at HomeJoints the camera sees the tag centred, upright, 0.5 m away.
struct SimRobotOptions {
  /// Joint positions at start, rad; inside the Viper 850's limits.
  Vector6d initial_joints = HomeJoints();
  /// The true hand-eye transform: pose of the camera c in the end-effector frame e. Default
  /// sim::DefaultHandEye(1): the camera 10.3 cm off the flange (etc = (4.6, -2.1, 9.0) cm),
  /// rotated about 90 degrees about the flange's z and a little about x and y. The servo is not
  /// told it. This is the mount at the start: camera_bumps change it during the run
  /// (SimRobot::TrueHandEye() is the current one).
  Eigen::Isometry3d eMc = DefaultHandEye(1);
  /// The target's pose in the base frame. Empty: fMe(initial_joints) * eMc *
  /// NominalTagInCamera() * camera.target->pMo, the target's page centred and upright where the
  /// default tag is (sim/printed_target.h), the tag itself without a camera.target.
  std::optional<Eigen::Isometry3d> fMo;
  /// The tool frame the robot's controller converts FRAME_CAMERA commands with (eMc as the
  /// controller was configured). Empty: the eMc above, a perfectly configured controller (a
  /// camera bump does not reconfigure it). The
  /// servo sends FRAME_END_EFFECTOR commands, so it never relies on this.
  std::optional<Eigen::Isometry3d> tool_eMc;
  /// The camera (image size, intrinsics, tag id and size, image noise; its own noise seed).
  TargetCameraOptions camera;
  double physics_rate_hz = 1000.0;                     ///< integration steps per second
  double state_rate_hz = messages::kRobotStateRateHz;  ///< robot states per second, <= physics
  double camera_rate_hz = messages::kCameraRateHz;     ///< images per second, <= physics
  /// Time from a command's acceptance to its effect on the arm, s; >= 0.
  double command_latency_s = 0.0;
  /// Standard deviation of the Gaussian noise on each published joint position, rad; >= 0.
  /// The published fMe is the forward kinematics of the noisy joints.
  double encoder_noise_rad = 1e-5;
  /// With no accepted command taking effect for this long, the arm stops, s; > 0.
  double watchdog_s = messages::kCommandTimeoutS;
  /// CommandGateOptions::session_release_s, s; > 0.
  double session_release_s = 1.0;
  /// The session id on every published state. Empty: "simrobot-<pid>-<start utime>"
  /// (messages::NewSessionId), new at each start as a restarted robot's.
  std::string session_id;
  /// ViperArm's joint velocity limit, rad/s; > 0.
  double joint_velocity_limit_rad_s = 1.0;
  /// The arm: empty, the simulated Viper 850 (ViperArm at initial_joints, with
  /// joint_velocity_limit_rad_s); else the arm this makes (a driven robot's, robot/visp_arm.h:
  /// initial_joints and joint_velocity_limit_rad_s are then the arm's own business).
  std::function<std::unique_ptr<Arm>()> make_arm;
  /// Seed of the encoder noise (the image noise has camera.seed) and of the dropped images.
  std::uint32_t seed = 1;
  /// Faults of the camera link, for testing a servo.
  /// Fraction of the image slots whose image SimRobotNode does not publish, [0, 1): slot k (the
  /// k-th image due since the clock's start) is dropped when a hash of (seed, k) mapped to
  /// [0, 1) is below it, so a seed drops the same slots in every run and mode (DropsImage).
  double image_drop_fraction = 0.0;
  /// The tag is occluded, images showing background and noise only, from occlusion_start_s
  /// after the clock's start (SimRobot::clock_start_utime) for occlusion_duration_s, s; both
  /// >= 0; a duration of 0 never occludes it.
  double occlusion_start_s = 0.0;
  double occlusion_duration_s = 0.0;
  /// The camera knocked on its mount (CameraBump), in time order: time_s non-decreasing, bumps
  /// at the same time applied in the list's order, each to the eMc the previous one left.
  /// Empty: the camera never moves on the flange.
  std::vector<CameraBump> camera_bumps;
  /// The camera creeping on its mount (CameraDrift), with or without bumps; empty: never.
  std::optional<CameraDrift> camera_drift;
  /// The camera's clock is not the robot's (or a constant transport delay is stamped in): every
  /// image is stamped with its capture time on the robot's clock plus this offset, s (rounded
  /// to whole microseconds); in [-1, 1], may be negative. The robot's clock stays the truth:
  /// the schedules (image slots, occlusion, bumps), the watchdog and the command gate run on
  /// it, so a servo that stamps its commands with the image's utime (sim/sim_robot_node.h)
  /// sends commands shifted by the same offset, and the gate refuses them as stale below
  /// -messages::kCommandTimeoutS (or from the future beyond CommandGateOptions::future_s = 1
  /// s). The bound: a larger offset is no clock skew but another clock (the servo takes it for
  /// a restarted camera), and in lockstep the first images would be stamped before the epoch.
  double camera_time_offset_s = 0.0;
  /// Fault: the arm stops on its own this long after the clock's start, s (>= 0), as an
  /// emergency stop would: from then on fault() says so, the states carry it, and every command
  /// is refused (RefusalReason::kArmFault). Empty: only the arm's own faults (Arm::fault).
  std::optional<double> arm_fault_s;
  /// Whether the node renders and publishes images (and their camera_info_t). False: the arm
  /// only, another node being the camera (`eyeloop camera`); real time only.
  bool publish_images = true;
  /// Whether the node states the camera's intrinsics (camera_info_t) with its images. False: a
  /// camera that states nothing (an older or a third-party camera node), which a servo takes on
  /// its own model.
  bool publish_camera_info = true;
};

/// Whether image slot `slot` (0, 1, ... since the clock's start) is dropped under `options`'
/// image_drop_fraction and seed. Deterministic.
bool DropsImage(const SimRobotOptions& options, int64_t slot);

/// The message of a rendered image: GRAY8, row_stride = width, size = width * height, from the
/// camera session `session_id`.
eyeloop_msgs::camera_image_t ToCameraImage(vision::GrayImage image, int64_t utime, int64_t seq,
                                           const std::string& session_id);

/// @throws InputError "SimRobotOptions: <option> ..." naming the first option out of range or
///         not finite (a pose that fails eyeloop::ValidatePose, a rate <= 0 or, for state and
///         camera, above physics_rate_hz, a negative latency or noise, a camera bump before the
///         one listed ahead of it or giving both eMc and a change, a camera time offset beyond
///         1 s, ...), e.g. "SimRobotOptions: camera_bumps[1].time_s (0.5) is before
///         camera_bumps[0].time_s (2): list the bumps in time order".
void ValidateSimRobotOptions(const SimRobotOptions& options);

/// The simulated robot and camera, stepped in simulated time by its caller.
///
/// Each Step advances the clock by one physics period (1 / physics_rate_hz, rounded to whole
/// microseconds without accumulating drift) after (1) applying the accepted commands whose
/// effect time has come (acceptance time + command_latency_s): the arm follows the last one's
/// end-effector twist, recomputing the joint velocities through eJe at every step; (2) the
/// watchdog: when the last command took effect watchdog_s ago or more, the arm stops and stays
/// still until a new command takes effect; then (3) applying the camera bumps
/// (SimRobotOptions::camera_bumps) due at the new time.
///
/// Not thread-safe.
class SimRobot {
 public:
  using Command = eyeloop_msgs::velocity_command_t;

  /// The clock starts at kStartUtime.
  static constexpr int64_t kStartUtime = 1'000'000;

  /// @throws InputError as ValidateSimRobotOptions.
  explicit SimRobot(const SimRobotOptions& options = {});
  ~SimRobot();
  SimRobot(const SimRobot&) = delete;
  SimRobot& operator=(const SimRobot&) = delete;

  /// The robot's clock, us.
  int64_t now_utime() const { return now_utime_; }
  /// The clock after the next Step, us.
  int64_t NextStepUtime() const;
  /// One physics step (see the class comment).
  void Step();
  /// Steps until now_utime() >= utime.
  void StepUntil(int64_t utime);
  /// Moves the clock to `utime` without simulating the time in between: the arm stops, pending
  /// commands are dropped. The real-time mode starts the clock at the wall clock with it.
  /// Camera bumps already applied stay; those still to come are timed from the new start (and
  /// those due at it, time_s 0, are applied).
  /// @throws InputError when utime < now_utime().
  void RestartClockAt(int64_t utime);

  /// Passes `command` through the gate at now_utime(). An accepted command takes effect
  /// command_latency_s later (at the first Step at or after then); a FRAME_CAMERA twist is
  /// converted to the end-effector frame with tool_eMc: e_twist = eVc c_twist,
  /// e_v = eRc c_v + etc x (eRc c_w), e_w = eRc c_w. A refused command changes nothing but the
  /// gate's counters.
  Verdict ReceiveCommand(const Command& command);
  /// Counts a message on the command channel that could not be decoded (kMalformed).
  void RefuseUndecodableCommand() { gate_.RefuseUndecodable(); }

  /// The robot state at now_utime(): noisy joint positions (encoder_noise_rad), the true joint
  /// velocities, fMe of the noisy joints; seq counts the states made, from 1.
  eyeloop_msgs::robot_state_t State();
  /// The image seen at the current pose (RenderedTagInCamera()), stamped
  /// CameraStampUtime(now_utime()), as ToCameraImage makes it; seq counts the images made, from 1.
  eyeloop_msgs::camera_image_t Image();
  /// The utime an image captured at `capture_utime` of the robot's clock is stamped with:
  /// capture_utime + camera_time_offset_s, us.
  int64_t CameraStampUtime(int64_t capture_utime) const {
    return capture_utime + camera_time_offset_us_;
  }

  /// Bumps the camera now: from now on it renders from `eMc` and TrueHandEye() returns it (for a
  /// change, pass BumpedHandEye(TrueHandEye(), change)). Scheduled camera_bumps still to come
  /// apply on top of it. Counted with the scheduled ones.
  /// @throws InputError "SimRobot::BumpCamera: eMc: ..." when eMc fails eyeloop::ValidatePose.
  void BumpCamera(const Eigen::Isometry3d& eMc);
  /// Camera bumps applied so far: the scheduled ones due and BumpCamera's.
  int64_t camera_bumps_applied() const { return camera_bumps_applied_; }
  /// The clock when the camera was last bumped, or 0 before the first bump, us.
  int64_t last_camera_bump_utime() const { return last_camera_bump_utime_; }

  /// The clock's start: kStartUtime, or the last RestartClockAt, us.
  int64_t clock_start_utime() const { return clock_start_utime_; }
  /// True when the tag is occluded at now_utime() (SimRobotOptions::occlusion_start_s).
  bool TagOccluded() const;
  /// The tag pose the camera renders: TrueTagInCamera(), or while TagOccluded() a pose 1 m behind
  /// the camera, which TargetCamera renders as background and noise only.
  Eigen::Isometry3d RenderedTagInCamera() const;

  /// The arm the robot drives (SimRobotOptions::make_arm).
  const Arm& arm() const { return *arm_; }
  /// Why the arm stopped on its own (its Arm::fault, or SimRobotOptions::arm_fault_s), as of the
  /// last Step, or "" while it obeys. Once set, it stays: the arm stands still, every command is
  /// refused, and the states carry it (robot_state_t::fault, cut to 255 bytes). Thread-safe.
  std::string fault() const;
  /// The clock when the fault was seen (the start of the step), or 0 without one, us.
  int64_t fault_utime() const { return fault_utime_; }

  // Truth, for tests and the demo's summary.
  const Vector6d& TrueJoints() const { return arm_->q(); }
  const Vector6d& TrueJointVelocities() const { return arm_->qdot(); }
  Eigen::Isometry3d TrueEndEffectorPose() const { return arm_->fMe(); }
  /// The camera's true pose on the flange now: options().eMc until the first camera bump, the
  /// bumped one after it (the reference follows later bumps).
  const Eigen::Isometry3d& TrueHandEye() const { return eMc_; }
  /// inv(fMe * TrueHandEye()) * fMo.
  Eigen::Isometry3d TrueTagInCamera() const;
  const Eigen::Isometry3d& fMo() const { return fMo_; }
  const Eigen::Isometry3d& tool_eMc() const { return tool_eMc_; }
  /// True when a joint velocity is not zero.
  bool IsMoving() const;
  /// Times the watchdog stopped a commanded non-zero motion.
  int64_t watchdog_stops() const { return watchdog_stops_; }
  /// The clock when the watchdog last stopped a non-zero motion (the start of the step in which
  /// the arm stood still), or 0 before the first stop, us.
  int64_t last_watchdog_stop_utime() const { return last_watchdog_stop_utime_; }
  /// The clock when the last accepted command was received (ReceiveCommand), or 0, us.
  int64_t last_command_receipt_utime() const { return last_receipt_utime_; }
  /// The clock when the last command to take effect did (its receipt + command_latency_s, at a
  /// step), or 0, us.
  int64_t last_command_effect_utime() const { return last_effect_utime_; }
  /// The clock when the last command to take effect was received, or 0, us. Commands received
  /// since may still be pending (latency).
  int64_t last_effected_command_receipt_utime() const { return last_effected_receipt_utime_; }
  /// The end of the last step in which a joint moved, or 0 if the arm never moved, us.
  int64_t last_motion_utime() const { return last_motion_utime_; }
  /// The gate's counters (accepted, refused per reason) and session.
  const CommandGate& gate() const { return gate_; }
  /// The session id on the published states.
  const std::string& session_id() const { return session_id_; }
  const SimRobotOptions& options() const { return options_; }

 private:
  struct Pending {
    int64_t receipt_utime;
    int64_t effect_utime;
    Vector6d e_twist;
  };

  void ApplyDueCameraBumps();
  /// Takes a new fault of the arm, or the scheduled one (arm_fault_s) when due.
  void TakeFault();

  SimRobotOptions options_;
  std::unique_ptr<Arm> arm_;
  Eigen::Isometry3d fMo_, tool_eMc_;
  Eigen::Isometry3d eMc_;  // the camera's pose on the flange now (bumps applied)
  TargetCamera camera_;
  CommandGate gate_;
  std::string session_id_;
  std::mt19937 rng_;
  int64_t latency_us_, watchdog_us_;
  int64_t clock_start_utime_ = kStartUtime;
  int64_t steps_since_start_ = 0;
  int64_t now_utime_ = kStartUtime;
  std::deque<Pending> pending_;
  mutable std::mutex fault_mutex_;
  std::string fault_;  ///< guarded by fault_mutex_: fault() is asked from other threads
  int64_t fault_utime_ = 0;
  bool commanded_ = false;  // a command has taken effect and the watchdog has not fired since
  Vector6d e_twist_ = Vector6d::Zero();
  int64_t last_effect_utime_ = 0;
  int64_t watchdog_stops_ = 0;
  int64_t last_watchdog_stop_utime_ = 0;
  int64_t last_receipt_utime_ = 0;
  int64_t last_effected_receipt_utime_ = 0;
  int64_t last_motion_utime_ = 0;
  int64_t occlusion_start_us_, occlusion_duration_us_;
  int64_t camera_time_offset_us_;
  size_t next_camera_bump_ = 0;  // options_.camera_bumps[next_camera_bump_] is still to come
  int64_t camera_bumps_applied_ = 0;
  int64_t last_camera_bump_utime_ = 0;
  int64_t state_seq_ = 0;
  int64_t image_seq_ = 0;
};

}  // namespace eyeloop::sim
