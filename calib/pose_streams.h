// Two unsynchronized streams of time-stamped poses, a robot's fMe(t) and a camera's cMo(t) (the
// ETH hand_eye_calibration datasets: 50 Hz against 30 Hz, an unknown constant offset between the
// clocks), turned into calibration stations.
//
// Time convention (calib/time_offset.h): the robot pose that goes with a camera sample stamped t
// (camera clock) is the robot's at t + offset (robot clock).
//
// Frames: f robot base, e end-effector, c camera, o target. Units: metres, radians, seconds.
#pragma once

#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace eyeloop::calib {

struct TimedPose {
  double t_s = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

/// The pose of `stream` (strictly increasing times) at `t_s`, interpolated on SE(3) between the
/// two samples around it (InterpolatePose); none before the first or after the last sample, or
/// when those two samples are more than `max_gap_s` apart (a gap in the stream).
std::optional<Eigen::Isometry3d> PoseAt(const std::vector<TimedPose>& stream, double t_s,
                                        double max_gap_s);

/// The offset at which the two streams' angular speeds agree best, found by correlating them.
/// The angular speed is the stream's own (the rotation between poses `baseline_s` apart over
/// that time): for a rigid camera mount it is the same for fMe and cMo whatever eMc is, eye-in-hand
/// or eye-to-hand, so no calibration is needed to align them.
struct CoarseTimeOffset {
  bool found = false;
  std::string message;       ///< why not, when not found
  double offset_s = 0.0;     ///< the correlation's peak (parabola through the best three)
  double correlation = 0.0;  ///< normalized, at the peak, in [-1, 1]
  bool at_edge = false;      ///< the peak is at the edge of the searched interval
  double overlap_s = 0.0;    ///< the time both streams cover at the peak
};

struct CoarseTimeOffsetOptions {
  double center_s = 0.0;    ///< the interval searched is center_s +- range_s
  double range_s = 1.0;     ///< > 0
  double step_s = 0.005;    ///< the grid, > 0
  double baseline_s = 0.1;  ///< the angular speed's baseline, > 0: longer averages more noise
  double max_gap_s = 0.2;   ///< a stream's gap longer than this is left out
};

CoarseTimeOffset CorrelateAngularSpeeds(const std::vector<TimedPose>& robot,
                                        const std::vector<TimedPose>& camera,
                                        const CoarseTimeOffsetOptions& options = {});

/// Up to `count` of `poses` (robot poses fMe at the candidate samples), chosen to be far apart:
/// greedy farthest-point sampling under the distance angle(R_a^T R_b) + |t_a - t_b| / 0.1 m, from
/// the first pose on. Returned as indices into `poses`, increasing.
std::vector<size_t> SelectSpreadPoses(const std::vector<Eigen::Isometry3d>& poses, size_t count);

}  // namespace eyeloop::calib
