#include "sim/station_simulator.h"

#include "core/rotation.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace eyeloop::sim {
namespace {

using eyeloop::RotationExp;

Eigen::Isometry3d Pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = R;
  pose.translation() = t;
  return pose;
}

}  // namespace

Eigen::Isometry3d CameraInTarget(double tilt_x, double tilt_y, double roll, double distance) {
  const Eigen::Matrix3d oRc = RotationExp(Eigen::Vector3d(tilt_x, tilt_y, 0.0)) *
                              RotationExp(Eigen::Vector3d(M_PI, 0.0, 0.0)) *
                              RotationExp(Eigen::Vector3d(0.0, 0.0, roll));
  const Eigen::Vector3d optical_axis = oRc.col(2);
  return Pose(oRc, -distance * optical_axis);
}

Eigen::Isometry3d DefaultHandEye(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Matrix3d R =
      RotationExp(Eigen::Vector3d(0.05 * unit(rng), 0.05 * unit(rng), M_PI / 2 + 0.1 * unit(rng)));
  const Eigen::Vector3d t(0.05 + 0.02 * unit(rng), -0.01 + 0.02 * unit(rng),
                          0.06 + 0.03 * unit(rng));
  return Pose(R, t);
}

SimulatedStations SimulateStations(const StationSimulationOptions& options) {
  const Eigen::Isometry3d fMo =
      Pose(RotationExp(Eigen::Vector3d(0.0, 0.0, 0.3)), Eigen::Vector3d(0.6, 0.1, 0.0));
  return SimulateStations(options, DefaultHandEye(options.seed), fMo);
}

SimulatedStations SimulateStations(const StationSimulationOptions& options,
                                   const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& fMo) {
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto gaussian = [&] { return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)); };

  SimulatedStations result;
  result.eMc = eMc;
  result.fMo = fMo;
  const double sigma_t = options.camera_translation_noise_m;
  const Eigen::Vector3d translation_sigma(sigma_t, sigma_t, options.depth_noise_factor * sigma_t);
  result.camera_noise_covariance.setZero();
  result.camera_noise_covariance.diagonal() << translation_sigma.cwiseAbs2(),
      Eigen::Vector3d::Constant(std::pow(options.camera_rotation_noise_rad, 2));

  const int outlier_count =
      static_cast<int>(std::round(options.outlier_fraction * options.station_count));
  std::vector<int> order(options.station_count);
  for (int i = 0; i < options.station_count; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  result.outliers.assign(order.begin(), order.begin() + outlier_count);
  std::sort(result.outliers.begin(), result.outliers.end());

  for (int i = 0; i < options.station_count; ++i) {
    const Eigen::Isometry3d oMc =
        CameraInTarget(options.view_angle_rad * unit(rng), options.view_angle_rad * unit(rng),
                       options.roll_angle_rad * unit(rng),
                       options.viewing_distance_m + options.distance_spread_m * unit(rng));
    const Eigen::Isometry3d fMe_true = fMo * oMc * eMc.inverse();
    const Eigen::Isometry3d cMo_true = oMc.inverse();

    calib::Station station;
    station.fMe = fMe_true * Pose(RotationExp(options.robot_rotation_noise_rad * gaussian()),
                                  options.robot_translation_noise_m * gaussian());
    station.cMo.linear() =
        RotationExp(options.camera_rotation_noise_rad * gaussian()) * cMo_true.linear();
    station.cMo.translation() = cMo_true.translation() + translation_sigma.cwiseProduct(gaussian());
    if (std::binary_search(result.outliers.begin(), result.outliers.end(), i)) {
      // A wrong detection: half of them a planar target's pose flip (the target tilted the
      // other way about an axis in its plane), half a gross error.
      if (i % 2 == 0) {
        const Eigen::Vector3d in_plane(normal(rng), normal(rng), 0.0);
        station.cMo = station.cMo *
                      Pose(RotationExp((0.4 + 0.3 * std::abs(unit(rng))) * in_plane.normalized()),
                           Eigen::Vector3d::Zero());
      } else {
        station.cMo = station.cMo * Pose(RotationExp(0.5 * gaussian()), 0.05 * gaussian());
      }
    }
    station.cMo.translation() /= options.scale;
    result.stations.push_back(station);
  }
  return result;
}

}  // namespace eyeloop::sim
