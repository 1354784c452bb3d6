// What every rigid hand-eye transform demands of the motions, checked before a verdict is given,
// so that data no rigid eMc explains are called inconsistent, never determined.
//
// AX = XB with X rigid makes R_A = X R_B X^-1 similar to R_B: whatever X,
//   angle(R_A) = angle(R_B)                                  (RR-3507 3.2.2, the invariant),
// and a solved rotation cRe must make R_A cRe = cRe R_B for every motion, up to the noise:
//   angle((R_A cRe)^T cRe R_B) ~ 0                           (the rotation residual).
// Noise makes both non-zero. A violation is what noise cannot explain: over the motions, the
// median (robust to the wrong motions that outlier rejection handles, up to half of them) is
// above an absolute floor AND above a fraction of the median rotation angle of the motions
// (noisy small motions determine little, but they do not contradict a rigid mount).
//
// Typical causes: robot and camera poses paired wrongly (shifted by one, from different runs),
// a robot that reports a pose it is not at, a target that moved, a camera knocked mid-run.
//
// Units: radians. Frames and motions: station.h.
#pragma once

#include "calib/station.h"
#include "core/units.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace eyeloop::calib {

struct RigidityOptions {
  /// A median violation below this is noise whatever the motions (rad): 1 deg is several times
  /// the rotation noise of a pose from a calibration target.
  double floor_rad = 1.0 * kDegree;
  /// ... and below this fraction of the median rotation angle of the motions.
  double fraction_of_motion = 0.25;
};

/// Why the motions break the rotation invariant angle(R_A) = angle(R_B), or nothing when they
/// keep it within the noise (see the header comment), e.g. "the camera's rotation angles differ
/// from the robot's by a median 43.6 deg over 12 motions (median motion 44 deg): no rigid eMc
/// relates them (RR-3507 3.2.2)". Nothing for no motion.
std::optional<std::string> RotationInvariantViolation(const std::vector<Motion>& motions,
                                                      const RigidityOptions& options = {});

/// Why the rotation cRe (RR-3507's R_X, see kronecker.h) leaves the motions' rotations
/// unexplained: the median residual angle((R_A cRe)^T cRe R_B) beyond the noise (header
/// comment); nothing when it fits.
std::optional<std::string> RotationResidualViolation(const std::vector<Motion>& motions,
                                                     const Eigen::Matrix3d& cRe,
                                                     const RigidityOptions& options = {});

}  // namespace eyeloop::calib
