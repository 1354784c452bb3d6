// The velocity twist transformation aVb: the same rigid motion's twist expressed in another frame
// rigidly attached to the moving body. This is the step where the hand-eye estimate enters the
// servo: the control law computes the camera twist in frame c, the robot takes the end-effector
// twist in frame e, and e_twist = eVc * c_twist with eVc = TwistTransform(eMc).
//
// Twists are (v, w): linear velocity (m/s) then angular velocity (rad/s), as in ViSP.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace eyeloop::servo {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// The twist transformation aVb of pose aMb (frame b expressed in frame a, metres), ViSP's
/// vpVelocityTwistMatrix(aMb):
///
///     aVb = [ aRb   [atb]x aRb ]
///           [ 0     aRb        ]
///
/// Frames a and b are both attached to one rigid body (e.g. the flange e and the camera c). If
/// the body moves with twist b_twist = (v, w) expressed in frame b, v being the velocity of b's
/// origin and w the angular velocity, both in b's coordinates, then aVb * b_twist is the twist of
/// the same motion expressed in frame a: the velocity of a's origin and the angular velocity, in
/// a's coordinates. Composition follows the frames: TwistTransform(aMb * bMc) ==
/// TwistTransform(aMb) * TwistTransform(bMc), and TwistTransform(aMb.inverse()) is the inverse.
///
/// The servo's use: e_twist = TwistTransform(eMc) * c_twist, with eMc the hand-eye estimate X.
/// An error in eMc rotates and offsets the commanded motion; it does not change its fixed point.
Matrix6d TwistTransform(const Eigen::Isometry3d& aMb);

/// What to add to the end-effector twist TwistTransform(eMc) * c_twist so that the camera still
/// moves by c_twist while its mount drifts (calib's drift model, refinement.h: eMc(tau) =
/// (t + tau v, exp([tau w]x) R), `drift_rate` = (v m/s, w rad/s), both in the end-effector frame):
///
///     ( -v - t x w , -w )
///
/// the camera's own motion on the flange, taken off. Without it a servo lags a drifting camera by
/// drift / lambda and may never meet its convergence threshold.
Vector6d MountDriftCompensation(const Eigen::Isometry3d& eMc, const Vector6d& drift_rate);

}  // namespace eyeloop::servo
