// The demo's closed loop: the simulated arm and camera (sim::SimRobotNode) and eyeloop's servo
// (servo::ServoNode) in one process on LCM's memq://, in lockstep simulated time, through a
// mission of goals; progress on the terminal, a summary per goal against the simulator's truth.
#pragma once

#include "servo/servo_node.h"
#include "sim/sim_robot.h"

#include <nlohmann/json.hpp>

#include <atomic>

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace eyeloop::app {

struct MissionDemoOptions {
  servo::ServoNodeOptions servo;  ///< with its mission and initial eMc
  sim::SimRobotOptions robot;     ///< with the true eMc
  double max_goal_s = 30.0;       ///< simulated seconds allowed per goal
  std::string log_path;           ///< CSV log (ServoLog); empty: none
  std::string plot_path;          ///< PNG plot of the log; empty: none (needs log_path)
  /// An LCM log of every message of the mission (app/lcm_recorder.h), for
  /// `eyeloop calibrate --lcm-log`; empty: none.
  std::string record_path;
  /// When given and set (a signal: app/stop_signal.h), the mission stops after the current
  /// image, the servo commanding zero velocity (MissionDemoResult::stopped).
  const std::atomic<bool>* stop = nullptr;
};

/// How far a hand-eye transform is from the truth: rotation angle (deg), translation (m).
struct HandEyeError {
  double rotation_deg = 0.0;
  double translation_m = 0.0;
};
HandEyeError HandEyeErrorAgainst(const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& truth);

/// `eMc` turned by `rotation_deg` about an axis through the camera centre (axis in the camera
/// frame) and that centre moved by `translation_mm` (in the end-effector frame), the axis and
/// the direction drawn from `seed` (the same for a given seed): a camera knocked after its
/// calibration. Its HandEyeErrorAgainst(eMc) is (rotation_deg, translation_mm / 1000) for
/// rotations up to 180 deg.
Eigen::Isometry3d DisplacedHandEye(const Eigen::Isometry3d& eMc, double rotation_deg,
                                   double translation_mm, std::uint32_t seed);

struct GoalOutcome {
  std::string name;
  bool reached = false;
  double time_s = 0.0;  ///< simulated seconds from the goal's start
  /// servo::TagPoseError of the true tag pose when the goal was reached.
  double true_translation_error_m = 0.0;
  double true_rotation_error_rad = 0.0;
  /// The camera centre's distance from where the goal puts it (translation of true cdMc), m.
  double true_camera_centre_error_m = 0.0;
  double decay_rate_per_s = 0.0;     ///< fitted rate of ||e|| (servo/decay_fit.h); 0 unknown
  double decay_rate_error = 0.0;     ///< |rate / lambda - 1|
  double decay_log_deviation = 0.0;  ///< RMS deviation of ln ||e|| from the fitted exponential
};

/// A change of the camera's mount the updater reported.
struct ChangeReport {
  double time_s = 0.0;  ///< simulated seconds from the start, of the image that confirmed it
  /// From the simulator's last knock before it (s); negative when there was none: a false alarm.
  double latency_s = -1.0;
  bool by_change_detector = false;  ///< else by the window's test against its settled estimate
  /// The knock's rotation as the change detector estimated it (deg); zero otherwise.
  double rotation_deg = 0.0;
};

/// A knock the simulator made.
struct KnockReport {
  double time_s = 0.0;  ///< simulated seconds from the start
  HandEyeError size;    ///< the new mount against the old one
};

struct MissionDemoResult {
  std::vector<GoalOutcome> goals;
  bool mission_complete = false;
  bool stopped = false;  ///< MissionDemoOptions::stop ended the mission before it was complete
  long images = 0;
  long commands = 0;
  long commands_refused = 0;          ///< by the robot's gate (should be 0)
  double processing_median_ms = 0.0;  ///< image received to command published
  double processing_p99_ms = 0.0;
  double wall_s = 0.0;
  /// Online recalibration: the servo's eMc against the simulator's truth at the start and at the
  /// end (deg, m), motions the updater accepted, estimates applied.
  HandEyeError initial_handeye_error;
  HandEyeError final_handeye_error;
  /// The largest error of the servo's eMc against the camera's current true mount, on every
  /// image from the first goal reached to the end (each component's own largest; deg, m): how
  /// well a drifting mount (sim::CameraDrift) is tracked. Zero before the first goal.
  HandEyeError tracking_error_max;
  /// The simulated camera drifted (SimRobotOptions::camera_drift), by this much from the start
  /// to the end of the mission.
  bool drifted = false;
  HandEyeError drift;
  long motions_accepted = 0;
  long handeye_updates = 0;
  /// The servo's final eMc is within 0.1 deg and 1 mm of the current mount (the simulator's
  /// truth after its last knock).
  bool handeye_within_target = false;
  /// The updater's own final estimate: usable or not, refined (the window's maximum likelihood)
  /// or linear, and how many of the window's stations were measured on the current mount.
  bool online_usable = false;
  bool online_refined = false;
  HandEyeError online_error;
  HandEyeError online_sigma;  ///< its one-sigma bounds (deg, m)
  int window_stations = 0;
  int window_stations_current_mount = 0;
  /// The batch maximum-likelihood estimate (calib/refinement.h) on every station measured since
  /// the simulator's last knock (every image with the tag, not the updater's keyframes; with the
  /// drift model when the camera drifted, its eMc the one at the end), against the truth, and the
  /// ratio of the servo's final error to it; `has_batch` when it converged.
  bool has_batch = false;
  HandEyeError batch_error;
  int current_mount_stations = 0;
  long camera_bumps = 0;              ///< knocks the simulator made
  std::int64_t changes_detected = 0;  ///< by the updater
  std::int64_t drifts_detected = 0;   ///< drifting mounts the updater found
  bool drifting_at_end = false;       ///< the updater's model of the mount at the end
  /// With drifting_at_end: the drift the updater estimated (deg/min, mm/min).
  double drift_rotation_deg_per_min = 0.0;
  double drift_translation_mm_per_min = 0.0;
  std::vector<KnockReport> knocks;
  std::vector<ChangeReport> changes;
  long events_recorded = 0;           ///< in record_path
  nlohmann::ordered_json json;
};

/// Runs the mission, printing progress on `out` as step `step` of the demo.
MissionDemoResult RunMissionDemo(const MissionDemoOptions& options, const std::string& step,
                                 std::ostream& out);

/// The demo's mission for `seed` with the servo options `servo`: DefaultDemoMission, the
/// simulated arm with the true eMc sim::DefaultHandEye(seed) and seeded noise, recalibration on
/// or off, with the demo's one-sigma bounds for using an estimate. The servo starts from the
/// true eMc (set servo.eMc to start elsewhere).
MissionDemoOptions DemoMissionOptions(servo::ServoNodeOptions servo, bool recalibration,
                                      std::uint32_t seed);

/// The demo's default mission: three goals around the simulator's nominal view (the tag centred,
/// upright, 0.5 m ahead): closer and tilted, off-centre and turned, back to the nominal view.
std::vector<servo::Goal> DefaultDemoMission();

}  // namespace eyeloop::app
