// A constant time offset between the camera's and the robot's clocks, estimated from the
// stations of a trajectory.
//
// Frames (calib/station.h): f robot base, e end-effector, c camera, o target. Units: metres,
// radians, seconds. Twists are (v, w), linear first, as in ViSP.
//
// Sign convention: the robot pose that goes with an image stamped t (camera clock) is the one
// the robot reported at t + offset (robot clock):
//   station(t) = {fMe(t + offset), cMo(t)}.
// A positive offset means the camera stamps its images early (before the instant they show);
// an image stamped 20 ms late (after the instant it shows) needs offset = -0.020 s.
//
// Re-timing a station to another offset: either by a callback that interpolates the robot's
// states again (StationsAtOffset; recording::RetimedStations does it for a log), or cheaply along
// the end-effector's body twist that a TimedStation keeps, e_twist = (v, w) with
// d/dt fMe = fMe [e_twist]^ (v the velocity of e's origin, w its angular velocity, both
// expressed in e):
//   fMe(t + d) ~= fMe(t) * exp(d [e_twist]^),
// first order in d (exact when the twist is constant over d). servo/log_stations.h takes the
// twist from the robot states around each image.
#pragma once

#include "calib/refinement.h"
#include "calib/station.h"
#include "core/progress.h"

#include <Eigen/Geometry>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace eyeloop::calib {

/// A station with the robot's motion at its time.
struct TimedStation {
  Station station;      ///< fMe at the image's time (plus any offset already applied), cMo
  double time_s = 0.0;  ///< the image's time, camera clock, s
  /// Body twist of e relative to f, expressed in e: (v m/s, w rad/s).
  Eigen::Matrix<double, 6, 1> e_twist = Eigen::Matrix<double, 6, 1>::Zero();
};

/// The constant body twist (v, w) that carries fMe_a to fMe_b in dt_s seconds:
/// log(inv(fMe_a) * fMe_b) / dt_s, the se(3) logarithm (screw motion). dt_s must be > 0.
Eigen::Matrix<double, 6, 1> BodyTwistBetween(const Eigen::Isometry3d& fMe_a,
                                             const Eigen::Isometry3d& fMe_b, double dt_s);

/// fMe * exp(dt_s [e_twist]^): the pose after dt_s seconds (negative: before) at the constant
/// body twist e_twist.
Eigen::Isometry3d MoveByBodyTwist(const Eigen::Isometry3d& fMe,
                                  const Eigen::Matrix<double, 6, 1>& e_twist, double dt_s);

/// The stations with every robot pose moved by offset_s along its twist (see the header); cMo
/// unchanged.
std::vector<Station> Retimed(const std::vector<TimedStation>& stations, double offset_s);

struct TimeOffsetOptions {
  /// The search interval [-range_s, range_s] around the offset already applied, s; > 0. An
  /// offset near a period of a periodic trajectory fits as well as the true one: keep the range
  /// below half the shortest period.
  double range_s = 0.1;
  /// Coarse grid over the interval before the golden-section search; >= 5.
  int grid_points = 41;
  /// The golden-section search stops when its bracket is this narrow, s; > 0.
  double tolerance_s = 1e-6;
  /// Eye-to-hand stations (target on the end-effector): re-timed, then put in eye-in-hand form.
  bool eye_to_hand = false;
  /// Called per evaluation of the profile cost ("time offset", evaluations so far, unknown
  /// total); may be empty.
  ProgressCallback progress;
};

/// What the data say about the offset. `offset_s` and `sigma_s` are set only when `determined`;
/// otherwise `message` says why not (no motion, the best fit at the edge of the interval, a
/// profile too flat to bound the offset within it, too few stations).
struct TimeOffsetEstimate {
  bool determined = false;
  std::string message;
  std::optional<double> offset_s;  ///< the minimiser of the profile cost, s
  std::optional<double> sigma_s;   ///< one standard deviation, from the profile's curvature, s
  /// Profile cost (chi-square, below) at offset 0 minus at offset_s: how much better the
  /// offset fits than none (>= 0; about 1 per sigma squared of offset).
  double cost_decrease = 0.0;
  double range_s = 0.0;  ///< the interval searched
  int evaluations = 0;   ///< of the profile cost (one Gauss-Newton refinement each)
};

/// The stations with their robot poses taken at (their time + offset_s): always the same
/// stations, in the same order, whatever the offset.
using StationsAtOffset = std::function<std::vector<Station>(double offset_s)>;

/// Estimates the offset that makes the stations (eye-in-hand unless options.eye_to_hand) most
/// consistent with one eMc and one fMo, re-timing them with `stations_at` (e.g. by
/// re-interpolating the robot's states, recording::RetimedStations).
///
/// Profile cost: for an offset d, the maximum-likelihood refinement (calib/refinement.h) of eMc
/// and fMo on stations_at(d), with the camera-pose noise covariance S held fixed, and
/// C(d) = sum_i r_i^T S^-1 r_i at its solution (-2 log-likelihood up to a constant). S is
/// estimated from the data (RefinementResult::noise_covariance): first at offset 0 for the
/// grid, then again at the grid's best offset and at the refined one for the golden-section
/// search and the curvature. sigma_s = sqrt(2 / C''(offset)), C'' from a symmetric difference
/// whose step is widened until C rises by about 1 or more: the usual one-sigma of a
/// -2 log-likelihood, valid when the camera-pose errors of successive images are independent
/// (errors correlated over the trajectory make it optimistic). The robot poses are taken as
/// exact: a still robot's encoder noise, re-interpolated or differentiated into a twist, passes
/// for a little motion that the camera does not see, and draws the estimate towards 0 with a
/// sigma that shrinks as 1 / sqrt(N); servo/log_stations.h differentiates over 20 ms to keep it
/// small, and the estimate is reported only when 3 sigma fit in the range.
///
/// The stations should be inliers (e.g. HandEyeEstimate::inliers of calib::Calibrate at offset
/// 0); `initial_eMc` starts every refinement (e.g. that estimate's eMc, or fMc eye-to-hand).
/// No robot pose that moves between offsets -range_s and range_s: "the robot does not move".
/// Never throws on data; @throws InputError when an option is out of range.
TimeOffsetEstimate EstimateTimeOffset(const StationsAtOffset& stations_at,
                                      const Eigen::Isometry3d& initial_eMc,
                                      const TimeOffsetOptions& options = {});

/// EstimateTimeOffset re-timing `stations` along their twists (Retimed): cheap, but first order
/// in the offset, so biased where the twist changes fast (measured at a 20 ms offset: 0.025 ms
/// on a smooth trajectory turning at 0.4 rad/s, but 5.3 ms on the simulated Viper mission,
/// whose joint velocity limit bends the trajectory sharply). Re-interpolating the robot's states
/// (recording::RetimedStations) has no such bias.
TimeOffsetEstimate EstimateTimeOffset(const std::vector<TimedStation>& stations,
                                      const Eigen::Isometry3d& initial_eMc,
                                      const TimeOffsetOptions& options = {});

}  // namespace eyeloop::calib
