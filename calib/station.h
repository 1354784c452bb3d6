// Stations and motions: the inputs of hand-eye calibration.
//
// Frames (ViSP's aMb: the pose of frame b expressed in frame a):
//   f  robot base (fixed)          e  end-effector (flange, the robot's control frame)
//   c  camera                      o  calibration target (object)
//
// Eye-in-hand: the camera rides on the end-effector, the target is fixed in the base frame,
//   fMe_i * eMc * cMo_i = fMo   for every station i (eMc and fMo constant).
// Eye-to-hand: the camera is fixed, the target rides on the end-effector,
//   eMf_i * fMc * cMo_i = eMo   with eMf_i = inv(fMe_i) (fMc and eMo constant),
// which is the eye-in-hand equation with fMe_i replaced by its inverse; ToEyeInHandForm does it.
//
// Units: metres, radians.
#pragma once

#include <Eigen/Geometry>

#include <vector>

namespace eyeloop::calib {

/// One robot station: the end-effector pose reported by the robot and the target pose measured
/// by the camera at the same instant.
struct Station {
  Eigen::Isometry3d fMe = Eigen::Isometry3d::Identity();  ///< end-effector in robot base
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();  ///< target in camera
};

/// The relative motion between stations `from` and `to`, in RR-3507's notation AX = XB
/// (Andreff, Espiau, Horaud, RR-3507, eq. 3.1):
///   A = c_from M c_to = cMo_from * inv(cMo_to)   camera motion, in the camera frame,
///   B = e_from M e_to = inv(fMe_from) * fMe_to   robot motion, in the end-effector frame,
///   X = cMe = inv(eMc).
/// Check: A * cMe = c_from M c_to * c_to M e_to = c_from M e_to = cMe * e_from M e_to = X * B.
struct Motion {
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d B = Eigen::Isometry3d::Identity();
  int from = 0;  ///< index of the first station (0-based, input order)
  int to = 0;    ///< index of the second station
};

/// Checks every station's fMe and cMo with ValidatePose (core/pose.h): finite, rigid, within
/// kMaxTranslationM. The solvers call it on entry: NaN or garbage is bad input, not data.
/// @throws InputError "station 3 (0-based): cMo: <problem>".
void ValidateStations(const std::vector<Station>& stations);

/// Checks every motion's A and B the same way.
/// @throws InputError "motion 3 (0-based): A: <problem>".
void ValidateMotions(const std::vector<Motion>& motions);

/// The motion between two stations (see Motion for the formulas).
Motion MotionBetween(const std::vector<Station>& stations, int from, int to);

/// Which station pairs become motions.
enum class PairSelection {
  /// Consecutive pairs (i, i+1) plus long pairs (i, i+h), h = max(2, N/2): fewer than 2N
  /// motions, so the cost stays O(N), yet every station takes part in one short motion (as a
  /// trajectory gives them) and one long one (large rotations condition the translation system).
  kConsecutiveAndLong,
  /// Only (i, i+1): what a sequence reconstructed motion by motion provides; required when each
  /// motion has its own unknown scale (RR-3507 eq. 4.4).
  kConsecutive,
};

/// The motions of `stations` for the chosen pair set, in a fixed order.
std::vector<Motion> MotionsFromStations(const std::vector<Station>& stations,
                                        PairSelection selection);

/// Eye-to-hand stations rewritten in eye-in-hand form: fMe_i -> inv(fMe_i). Solving the result
/// as eye-in-hand yields fMc in place of eMc and eMo in place of fMo.
std::vector<Station> ToEyeInHandForm(const std::vector<Station>& eye_to_hand_stations);

}  // namespace eyeloop::calib
