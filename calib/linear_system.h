// The linear hand-eye method of Andreff, Espiau and Horaud (RR-3507, eqs. 3.12-3.14, 4.1-4.4)
// as a constant-size sufficient statistic: every motion adds to a few fixed-size sums, and the
// solve reads only those sums. The batch method (SolveLinear in kronecker.h) accumulates all its
// motions into one LinearSystem and solves it; the online updater (online_handeye.h) adds one
// motion at a time, with forgetting, and solves whenever asked. Both therefore give the same
// answer on the same motions, by construction.
//
// Frames and notation as in kronecker.h: AX = XB with A = cMo_i * inv(cMo_j) (camera motion),
// B = inv(fMe_i) * fMe_j (robot motion, end-effector frame), X = cMe = inv(eMc); vec() is
// row-major, so vec(R_A cRe R_B^T) = (R_A (x) R_B) vec(cRe).
//
// The sums, for motions k (each weighted 1 without forgetting):
//  - the rotation system (3.13): M = sum (I9 - R_A (x) R_B)^T (I9 - R_A (x) R_B), 9x9;
//  - the translation system (3.14) with the scale of (4.3): the rows
//      (I3 (x) t_B^T) vec(cRe) + (I3 - R_A) cte - lambda t_A = 0
//    are linear jointly in x = (vec cRe, cte, lambda) (13 unknowns; lambda = 1 for metric camera
//    translations), since (I3 (x) t_B^T) vec(cRe) = cRe t_B. With Z_k = [I3 (x) t_B^T | I3 - R_A |
//    -t_A] (3x13), G = sum Z_k^T Z_k (13x13) holds the translation solve for a known cRe, the
//    scale-observability test of 4.2, the pure-translation Procrustes (sum t_A t_B^T is a block of
//    G) and the single-axis system (its rows are Z_k T for a fixed 13x6 T);
//  - the per-motion scales of (4.4), eliminated motion by motion with the projector
//    P_k = I3 - u u^T, u = t_A / |t_A|: G_P = sum Z'_k^T P_k Z'_k with Z'_k the first 12 columns;
//  - the rotation vectors' moments sum w_A w_A^T, sum w_B w_B^T, sum w_A w_B^T (3x3), whose
//    principal directions are the common axes of a single-axis motion set;
//  - for each of M, G, G_P a noise count C (same size): how many motions' worth of noise the
//    matrix holds along each direction v, v^T C v for a unit v. Every motion adds I; without
//    forgetting C = m I, and RR-3507's test "an eigenvalue of M above what the noise of m
//    motions gives" is lambda_v > factor * (2 sigma^2) * v^T C v. Forgetting transforms C exactly
//    as it transforms the matrix it counts for, so the floor stays right when directional
//    forgetting keeps some directions (and their noise) far longer than others.
// Memory: 2 x (9x9 + 13x13 + 12x12) + 3 x 3x3 doubles, whatever the number of motions.
#pragma once

#include "calib/handeye_estimate.h"
#include "calib/kronecker.h"
#include "calib/station.h"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <vector>

