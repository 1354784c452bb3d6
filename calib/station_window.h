// The online updater's maximum-likelihood stage: a bounded window of keyframe stations, refined
// with RefineMaximumLikelihood (refinement.h) over eMc and the fixed target pose fMo.
//
// Why: the linear method (3.13, 3.14) chains motions and weights every equation alike; a servo's
// stations all see one fixed target, and the maximum-likelihood fit over (eMc, fMo) uses that, and
// weights each pose by its own estimated noise. On the same stations it is several times more
// accurate than the linear answer (docs/benchmarks/accuracy.md), so the updater offers it when it
// can.
//
// Bounded: at most `capacity` stations, so the cost of a refinement does not grow with the
// mission. When the window is full the least informative station goes: of the two stations
// whose robot poses fMe are closest (rotation angle + translation / pose_length_m), the older
// one. The few large motions that determine eMc (RR-3507's two initial motions, 3.6.2) are thus
// kept while the many near-identical stations of a converged servo replace one another.
//
// Nothing measured is thrown away, though: a station that leaves the window, and every consistent
// station that never enters it (Absorb: the frames between keyframes), is marginalized into a
// prior on (eMc, fMo) (refinement.h's RefinementPrior, linearized at the current refinement), as a
// fixed-lag smoother does; the refinement then minimizes the window's cost plus the prior's, and
// its covariance holds both. The prior forgets with a time constant (prior_memory_s), so a mount
// that creeps is followed; a change restarts it with the window.
//
// A mount that creeps (a slow drift, thermal or a loosening screw) is not a knock: it moves every
// station a little, and a fixed-mount estimate lags it by the window's memory. At every
// refinement the window tests its stations for a drift (refinement.h's score test, in their time
// order); drift_confirmations refinements in a row beyond drift_chi2 switch the model to a mount
// moving at a constant rate, estimated with eMc, whose eMc is the one at the newest station. While
// drifting the window keeps only the last drift_horizon_s of stations (over which a constant rate
// holds), takes in a station every sample_interval_s whether keyframe or not (a drift shows while
// the arm stands still) and marginalizes nothing (the prior describes a fixed mount);
// drift_confirmations
// refinements in a row whose estimated rate is within fixed_chi2 end it.
//
// A changed eMc (a camera knocked on its mount) makes new stations disagree with the refined
// model: the Mahalanobis distance of a station's pose residual, under the estimated residual
// covariance, beyond change_chi2 (6 degrees of freedom). Every station is judged, keyframe or
// not, so a knock is seen even while the servo stands still. One such station is held back as a
// suspect (a wrong detection); change_confirmations of them in a row are a change: the window
// then restarts from the suspects, since the older stations described the old mount.
//
// Frames as in station.h (fMe, cMo; eMc, fMo estimated); units metres, radians, seconds.
#pragma once

#include "calib/keyframes.h"
#include "calib/refinement.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>
#include <vector>

