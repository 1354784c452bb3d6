// The servo's per-image log as CSV, and its plot (error, velocities, trajectory, hand-eye
// error) as PNG through gnuplot.
#pragma once

#include "servo/servo_node.h"

#include <Eigen/Geometry>

#include <fstream>
#include <optional>
#include <string>

namespace eyeloop::app {

/// What only a simulator knows, logged next to the servo's own view.
struct SimulatorTruth {
  Eigen::Isometry3d cMo;   ///< true tag pose in the camera frame
  Eigen::Isometry3d fMe;   ///< true end-effector pose
  Eigen::Isometry3d cdMo;  ///< the goal the servo was on
  Eigen::Isometry3d eMc;   ///< the camera's true mount
};

/// Writes one CSV line per servo iteration:
/// time_s (image time from the first image), goal, state, detected, error_norm,
/// translation_error_m and rotation_error_deg (the servo's servo::TagPoseError), gain,
/// camera twist c_vx..c_wz, end-effector twist e_vx..e_wz, processing_ms, then with a simulator
/// true_translation_error_m, true_rotation_error_deg (the TagPoseError of the true cMo),
/// true_fMe_x, _y, _z (trajectory of the flange in the base frame, m); then the recalibration:
/// excitation (-1, or which of RR-3507's two initial motions), motion_accepted and
/// handeye_updated (0/1: a keyframe motion, a new usable estimate taken and published), the
/// servo's eMc after the image, eMc_tx, _ty, _tz (m), eMc_qw, _qx, _qy, _qz, and with a
/// simulator true_handeye_error_deg, true_handeye_error_m (that eMc against the true mount).
class ServoLog {
 public:
  /// @throws InputError "<path>: cannot write" when the file cannot be created.
  explicit ServoLog(const std::string& path);
  void Add(const servo::ServoIteration& iteration, const std::optional<SimulatorTruth>& truth);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream file_;
  std::optional<std::int64_t> first_utime_;
};

/// Renders `csv_path` (a ServoLog with truth columns) to `png_path` with gnuplot: the error on a
/// log scale, the end-effector twist, the flange trajectory.
/// @return an empty string on success, else why not (gnuplot missing or failed).
std::string PlotServoLog(const std::string& csv_path, const std::string& png_path);

}  // namespace eyeloop::app
