// Rigid transforms: the checks every reader applies to a pose, and the quaternion conversions.
//
// Frames: ViSP's names, aMb is the pose of frame b in frame a (it maps b-coordinates to
// a-coordinates). Units: metres for translations. Quaternions are stored (w, x, y, z), Eigen's
// constructor order (ViSP prints x y z w).
#pragma once

#include "core/input_error.h"

#include <Eigen/Geometry>

#include <string>

namespace eyeloop {

/// A quaternion read from a file is accepted when |norm - 1| <= this, then normalised; beyond
/// it the file is rejected (a norm that far from 1 means a wrong column or a wrong format).
inline constexpr double kQuaternionNormTolerance = 1e-3;

/// A rotation matrix is accepted when every element of |R^T R - I| is <= this and det R > 0.
inline constexpr double kRotationTolerance = 1e-6;

/// The largest translation element a pose may have, metres: 1000 km. No robot, camera or target
/// of a hand-eye calibration is that far from another; a larger number is a wrong column or a
/// wrong unit, and squaring it in a solver would overflow a double.
inline constexpr double kMaxTranslationM = 1e6;

/// "<what>: <value> m is beyond the bound |translation| <= 1e+06 m" unless |value| <=
/// kMaxTranslationM (NaN fails too). For readers that name the column or element themselves.
/// @throws InputError as above.
void CheckTranslationBound(double value, const std::string& what);

/// Checks that `pose` is a rigid transform: every element finite, every translation element
/// within kMaxTranslationM, the bottom row of its 4x4
/// matrix exactly [0 0 0 1], and its rotation R orthonormal (every element of |R^T R - I| <=
/// kRotationTolerance) with det R > 0 (a rotation, not a reflection).
/// @param pose   the pose to check, any frames aMb.
/// @param where  what the pose is and where it came from, prefixed to the message, e.g.
///               "poses.csv:14: fMe". May be empty.
/// @throws InputError "<where>: <problem>", e.g. "poses.csv:14: fMe: rotation is not
///         orthonormal: max |R^T R - I| = 0.5 > 1e-06".
void ValidatePose(const Eigen::Isometry3d& pose, const std::string& where);

/// The pose aMb with translation `atb` (metres) and rotation aRb given by the quaternion `wxyz`
/// = (w, x, y, z), which is normalised first.
/// @throws InputError if an element is not finite, a translation element is beyond
///         kMaxTranslationM, or |norm(wxyz) - 1| > kQuaternionNormTolerance
///         (message e.g. "quaternion (w, x, y, z) has norm 0 (expected 1 within 0.001)").
Eigen::Isometry3d PoseFromTranslationQuaternion(const Eigen::Vector3d& atb,
                                                const Eigen::Vector4d& wxyz);

/// The unit quaternion (w, x, y, z) of the rotation `aRb` in canonical sign: w >= 0, and when
/// w == 0 the first non-zero of x, y, z is positive, so that one rotation has one quaternion.
/// Precondition: aRb is a rotation matrix (see ValidatePose); the result is normalised.
Eigen::Vector4d QuaternionWxyz(const Eigen::Matrix3d& aRb);

}  // namespace eyeloop