namespace eyeloop::calib {

struct StationWindowOptions {
  /// Stations kept; 0 turns the maximum-likelihood stage off.
  int capacity = 48;
  /// Lengths this long count as much as one radian when comparing robot poses (m).
  double pose_length_m = 0.1;
  /// The refinement runs, and its estimate may be used, from this many stations on.
  int min_stations = 8;
  /// A station is suspect when the squared Mahalanobis distance of its residual exceeds this:
  /// 100 is ten sigmas, far beyond chance (chi-square with 6 degrees of freedom passes 40 once in
  /// a million), so that timing errors of a moving arm are not taken for a change, while a knock
  /// of a few tenths of a degree on a pose noise of 1 mrad still is...
  double change_chi2 = 100.0;
  /// ... and this many suspects in a row (a third of a second of images at 30 Hz) are a changed
  /// eMc: a wrong detection, or a pose flip the tracker corrects, lasts less.
  int change_confirmations = 10;
  /// After change_confirmations suspects in a row: restart the window from them (a changed
  /// eMc), or, when false, take them in as consistent (the refined model was too confident)
  /// and leave changes to another test (the online updater's change detector).
  bool restart_on_change = true;
  /// Stations judged only once the window has this many (a covariance estimated from fewer is
  /// too rough to test against).
  int min_stations_to_judge = 12;
  /// Marginalize the stations that leave the window, and those Absorb is given, into a prior
  /// (header comment); off: they are dropped.
  bool marginalize = true;
  /// The prior's information decays as exp(-age / prior_memory_s), s; > 0.
  double prior_memory_s = 30.0;
  /// While no keyframe comes (a servo standing still, or moving slowly), the updater refines
  /// again after this many stations absorbed; >= 1.
  int refine_after_absorbed = 30;
  /// Stations are absorbed at a refinement of at least this many stations, whose noise estimate
  /// weighs them (a noise estimated from fewer is too rough: an underestimate would make the
  /// prior overconfident for good), or the capacity when smaller; >= min_stations.
  int min_stations_to_absorb = 24;
  /// Stations given to Absorb before there is such a refinement (the first excitation turns, or
  /// those after a change) wait, at most this many (the oldest go first), and are absorbed once
  /// one exists, each judged against it first; >= 0.
  int max_deferred = 450;
  /// The drift test and model (header comment): off, the mount is taken as fixed.
  bool detect_drift = true;
  /// A fixed mount passes 40 once in 2.7 million refinements (chi-square, 6 degrees of freedom)...
  double drift_chi2 = 40.0;
  /// ... and a drift within 12.6 (the 95th percentile of a fixed mount) is none.
  double fixed_chi2 = 12.6;
  /// Refinements in a row, each with newer stations than the last, that start or end a drift;
  /// >= 1.
  int drift_confirmations = 2;
  /// While drifting, stations older than this (s, before the newest) leave the window; > 0.
  double drift_horizon_s = 45.0;
  /// A station given to Absorb joins the window instead, when it comes this long (s) after the
  /// window's newest and the window cannot absorb: while drifting (a full window then drops its
  /// oldest), and while too thin to absorb (then only until full: the first turns give few
  /// keyframes, and a drift or the noise shows in the stations between them); >= 0.
  double sample_interval_s = 1.0;
};

/// The last maximum-likelihood answer on the window.
struct WindowRefinement {
  bool valid = false;  ///< it ran and converged
  int stations = 0;    ///< how many stations it used
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d fMo = Eigen::Isometry3d::Identity();
  double scale = 1.0;  ///< the camera translations' common scale (1 when metric)
  /// RefinementResult's eMc_covariance (translation, rotation; end-effector frame) and
  /// noise_covariance (the residuals' camera part, camera frame).
  Eigen::Matrix<double, 6, 6> eMc_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> noise_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  RobotNoise robot_noise;  ///< RefinementResult's robot_noise
  /// The time of the newest station (s): eMc is the mount then.
  double time_s = 0.0;
  /// The mount was modelled as drifting (header comment): drift_rate (v m/s, w rad/s, the
  /// perturbation of eMc per second) and its covariance; zero otherwise.
  bool drifting = false;
  Eigen::Matrix<double, 6, 1> drift_rate = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> drift_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// RefinementResult's drift_statistic: the score test of a fixed mount, or the Wald
  /// statistic of the drift (0 with detect_drift off).
  double drift_statistic = 0.0;
  /// The mount at `at_s`: eMc moved by the drift over (at_s - time_s).
  Eigen::Isometry3d HandEyeAt(double at_s) const;
  /// The drift's speeds, rotation (rad/s) and translation (m/s), and their one-sigma bounds
  /// (the largest of drift_covariance's blocks); zero when not drifting.
  double DriftRotationRate() const { return drift_rate.tail<3>().norm(); }
  double DriftTranslationRate() const { return drift_rate.head<3>().norm(); }
  double DriftRotationRateSigma() const;
  double DriftTranslationRateSigma() const;
  /// One-sigma bounds: the square roots of the largest eigenvalues of eMc_covariance's
  /// rotation (rad) and translation (m) blocks.
  double RotationSigma() const;
  double TranslationSigma() const;
};

/// What Judge made of a station.
enum class WindowEvent {
  kConsistent,  ///< it agrees with the refined model (or there is none to judge by yet)
  kSuspect,     ///< held back: it disagrees with the refined model
  kChanged,     ///< the suspects confirmed a change: the window restarted from them
};

/// Everything a StationWindow holds besides its options (for saving and restoring).
struct StationWindowState {
  std::vector<Keyframe> stations;  ///< oldest first
  std::vector<Keyframe> suspects;  ///< oldest first
  WindowRefinement refinement;
  std::int64_t changes = 0;  ///< changes detected
  RefinementPrior prior;     ///< the stations marginalized (empty: none)
  double prior_time_s = 0.0;  ///< the time the prior's forgetting was last applied at
  std::vector<Keyframe> deferred;  ///< waiting for a refinement to be absorbed at, oldest first
  bool drifting = false;           ///< the drift model is on
  int drift_votes = 0;             ///< refinements in a row that voted to switch the model
  /// The newest station's time at the last vote (each vote needs newer stations).
  double drift_vote_time_s = -std::numeric_limits<double>::infinity();
  std::int64_t drifts = 0;  ///< drifts detected
};

class StationWindow {
 public:
  /// `estimate_scale`: the camera translations are known up to one common scale (RR-3507 4.3).
  /// @throws InputError for options out of range (negative capacity, min_stations < 3,
  /// non-positive pose_length_m or change_chi2, change_confirmations < 1, a capacity below
  /// change_confirmations).
  explicit StationWindow(const StationWindowOptions& options = {}, bool estimate_scale = false);
  /// Continues from a saved state. @throws InputError as above, or when the state holds more
  /// stations than capacity or more suspects than change_confirmations.
  StationWindow(const StationWindowOptions& options, bool estimate_scale,
                const StationWindowState& state);