namespace eyeloop::calib {

/// The sufficient statistic of RR-3507's linear method (see the file comment for each sum).
/// Coordinates of the 13 joint unknowns: vec(cRe) row-major (0-8), cte (9-11, metres, camera
/// frame), lambda (12, dimensionless: metric camera translation = lambda * given one).
/// A plain value: copy it, save it, restore it; change it through the functions below.
struct LinearSystem {
  /// sum (I9 - R_A (x) R_B)^T (I9 - R_A (x) R_B), the normal matrix of (3.13).
  Eigen::Matrix<double, 9, 9> rotation_normal = Eigen::Matrix<double, 9, 9>::Zero();
  /// sum Z^T Z, Z = [I3 (x) t_B^T | I3 - R_A | -t_A]: the joint translation system.
  Eigen::Matrix<double, 13, 13> translation_gram = Eigen::Matrix<double, 13, 13>::Zero();
  /// sum Z'^T P Z', Z' = [I3 (x) t_B^T | I3 - R_A], P = I3 - u u^T, u = t_A / |t_A| (I3 when
  /// t_A = 0): the translation system with one scale per motion eliminated (4.4).
  Eigen::Matrix<double, 12, 12> projected_translation_gram = Eigen::Matrix<double, 12, 12>::Zero();
  /// sum w_A w_A^T, sum w_B w_B^T, sum w_A w_B^T of the rotation vectors (axis * angle, rad).
  Eigen::Matrix3d camera_axis_moment = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d robot_axis_moment = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d cross_axis_moment = Eigen::Matrix3d::Zero();
  /// Noise counts of rotation_normal, translation_gram, projected_translation_gram (see the file
  /// comment): m I without forgetting.
  Eigen::Matrix<double, 9, 9> rotation_noise_count = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 13, 13> translation_noise_count = Eigen::Matrix<double, 13, 13>::Zero();
  Eigen::Matrix<double, 12, 12> projected_translation_noise_count =
      Eigen::Matrix<double, 12, 12>::Zero();
  /// The sum of the motions' weights: the number of motions without forgetting, the
  /// exponentially forgotten count (1 + beta + beta^2 + ...) with it.
  double motion_weight = 0.0;
  /// Motions added, forgotten or not.
  std::int64_t motion_count = 0;
};

/// Adds one motion with weight 1 (and I to each noise count). Constant time, no allocation.
void AddMotion(const Motion& motion, LinearSystem* system);

/// The same as AddMotion for each motion in turn, with the noise counts added once at the end
/// (n I, exactly what n additions of I give): the batch solve's sums.
void AddMotions(const std::vector<Motion>& motions, LinearSystem* system);

/// Exponential forgetting: every sum, noise count and motion_weight times `factor` in (0, 1].
void ForgetExponentially(double factor, LinearSystem* system);

/// Directional forgetting (Kulhavy 1987): before `motion` is added, each normal matrix N forgets
/// the share (1 - factor) of its information only along the directions that the motion's
/// regressor rows Phi (columns) re-excite:
///   N <- N - (1 - factor) N Phi (Phi^T N Phi)^+ Phi^T N,
/// which leaves untouched what the motion cannot replace (for example the second rotation axis
/// while the robot turns about one). Phi is (I9 - R_A (x) R_B)^T for M, Z^T for G, (P Z')^T for
/// G_P. It is applied as the congruence N <- L N L^T, L = I - (1 - sqrt(factor)) N Phi
/// (Phi^T N Phi)^+ Phi^T (the same update, positive semi-definite by construction), and the same
/// L transforms the matrix's noise count. The axis moments and motion_weight are scaled by
/// `factor`. Constant time, no allocation.
void ForgetDirectionally(const Motion& motion, double factor, LinearSystem* system);

/// Where the solve took the hand-eye rotation from.
enum class RotationSource {
  kNone,          ///< not determined
  kKernel,        ///< the one-dimensional kernel of (3.13) (Proposition 2)
  kSingleAxis,    ///< one rotation axis: (3.13)'s 3-dimensional kernel plus the translation rows
  kTranslations,  ///< no rotation: orthogonal Procrustes on cRe t_B = lambda t_A
};

/// The solve of a LinearSystem: the estimate and how it was reached.
struct LinearSolution {
  /// The estimate, as SolveLinear reports it, except that its residuals are algebraic (they are
  /// what the sums can give): rotation_residual_rms = 2 asin(sqrt(r^T M r / (8 m))), the rotation
  /// angle whose ||I - exp([angle])||_F^2 = 8 sin^2(angle / 2) equals the mean residual of (3.13)
  /// (the RMS angle to first order), and translation_residual_rms = sqrt(x^T G x / m) (m), with
  /// r = vec(cRe), x = (r, cte, lambda) (x^T G_P x for kPerMotion) and m the noise count along r
  /// (resp. x), which is the number of motions without forgetting. Per-motion scales (`scales`)
  /// are not filled: they need the motions.
  HandEyeEstimate estimate;
  RotationSource rotation_source = RotationSource::kNone;
  /// X = cMe as solved: cRe, and cte before it is cleared for kRotationOnly (zero when not
  /// solved); lambda the scale used for the residuals (1 when not estimated).
  Eigen::Matrix3d cRe = Eigen::Matrix3d::Identity();
  Eigen::Vector3d cte = Eigen::Vector3d::Zero();
  double lambda = 1.0;
  /// Eigenvalues (ascending) of M and of the translation normal matrix, and the thresholds each
  /// was judged against: determinacy_factor * (2 sigma^2 + 1e-12) * v^T C v for its unit
  /// eigenvector v and the matrix's noise count C (m * determinacy_factor * (2 sigma^2 + 1e-12)
  /// without forgetting). The translation ones are zero when the rotation was not determined.
  Eigen::Matrix<double, 9, 1> rotation_eigenvalues = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 9, 1> rotation_floors = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Vector3d translation_eigenvalues = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_floors = Eigen::Vector3d::Zero();
  int rotation_nullity = 0;        ///< eigenvalues of M at or below the floor (at least 1)
  int translation_directions = 0;  ///< directions of cte above the floor (0 to 3)
};

/// Solves the sums as RR-3507's linear method does (the verdict full / translation_up_to_line /
/// rotation_only / unobservable, pure translations, a single axis, the scale models of chapter 4).
/// `rotation_noise_rad` is the noise of the rigidity invariant angle(R_A) = angle(R_B) (see
/// RotationNoiseFromInvariants). Never throws on degenerate sums.
LinearSolution SolveLinearSystem(const LinearSystem& system, double rotation_noise_rad,
                                 const LinearOptions& options);

/// First-order uncertainty of a solution, from the sums.
///
/// What it is: the covariance of the linearised least-squares estimator that SolveLinearSystem
/// is, with every row of (3.13) and of (3.14) taken as independent noise of one variance per
/// system, each estimated from that system's own residual (r^T M r over 3m - 3 degrees of
/// freedom, since a motion's residual of (3.13) lies in the 3-dimensional tangent space at cRe;
/// x^T G x over 3m minus the translation unknowns; m the noise count along r, resp. x). The
/// rotation from the kernel of (3.13) gets Sigma_theta = s_R^2 (J^T M J)^-1, J = d
/// vec(exp([theta]x) cRe) / d theta; the translation (and common scale) solved given it adds the
/// propagated rotation error; the single-axis and pure-translation cases, solved jointly, invert
/// the joint information. Consecutive motions share a station, so the rows are not truly
/// independent: read it as an order of magnitude (the tests find it within a factor of about 2 of
/// the actual errors), enough to decide whether an estimate is determined well enough to be used.
struct LinearUncertainty {
  /// Covariance of (translation, rotation) of eMc in the end-effector frame, with the
  /// convention of HandEyeEstimate::covariance (t = t_est + dt, R = exp([dtheta]x) R_est);
  /// m^2, m rad, rad^2. The translation block covers the determined directions only: zero along
  /// the free axis (kTranslationUpToLine) and zero altogether for kRotationOnly.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// One-sigma bounds: the square roots of the largest eigenvalue of the rotation block (rad)
  /// and of the translation block (m); infinity when not determined.
  double rotation_sigma_rad = std::numeric_limits<double>::infinity();
  double translation_sigma_m = std::numeric_limits<double>::infinity();
  /// Standard deviation of the common scale (kCommon with an observable scale), else infinity.
  double scale_sigma = std::numeric_limits<double>::infinity();
  /// The row noise estimated from the residuals of (3.13) (dimensionless) and (3.14) (m).
  double rotation_row_sigma = 0.0;
  double translation_row_sigma = 0.0;
};

/// The one-sigma bound of a 3x3 covariance block along its worst direction: the square root of
/// its largest eigenvalue (0 for a block that is not positive).
double LargestSigma(const Eigen::Matrix3d& covariance);

/// The uncertainty of `solution` (computed from `system` with `options`).
LinearUncertainty UncertaintyOfLinearSolution(const LinearSystem& system,
                                              const LinearSolution& solution,
                                              const LinearOptions& options);

}  // namespace eyeloop::calib
