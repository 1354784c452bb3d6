// eyeloop's servo as an LCM node: the LCM adapter of the transport-free servo loop
// (servo/servo_loop.h). It subscribes the camera images and the robot state, decodes them, hands
// them to the loop, and publishes what the loop answers for each image: a velocity command
// (end-effector frame), a servo status, and a hand-eye estimate when recalibration made one.
//
// Every received message is validated before it is decoded (messages/validated_decode.h): one
// that fails is dropped, counted by channel and kind (drops()), and given to the drop callback;
// the node keeps running.
//
// Robot states come from one robot session at a time (messages/session_lock.h), in seq order.
// A state is refused (foreign_session) when it comes from an arm that obeys another servo
// session, or from another robot session while the one followed is alive; a state of an arm
// that obeys this node's commands takes the lock at once (a restarted robot, once it has taken
// this servo's commands), or, once the one followed has been silent for
// robot_session_release_s, with its robot_session_takeover_states-th state in a row numbered one
// by one. States out of order are refused as replayed. On an unauthenticated
// LCM group, a sender that copies the followed robot's session cannot be told apart. Images
// likewise come from one camera session at a time: another camera's (or another sender's) are
// refused as foreign_session before they reach the detector.
//
// Camera intrinsics: a camera node states its images' intrinsics (camera_info_t on
// messages::kCameraInfoChannel). When it does, for the camera session the node follows, and
// they disagree with the node's own (vision/intrinsics_agreement.h: by more than
// kIntrinsicsAgreementPx anywhere in the image, or another image size), every pose the node
// would compute from those images would be wrong: it uses none of them, commands zero, and Run
// returns kCameraMismatch with the reason (camera_mismatch()); so it does for a camera that
// states intrinsics that are not valid, or an image size other than its images'. A camera that
// states nothing is taken on the node's own model, and so are the images of a session that
// arrive before its first statement: eyeloop camera and simrobot state theirs just before
// their first image, but a servo started while a camera runs uses up to one statement period
// (messages::kCameraInfoPeriodS) of its images on its own model. Statements are not
// authenticated: on an open LCM group, a process that forges one for the followed session stops
// the servo (a safe stop: zero commanded).
//
// Channels and rates: messages/channels.h. Timing: each command is stamped with the utime of the
// image it answers plus the node's processing time, so it is consistent with the camera's clock
// both in real time and in a simulator's lockstep time (sim/sim_robot_node.h).
#pragma once