  /// Judges a station (each one measured, keyframe or not) against the current refinement, when
  /// there is one and the window holds min_stations_to_judge stations. Constant time.
  WindowEvent Judge(const Keyframe& station);

  /// A changed eMc found elsewhere (change_detector.h): keeps the stations from index
  /// `first_index` on, drops the suspects and the refinement, and counts the change.
  void RestartFrom(std::int64_t first_index);

  /// Adds a keyframe station (one the keyframe gate accepted, judged consistent); when the
  /// window is full, the least informative station goes, into the prior (Absorb).
  void Add(const Keyframe& keyframe);

  /// Marginalizes a station judged consistent that is not in the window into the prior, at the
  /// current refinement and its noise; without a valid refinement it joins the window
  /// (sample_interval_s) or waits (max_deferred), and
  /// Refine absorbs it once one exists, unless the refinement finds it inconsistent (beyond
  /// change_chi2). Nothing with marginalize off. A station older than the prior's last is
  /// absorbed with the weight its age gives.
  void Absorb(const Keyframe& station);
  /// Stations absorbed since the last Refine.
  int absorbed_since_refine() const { return absorbed_since_refine_; }
  const RefinementPrior& prior() const { return prior_; }

  /// Runs the refinement on the window from `initial_eMc` and `initial_scale` (the previous
  /// refinement's are used instead when it is valid). Needs min_stations stations; otherwise,
  /// or when it does not converge, the refinement becomes invalid. Cost: a few Gauss-Newton
  /// iterations over at most `capacity` stations.
  void Refine(const Eigen::Isometry3d& initial_eMc, double initial_scale = 1.0);

  /// A station of this index (Keyframe::index) is in the window.
  bool Contains(std::int64_t index) const;

  /// The squared Mahalanobis distance of `station`'s residual under the current refinement, at
  /// its time (0 when there is none).
  double Distance(const Keyframe& station) const;

  bool enabled() const { return options_.capacity > 0; }
  const StationWindowOptions& options() const { return options_; }
  const std::vector<Keyframe>& stations() const { return stations_; }
  const WindowRefinement& refinement() const { return refinement_; }
  std::int64_t changes() const { return changes_; }
  /// The drift model is on (header comment), and how many drifts were detected.
  bool drifting() const { return drifting_; }
  std::int64_t drifts() const { return drifts_; }
  StationWindowState state() const;

 private:
  StationWindowOptions options_;
  bool estimate_scale_ = false;
  std::vector<Keyframe> stations_;
  std::vector<Keyframe> suspects_;
  WindowRefinement refinement_;
  std::int64_t changes_ = 0;
  // A valid refinement of at least min_stations_to_absorb stations.
  bool CanAbsorb() const;
  // `station` comes sample_interval_s or more after the window's newest (or the window is empty).
  bool SampleDue(const Keyframe& station) const;
  void AbsorbNow(const Keyframe& station);
  // The deferred stations, judged against the new refinement.
  void AbsorbDeferred();
  // One refinement of the window's stations, with the drift model when drifting.
  void Fit(const Eigen::Isometry3d& initial_eMc, double initial_scale);
  // Counts the refinement's vote on the drift model; true when it switched the model.
  bool VoteOnDrift();
  // Forgets the drift model (a new mount).
  void EndDrift();

  RefinementPrior prior_;
  double prior_time_s_ = 0.0;
  int absorbed_since_refine_ = 0;
  std::vector<Keyframe> deferred_;
  bool drifting_ = false;
  int drift_votes_ = 0;
  double drift_vote_time_s_ = -std::numeric_limits<double>::infinity();
  std::int64_t drifts_ = 0;
};

}  // namespace eyeloop::calib
