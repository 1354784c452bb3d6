// The answer of every hand-eye method in eyeloop: what was determined, and how well.
#pragma once

#include "calib/observability.h"

#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace eyeloop::calib {

/// A hand-eye estimate. Frames: eMc is the camera pose in the end-effector frame; fMo the target
/// pose in the robot base (eye-in-hand). Eye-to-hand results carry fMc in `eMc` and eMo in `fMo`
/// (see station.h); the caller names them. Units: metres, radians.
///
/// What is valid depends on `observability`:
///  - kFull: eMc and fMo.
///  - kTranslationUpToLine: eMc's rotation; eMc's translation is t_perp (perpendicular to
///    free_translation_axis), the true one is t_perp + alpha * free_translation_axis.
///  - kRotationOnly: eMc's rotation only; its translation is zero and means nothing.
///  - kUnobservable: nothing; `message` says why.
///  - kInconsistent: nothing; the data contradict a rigid eMc, and `message` says how.
struct HandEyeEstimate {
  Observability observability = Observability::kUnobservable;
  std::string message;  ///< why, in words, when something is not determined
  std::string method;   ///< e.g. "linear", "eyeloop", "opencv-park"

  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d fMo = Eigen::Isometry3d::Identity();  ///< when the method estimates it
  bool has_fMo = false;

  /// Unit free direction of the translation, in the end-effector frame (kTranslationUpToLine).
  std::optional<Eigen::Vector3d> free_translation_axis;

  /// Scale: metric camera translation = scale * input camera translation (RR-3507 eq. 4.1).
  /// `scale` for one common factor, `scales` for one per motion; absent when not asked for or
  /// not observable (then scale_observable is false and `message` says so).
  std::optional<double> scale;
  std::vector<double> scales;
  bool scale_observable = true;

  /// The robot only rotated (t_B = 0 for every motion): the solution is RR-3507's decoupled
  /// one, (3.10)-(3.11).
  bool decoupled = false;

  /// 6x6 covariance of (translation, rotation) of eMc, both in the end-effector frame:
  /// t = t_est + dt, R = exp([dtheta]x) * R_est; m^2, m*rad, rad^2. Absent when not computed.
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;

  /// Stations used and rejected (0-based, input order). Empty when the method does not say.
  std::vector<int> inliers;
  std::vector<int> outliers;
  /// Why each outlier was left out, in words, parallel to `outliers` (eyeloop's pipeline; empty
  /// for the other methods).
  std::vector<std::string> outlier_reasons;

  /// Residuals of AX = XB over the motions: RMS rotation angle (rad) and translation (m).
  double rotation_residual_rms = 0.0;
  double translation_residual_rms = 0.0;
  int motion_count = 0;

  /// From the maximum-likelihood refinement: RMS over stations of the target-pose residuals
  /// (rotation in rad, translation in m), and the camera-pose noise covariance estimated from
  /// them, camera frame, (translation, rotation).
  std::optional<double> station_rotation_rms;
  std::optional<double> station_translation_rms;
  std::optional<Eigen::Matrix<double, 6, 6>> noise_covariance;
  /// The robot's rotation noise the refinement found (rad per axis, end-effector frame; 0 when
  /// its noise model has none: refinement.h).
  std::optional<double> robot_rotation_noise;
  /// Its translation noise (m per axis, the base frame's translation of fMe; 0 likewise).
  std::optional<double> robot_translation_noise;

  bool IsRotationUsable() const {
    return observability != Observability::kUnobservable &&
           observability != Observability::kInconsistent;
  }
  bool IsTranslationUsable() const { return observability == Observability::kFull; }
};

}  // namespace eyeloop::calib