#include "messages/camera_info_message.h"
#include "messages/session_lock.h"
#include "messages/validated_decode.h"
#include "servo/servo_loop.h"

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace eyeloop::servo {

/// The loop's options and the node's own.
struct ServoNodeOptions : ServoLoopOptions {
  /// The session id stamped on every command. Empty: "servo-<pid>-<start utime>".
  std::string session_id;
  /// The robot session the node follows is released after this long without a state from it
  /// (a restarted robot has a new session), s; in (0, 3600].
  double robot_session_release_s = 0.5;
  /// After that, another robot session is followed from its this-many-th state in a row
  /// numbered one by one (a robot's states are; messages::SessionLock); in [1, 1000].
  int robot_session_takeover_states = 10;
  /// The camera session, likewise: released after robot_session_release_s without an image from
  /// it, then another followed from its this-many-th image in a row numbered one by one; in
  /// [1, 1000].
  int camera_session_takeover_images = 3;
};

class ServoNode {
 public:
  /// Subscribes on `lcm` (kept by reference; it must outlive the node).
  /// @throws InputError on invalid options (no goal, bad intrinsics, tag size; ServoLoop).
  ServoNode(lcm::LCM& lcm, ServoNodeOptions options);
  ~ServoNode();
  ServoNode(const ServoNode&) = delete;
  ServoNode& operator=(const ServoNode&) = delete;

  /// Called after each image is handled and its messages published, in the thread that handles
  /// LCM, with ServoIteration::processing_s set.
  void OnIteration(std::function<void(const ServoIteration&)> callback) {
    on_iteration_ = std::move(callback);
  }

  /// The servo itself: its hand-eye estimate can be replaced at any time (SetHandEye).
  VisualServo& servo() { return loop_.servo(); }
  const std::string& session_id() const { return session_id_; }
  int goal_index() const { return loop_.goal_index(); }
  /// Every goal reached; the node then commands zero twists.
  bool MissionComplete() const { return loop_.MissionComplete(); }
  const ServoNodeCounters& counters() const { return loop_.counters(); }
  /// The messages refused by validation, by channel and kind.
  const messages::DropCounts& drops() const { return drops_; }
  /// The robot session followed now, or "" when none is (none yet, or it went silent).
  std::string robot_session() const;
  /// How many robot sessions the node has followed (1 for a robot that never restarted).
  std::int64_t robot_sessions_followed() const { return robot_session_.sessions_taken(); }
  /// How many camera sessions the node has followed.
  std::int64_t camera_sessions_followed() const { return camera_session_.sessions_taken(); }
  /// Called for each refused message, in the thread that handles LCM (the executable logs it;
  /// the node prints nothing).
  void OnDrop(std::function<void(const std::string& channel, const messages::Rejection&)> callback) {
    on_drop_ = std::move(callback);
  }
  /// Why the followed camera's stated intrinsics are not the node's; empty while they agree or
  /// none were stated.
  const std::string& camera_mismatch() const { return camera_mismatch_; }
  /// Whether the camera session whose images the node used last stated intrinsics that agree
  /// with the node's.
  bool camera_intrinsics_confirmed() const;
  /// Why the followed robot stopped its arm ("robot session ID: " and its robot_state_t::fault,
  /// made printable), or "" while none said so.
  const std::string& robot_fault() const { return robot_fault_; }
  /// The online updater, when recalibration is enabled.
  const calib::OnlineHandEye* updater() const { return loop_.updater(); }

  enum class RunResult {
    kMissionComplete,
    kStopped,
    kTimedOut,
    kLcmFailed,
    kNumericalFailure,
    kCameraMismatch,  ///< the followed camera's intrinsics are not the node's (camera_mismatch())
    kRobotFault,      ///< the followed robot stopped its arm on a fault (robot_fault())
  };
  /// Handles LCM messages until the mission is complete and `linger_s` more seconds have
  /// passed (wall time, zero commands holding the arm), `stop` is set, `timeout_s` wall
  /// seconds have passed (0: no timeout), or the loop gave up after numerical failures in a
  /// row (ServoLoop::GaveUp; its last command was a zero twist), or the followed camera's
  /// intrinsics disagree with the node's (kCameraMismatch), or the followed robot reports a
  /// fault (kRobotFault: its arm stopped on its own; the node commands nothing after it). A signal
  /// interrupting the wait is not a failure: the loop looks at `stop` again (messages/lcm_wait.h);
  /// kLcmFailed only when LCM cannot receive. When it returns for `stop`, a timeout, a camera
  /// mismatch or an LCM failure or a robot fault after commanding the arm, it first publishes a
  /// zero twist (PublishZeroCommand).
  RunResult Run(const std::atomic<bool>& stop, double linger_s = 0.2, double timeout_s = 0.0);

  /// Publishes a zero end-effector twist in this session, stamped as the last image's utime
  /// plus the wall time since it was received (consistent with the commands before it), so
  /// that the arm stops now rather than at its watchdog. Nothing before the first command.
  void PublishZeroCommand();

 private:
  void HandleImage(const lcm::ReceiveBuffer* buffer, const std::string& channel);
  void HandleRobotState(const lcm::ReceiveBuffer* buffer, const std::string& channel);
  void HandleCameraInfo(const lcm::ReceiveBuffer* buffer, const std::string& channel);
  /// Whether the image `width` x `height` of camera `session` may be used: false (and
  /// camera_mismatch_ set) when the session stated intrinsics that disagree with the node's,
  /// intrinsics that are not valid, or another image size.
  bool CameraAgrees(const std::string& session, int width, int height);
  /// Whether `state` comes from the robot session the node follows (taking or switching the
  /// lock as the session rule says); drops and counts it otherwise.
  bool FollowRobotSession(const eyeloop_msgs::robot_state_t& state, const std::string& channel);
  void Drop(const std::string& channel, const messages::Rejection& rejection);
  void PublishCommand(const Vector6d& e_twist, std::int64_t utime);

  lcm::LCM& lcm_;
  ServoLoop loop_;
  std::string session_id_;
  messages::SessionLock robot_session_;   ///< in microseconds of the steady clock
  messages::SessionLock camera_session_;  ///< likewise
  std::vector<lcm::Subscription*> subscriptions_;
  std::function<void(const ServoIteration&)> on_iteration_;
  std::function<void(const std::string&, const messages::Rejection&)> on_drop_;
  messages::DropCounts drops_;
  std::int64_t last_image_utime_ = 0;                            ///< of the last image handled
  std::chrono::steady_clock::time_point last_image_received_;  ///< when it arrived
  std::int64_t command_seq_ = 0;  ///< of the last command published
  std::int64_t status_seq_ = 0;   ///< of the last status published (its `iteration` field)
  /// Camera sessions that stated intrinsics. At most kMaxCameraSessions are kept; beyond, the
  /// oldest statement but the followed session's is forgotten (each camera restates its own
  /// every second).
  std::map<std::string, messages::CameraStatement> camera_statements_;
  std::vector<std::string> camera_statement_order_;  ///< sessions, oldest first
  static constexpr std::size_t kMaxCameraSessions = 16;
  std::string camera_mismatch_;
  std::string robot_fault_;
  std::string last_camera_session_;  ///< of the last image used
};

}  // namespace eyeloop::servo
