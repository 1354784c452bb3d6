#include "servo/excitation.h"

#include <cmath>

namespace eyeloop::servo {
namespace {

// The tag seen from the camera turned by `R` (camera frame) about the point `p` (camera frame):
// the new camera frame c' has c_M_c' = (R, p - R p), so p keeps its coordinates in it.
Eigen::Isometry3d TurnedAbout(const Eigen::Isometry3d& cMo, const Eigen::Matrix3d& R,
                              const Eigen::Vector3d& p) {
  Eigen::Isometry3d cMc_turned = Eigen::Isometry3d::Identity();
  cMc_turned.linear() = R;
  cMc_turned.translation() = p - R * p;
  return cMc_turned.inverse() * cMo;
}

}  // namespace

std::vector<Goal> ExcitationGoals(const Eigen::Isometry3d& cMo, double angle_rad) {
  const Eigen::Vector3d centre = cMo.translation();
  return {Goal{"excitation 1",
               TurnedAbout(cMo, Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitX()).matrix(),
                           centre)},
          Goal{"excitation 2",
               TurnedAbout(
                   cMo, Eigen::AngleAxisd(std::abs(angle_rad), Eigen::Vector3d::UnitZ()).matrix(),
                   centre)}};
}

}  // namespace eyeloop::servo
