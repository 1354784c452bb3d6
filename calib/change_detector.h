// Detects a changed eMc (a camera knocked on its mount) from the last stations alone, whatever
// the online updater knows: no settled estimate is needed, so a knock during the first motions
// is seen as well as one at the end of a mission.
//
// A change-point test over a short window of stations in time order (every station measured,
// keyframe or not, so a knock is seen while the arm stands still):
//  - H0: one eMc and one fixed target fMo explain every station of the window,
//      cMo_i = inv(eMc) * inv(fMe_i) * fMo  (plus camera pose noise);
//    fitted by Gauss-Newton over (eMc, fMo), damped so that the directions a short window does
//    not determine stay where they start (the updater's best eMc, or the caller's prior);
//  - H1_k: from station k on the camera sits at eMc * exp(kappa), kappa = (v, w) a twist in the
//    camera frame (a knock), the target unchanged. The likelihood ratio of H1_k against H0,
//    linearised at the H0 fit, is the decrease of the residuals' chi-square; it is scanned over
//    every k with enough stations on both sides (prefix sums: linear in the window's size).
// The noise covariance (six variances of the camera-frame pose residual) is estimated from the
// residuals of the best H1 fit, robustly (medians), so that a change cannot inflate it and one
// wrong detection cannot either. The decision is taken with the noisier of the two sides' own
// noise (the whole window's, before k, after k; an AprilTag seen face-on has a rotation noise
// several times that of one seen at an angle, and a change of noise is no knock). A change is
// declared when, at the best k,
//  - the ratio exceeds `min_likelihood_ratio` (chi-square with 6 degrees of freedom: 50 happens
//    by chance about once in 10^8 tests), and
//  - the knock is visible in a single station: kappa moves one station's pose residual by more
//    than `min_single_station_sigmas` standard deviations. Pose noise that is correlated from
//    one image to the next (a still camera sees nearly the same image) cannot fake that, nor can
//    a slow drift of the mount, which the updater's forgetting follows instead. On a mount known
//    to drift (the rate given to Add), the knock must also move that image by more than
//    drift_allowance times what the drift moves it between the two sides' mean times (both in
//    sigmas: a still camera's noise is so low that a drift of a degree a minute moves it by
//    several sigmas in two seconds);
//  - no lag explains it: an image paired with the robot's pose of a moment before or after
//    (a camera clock off the robot's, a late frame) is off by the arm's motion over that lag,
//    Ad(cMe) xi_i lag for the flange's twist xi_i, which stays the same while the velocity does,
//    a step where a fast motion starts. When one lag within max_timing_lag_s explains
//    timing_explained_fraction of what the knock moves the stations after k (in sigmas), it is
//    the timing, no knock (a knock is mistaken for one only when it happens to turn and shift
//    the camera as the arm's own motion over a few frames would);
//  - the new mount explains the stations after k: refitted (Gauss-Newton on the new eMc, the
//    target kept), the median of their squared Mahalanobis distances is below
//    `max_median_chi2_after`. A short burst of wrong poses (a flip the tracker corrects) is no
//    rigid mount, and fails this.
// The stations after the change are kept, those before it dropped.
//
// Frames as in station.h: fMe the robot's flange in its base, cMo the target in the camera; eMc
// and fMo estimated. Residuals as in refinement.h: r_t = predicted cto - measured cto (m), r_R =
// log(predicted cRo * measured cRo^T) (rad), camera frame. Units: metres, radians, seconds.
#pragma once

#include "calib/station.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <deque>
#include <optional>

