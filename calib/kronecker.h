// The linear hand-eye method of Andreff, Espiau and Horaud (INRIA RR-3507, chapters 3-4).
//
// Mapping onto this project's frames (see station.h): RR-3507 solves AX = XB with
//   A = c_i M c_j = cMo_i * inv(cMo_j)   (camera motion, "exprimé dans le repère caméra"),
//   B = e_i M e_j = inv(fMe_i) * fMe_j   (robot motion, in the end-effector frame),
//   X = cMe = inv(eMc), so RR-3507's R_X and t_X are written cRe and cte here.
// Its vec() is row-major (M11, M12, ..., M33), so that
//   vec(R_A cRe R_B^T) = (R_A (x) R_B) vec(cRe)   and the rotation system (3.13) is
//   (I9 - R_A (x) R_B) vec(cRe) = 0,
// while the translation system (3.14) is (I3 - R_A) cte = t_A - cRe t_B, or with an unknown
// scale (4.1) (I3 - R_A) cte = lambda t~_A - cRe t_B.
//
// Each motion adds its rows to constant-size sums (linear_system.h: the 9x9 normal matrix of
// (3.13), the 13x13 Gram of the translation rows, jointly linear in (vec cRe, cte, lambda)), so
// the cost is O(motions) and the solve is constant-size; SolveLinear is "accumulate the motions
// into a LinearSystem, then SolveLinearSystem", which is also what the online updater
// (online_handeye.h) runs on its own sums. Since R_A (x) R_B is orthogonal,
// (I - K)^T (I - K) = 2I - K - K^T.
//
// Beyond RR-3507's two steps, two degenerate classes of Table 3.1 are solved exactly as RR-3507's
// rank study describes them: pure translations give cRe alone (by orthogonal Procrustes on cRe t_B
// = t_A, which needs only two independent translations instead of RR-3507's three for the 9-unknown
// linear system), and a single rotation axis gives cRe from the joint system (3.12) restricted to
// the 3-dimensional kernel of (3.13), then cte = t_perp + alpha n.
#pragma once

#include "calib/handeye_estimate.h"
#include "calib/rigidity.h"
#include "calib/station.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace eyeloop::calib {

/// How camera translations relate to metric ones (RR-3507 chapter 4).
enum class ScaleModel {
  kMetric,     ///< camera translations in metres (pose from a known target)
  kCommon,     ///< one unknown factor for all motions (eq. 4.3)
  kPerMotion,  ///< one unknown factor per motion (eq. 4.4)
};

/// "metric", "common", "per_motion".
std::string ToString(ScaleModel scale);

struct LinearOptions {
  ScaleModel scale = ScaleModel::kMetric;
  /// A direction of a system counts as determined when its eigenvalue exceeds this many times
  /// the eigenvalue that the data's own noise would produce (a 3-sigma test is 9).
  double determinacy_factor = 9.0;
  /// When the motions contradict a rigid eMc (rigidity.h), the verdict is kInconsistent.
  RigidityOptions rigidity;
};

/// RR-3507's linear method on motions. Never throws on degenerate data: the verdict and the
/// message of the estimate say what could be determined, and motions that no rigid eMc explains
/// (rigidity.h) are kInconsistent. The residuals are computed from the motions (RMS angle of
/// (AX)^-1 XB, RMS translation), per-motion scales (kPerMotion) too.
/// @throws InputError when a motion is not a finite rigid transform (ValidateMotions).
HandEyeEstimate SolveLinear(const std::vector<Motion>& motions, const LinearOptions& options = {});

/// Convenience: motions from stations (PairSelection::kConsecutiveAndLong, or kConsecutive for
/// ScaleModel::kPerMotion), then SolveLinear. Fills `inliers` with every station index.
/// @throws InputError when a station is not a finite rigid transform (ValidateStations).
HandEyeEstimate SolveLinear(const std::vector<Station>& stations,
                            const LinearOptions& options = {});

/// Sets the estimate's rotation_residual_rms (rad), translation_residual_rms (m) and
/// motion_count from the AX = XB residuals of `eMc` over the motions of `stations`
/// (PairSelection::kConsecutiveAndLong), the camera translations multiplied by `scale` first:
/// how well any method's answer fits the data, measured the same way for all.
void FillMotionResiduals(const std::vector<Station>& stations, const Eigen::Isometry3d& eMc,
                         double scale, HandEyeEstimate* estimate);

/// Proposition 2: the rotation from a kernel vector v of (3.13),
/// R = sgn(det V) / |det V|^(1/3) V with V = vec^-1(v) (row-major), then the nearest rotation
/// (SVD) to absorb noise.
Eigen::Matrix3d RotationFromKernelVector(const Eigen::Matrix<double, 9, 1>& v);

/// The nearest rotation matrix (Frobenius norm) to M.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M);

/// angle(R_A) - angle(R_B) for each motion (rad): zero for a rigid motion (RR-3507 3.2.2).
std::vector<double> RotationInvariantResiduals(const std::vector<Motion>& motions);

/// Rotation noise seen in the motions, from the rigidity invariant angle(R_A) = angle(R_B):
/// a median-based standard deviation of the angle differences (rad), robust to wrong motions.
/// Zero for exact data.
double RotationNoiseFromInvariants(const std::vector<Motion>& motions);

/// The same from the angle differences angle(R_A) - angle(R_B) themselves (rad), in any order:
/// sqrt(lower median of the squares / 0.455). Zero when empty.
double RotationNoiseFromInvariantResiduals(std::vector<double> differences);

}  // namespace eyeloop::calib
