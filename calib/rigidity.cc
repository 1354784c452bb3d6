#include "calib/rigidity.h"

#include "core/rotation.h"
#include "core/text.h"
#include "core/units.h"

#include <algorithm>
#include <cmath>

namespace eyeloop::calib {
namespace {

double Median(std::vector<double> values) {
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  return values[middle];
}

// The median rotation angle of the motions: the larger of the camera's and the robot's per
// motion, so that a side that does not rotate does not hide the other's motion.
double MedianMotionAngle(const std::vector<Motion>& motions) {
  std::vector<double> angles;
  angles.reserve(motions.size());
  for (const Motion& motion : motions) {
    angles.push_back(
        std::max(RotationAngle(motion.A.linear()), RotationAngle(motion.B.linear())));
  }
  return Median(angles);
}

bool Violates(double median_violation, double median_motion, const RigidityOptions& options) {
  return median_violation > options.floor_rad &&
         median_violation > options.fraction_of_motion * median_motion;
}

std::string Degrees(double angle_rad) { return ShortNumber(angle_rad / kDegree) + " deg"; }

std::string Over(const std::vector<Motion>& motions, double median_motion) {
  return " over " + std::to_string(motions.size()) + " motion" + (motions.size() == 1 ? "" : "s") +
         " (median motion " + Degrees(median_motion) + ")";
}

}  // namespace

std::optional<std::string> RotationInvariantViolation(const std::vector<Motion>& motions,
                                                      const RigidityOptions& options) {
  if (motions.empty()) return std::nullopt;
  std::vector<double> differences;
  differences.reserve(motions.size());
  for (const Motion& motion : motions) {
    differences.push_back(
        std::abs(RotationAngle(motion.A.linear()) - RotationAngle(motion.B.linear())));
  }
  const double median = Median(differences);
  const double median_motion = MedianMotionAngle(motions);
  if (!Violates(median, median_motion, options)) return std::nullopt;
  return "the camera's rotation angles differ from the robot's by a median " + Degrees(median) +
         Over(motions, median_motion) +
         ": no rigid eMc relates them (RR-3507 3.2.2: angle(R_A) = angle(R_B)); are the robot and "
         "camera poses paired correctly, and did the target stay still?";
}

std::optional<std::string> RotationResidualViolation(const std::vector<Motion>& motions,
                                                     const Eigen::Matrix3d& cRe,
                                                     const RigidityOptions& options) {
  if (motions.empty()) return std::nullopt;
  std::vector<double> residuals;
  residuals.reserve(motions.size());
  for (const Motion& motion : motions) {
    residuals.push_back(
        RotationAngle((motion.A.linear() * cRe).transpose() * cRe * motion.B.linear()));
  }
  const double median = Median(residuals);
  const double median_motion = MedianMotionAngle(motions);
  if (!Violates(median, median_motion, options)) return std::nullopt;
  return "the best-fitting hand-eye rotation leaves a median AX = XB rotation residual of " +
         Degrees(median) + Over(motions, median_motion) +
         ": no rigid eMc explains the motions; are the robot and camera poses paired correctly, "
         "and did the target stay still?";
}

}  // namespace eyeloop::calib