namespace eyeloop::calib {

struct ChangeDetectorOptions {
  /// Stations kept (oldest dropped first); 60 is two seconds of images at 30 Hz.
  int capacity = 60;
  /// Stations needed before and after a candidate change: after it, the detection latency (8 is
  /// 0.27 s at 30 Hz); before it, what a second knock soon after a first needs. Before it, a
  /// station counts by its robust weight (a wrong pose counts little).
  int min_stations_before = 6;
  int min_stations_after = 8;
  /// A change needs a likelihood ratio (chi-square, 6 degrees of freedom) above this...
  double min_likelihood_ratio = 50.0;
  /// ... and a knock that moves one station's residual by more than this many sigmas.
  double min_single_station_sigmas = 8.0;
  /// ... and stations after it that one new eMc explains (the median of chi-square with 6
  /// degrees of freedom is 5.3).
  double max_median_chi2_after = 30.0;
  /// Floors of the estimated noise (standard deviations, camera frame): perfect data must not
  /// make every rounding error a knock.
  double min_translation_sigma_m = 2e-5;
  double min_rotation_sigma_rad = 2e-5;
  /// Gauss-Newton iterations of the H0 fit per station (warm-started from the last fit).
  int iterations = 3;
  /// A change that a lag of the images against the robot's poses of at most this (s) explains
  /// to this fraction (file comment) is no knock; a lag beyond it is a clock to fix, not a
  /// knock to ignore.
  double max_timing_lag_s = 0.1;
  double timing_explained_fraction = 0.8;
  /// A knock on a drifting mount must move an image by more than this many times what the
  /// drift moves it between the stations before and after the change (file comment); > 0.
  double drift_allowance = 3.0;
};

/// A detected change.
struct DetectedChange {
  std::int64_t first_index = 0;  ///< the first station on the new mount (Keyframe index)
  double first_time_s = 0.0;     ///< its time
  double detected_time_s = 0.0;  ///< the time of the station that confirmed it
  int stations_after = 0;        ///< stations on the new mount when it was confirmed
  double likelihood_ratio = 0.0;
  /// The knock's rotation w of kappa = (v, w) (the new eMc is about eMc * exp(kappa), camera
  /// frame), rad. Its translation v is not given: while the arm barely moves, v trades off
  /// against the window's poorly determined eMc and target, and the linearised fit can put it
  /// anywhere; the rotation does not.
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();
};

/// The test's figures at the last station, for logs and tests.
struct ChangeTest {
  bool ran = false;               ///< the window had enough stations
  int best_split = 0;             ///< stations before the best candidate change
  double likelihood_ratio = 0.0;  ///< at best_split
  double single_station_sigmas = 0.0;
  /// The estimated noise (standard deviations, camera frame): translation (m), rotation (rad).
  Eigen::Vector3d translation_sigma_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_sigma_rad = Eigen::Vector3d::Zero();
};

class ChangeDetector {
 public:
  /// @throws InputError for options out of range (capacity below min_stations_before +
  /// min_stations_after, non-positive thresholds, floors or iterations).
  explicit ChangeDetector(const ChangeDetectorOptions& options = {});

  /// One station (validated by the caller: finite rigid poses), with its index and time in
  /// observation order, and the eMc to start the fit from when the detector has none of its own
  /// (the updater's best estimate, or the caller's prior), and the mount's known drift rate
  /// (refinement.h's model: v m/s, w rad/s, end-effector frame; zero for a fixed mount: file
  /// comment). Returns the change it confirms, if any; the stations before the change are then
  /// dropped. Cost: a few Gauss-Newton iterations and one scan over at most `capacity` stations.
  std::optional<DetectedChange> Add(
      const Station& station, std::int64_t index, double time_s,
      const Eigen::Isometry3d& reference_eMc,
      const Eigen::Matrix<double, 6, 1>& drift_rate = Eigen::Matrix<double, 6, 1>::Zero());

  /// Forgets every station (a restart decided elsewhere).
  void Clear();

  /// The fit's eMc (valid once a test ran).
  const std::optional<Eigen::Isometry3d>& eMc() const { return eMc_; }
  const ChangeTest& last_test() const { return last_test_; }
  int size() const { return static_cast<int>(stations_.size()); }
  const ChangeDetectorOptions& options() const { return options_; }

 private:
  struct Entry {
    Station station;
    std::int64_t index = 0;
    double time_s = 0.0;
  };
  void FitNoChange();
  std::optional<DetectedChange> Test(const Eigen::Matrix<double, 6, 1>& drift_rate);

  /// The median squared Mahalanobis distance of the stations from `split` on, with eMc refitted
  /// from `eMc_after` and the target at `fMo`, under the noise `sigma`.
  double MedianChi2After(int split, Eigen::Isometry3d eMc_after, const Eigen::Isometry3d& fMo,
                         const Eigen::Matrix<double, 6, 1>& sigma) const;

  ChangeDetectorOptions options_;
  std::deque<Entry> stations_;
  std::optional<Eigen::Isometry3d> eMc_;
  Eigen::Isometry3d fMo_ = Eigen::Isometry3d::Identity();
  ChangeTest last_test_;
};

}  // namespace eyeloop::calib
