// What `eyeloop servo` reports: the --report JSON (the result, the counters, the target losses
// and gaps in the image stream, the hand-eye transforms and the recalibration), and the lines
// it prints of the online recalibration.
#pragma once

#include "calib/online_handeye.h"
#include "servo/servo_node.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace eyeloop::app {

/// What --report says of the image stream: when the tag was lost and whether the servo detected
/// it again, and the gaps between received images longer than the robot timeout (the robot
/// away).
class StreamEvents {
 public:
  /// Counts one image. Every image counts, late ones included (they arrived); one not newer
  /// than the last is out of order, not a gap, and is ignored.
  void Add(const servo::ServoIteration& iteration, double robot_timeout_s);

  /// Sets target_lost_images, first_target_lost_image_utime, last_target_lost_image_utime,
  /// detected_after_last_target_lost, image_gaps (after_image_utime, before_image_utime, gap_s),
  /// detected_after_last_gap and last_image_utime (0 before any image) in `report`.
  void AddTo(nlohmann::ordered_json& report) const;

 private:
  std::optional<std::int64_t> last_image_utime_;
  long target_lost_images_ = 0;
  std::int64_t first_target_lost_utime_ = 0, last_target_lost_utime_ = 0;
  long detected_since_target_lost_ = 0, detected_since_gap_ = 0;
  nlohmann::ordered_json gaps_ = nlohmann::ordered_json::array();
};

/// "mission_complete", "stopped", "timed_out", "lcm_failed" or "numerical_failure".
const char* RunResultName(servo::ServoNode::RunResult result);

/// The online updater's verdict for --report: the linear estimate's, the refined one's, and the
/// eMc the servo takes from them; SI units, undetermined values null.
nlohmann::ordered_json VerdictToJson(const calib::OnlineEstimate& online);

/// A drifting mount's estimated drift for --report (rate: v m/s, w rad/s, as
/// calib::WindowRefinement's; speeds and one-sigma bounds); null when not drifting.
nlohmann::ordered_json DriftToJson(const calib::WindowRefinement& refinement);

/// "1.02 deg/min (1-sigma 0.05), 0.30 mm/min (1-sigma 0.21)": a drift in words.
std::string DriftLine(const calib::WindowRefinement& refinement);

/// The updater's verdict in words: "full, usable: refined over 12 stations, 1-sigma 0.21 deg,
/// 1.3 mm"; the bounds of the estimate the servo would take (the refined one when usable).
std::string VerdictLine(const calib::OnlineEstimate& online);

/// "t (x, y, z) mm, q (w, x, y, z)": an eMc on one line.
std::string PoseLine(const Eigen::Isometry3d& eMc);

/// The recalibration's part of the report, when it ran.
struct RecalibrationReport {
  std::string state_path;
  std::int64_t motions_at_start = 0;  ///< accepted before this run (a restored state's)
  std::int64_t motions_accepted = 0;  ///< since the state began
  std::int64_t motions_in_estimate = 0;
  std::int64_t changes_detected = 0;
  std::int64_t drifts_detected = 0;  ///< times the updater found the mount drifting
  calib::OnlineEstimate verdict;  ///< the updater's final answer
};

/// Everything --report writes, gathered from the node at the end of the run.
struct ServoReport {
  servo::ServoNode::RunResult result = servo::ServoNode::RunResult::kStopped;
  bool mission_complete = false;
  int goal_count = 0;  ///< goals in the mission
  int goal_index = 0;  ///< the goal being servoed to at the end
  std::string session_id;
  std::int64_t robot_sessions =
      0;  ///< robot sessions followed (ServoNode::robot_sessions_followed)
  servo::ServoNodeCounters counters;
  messages::DropCounts drops;  ///< messages refused by validation (ServoNode::drops)
  StreamEvents events;
  Eigen::Isometry3d initial_eMc = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();  ///< the servo's at the end
  std::optional<RecalibrationReport> recalibration;       ///< empty: recalibration off
  /// The followed camera's stated intrinsics against the servo's: "confirmed" (they agree),
  /// "not_stated" (no camera_info_t from it) or "mismatch" (camera_mismatch says why).
  std::string camera_intrinsics = "not_stated";
  std::string camera_mismatch;
  std::string robot_fault;  ///< ServoNode::robot_fault: why the robot stopped its arm, or ""
};

/// The --report JSON: result, mission_complete, goals_reached (all when complete, else
/// goal_index), session_id, robot_sessions, the image and command counters, messages_dropped
/// (DropCountsToJson, app/drop_log.h), camera_intrinsics (and camera_mismatch when it is
/// "mismatch"), robot_fault (when the robot reported one), the StreamEvents fields, initial_eMc,
/// eMc, and recalibration ({"enabled": false}, or its counts and verdict).
nlohmann::ordered_json ServoReportToJson(const ServoReport& report);

}  // namespace eyeloop::app
