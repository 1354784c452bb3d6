#include "sim/station_simulator.h"

#include "core/random_draws.h"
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
  const Eigen::Vector3d rotation =
      Eigen::Vector3d(0.0, 0.0, M_PI / 2) +
      Eigen::Vector3d(0.05, 0.05, 0.1).cwiseProduct(DrawVector3(unit, rng));
  const Eigen::Vector3d t = Eigen::Vector3d(0.05, -0.01, 0.06) +
                            Eigen::Vector3d(0.02, 0.02, 0.03).cwiseProduct(DrawVector3(unit, rng));
  const Eigen::Matrix3d R = RotationExp(rotation);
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
  const auto gaussian = [&] { return DrawVector3(normal, rng); };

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
    const Eigen::Vector2d tilt = options.view_angle_rad * DrawVector2(unit, rng);
    const double roll = options.roll_angle_rad * unit(rng);
    const double distance = options.viewing_distance_m + options.distance_spread_m * unit(rng);
    const Eigen::Isometry3d oMc = CameraInTarget(tilt.x(), tilt.y(), roll, distance);
    const Eigen::Isometry3d fMe_true = fMo * oMc * eMc.inverse();
    const Eigen::Isometry3d cMo_true = oMc.inverse();

    calib::Station station;
    const Eigen::Vector3d robot_rotation = options.robot_rotation_noise_rad * gaussian();
    station.fMe = fMe_true *
                  Pose(RotationExp(robot_rotation), options.robot_translation_noise_m * gaussian());
    station.cMo.linear() =
        RotationExp(options.camera_rotation_noise_rad * gaussian()) * cMo_true.linear();
    station.cMo.translation() = cMo_true.translation() + translation_sigma.cwiseProduct(gaussian());
    if (std::binary_search(result.outliers.begin(), result.outliers.end(), i)) {
      // A wrong detection: half of them a planar target's pose flip (the target tilted the
      // other way about an axis in its plane), half a gross error.
      if (i % 2 == 0) {
        Eigen::Vector3d in_plane = Eigen::Vector3d::Zero();
        in_plane.head<2>() = DrawVector2(normal, rng);
        station.cMo = station.cMo *
                      Pose(RotationExp((0.4 + 0.3 * std::abs(unit(rng))) * in_plane.normalized()),
                           Eigen::Vector3d::Zero());
      } else {
        const Eigen::Vector3d error_rotation = 0.5 * gaussian();
        station.cMo = station.cMo * Pose(RotationExp(error_rotation), 0.05 * gaussian());
      }
    }
    station.cMo.translation() /= options.scale;
    result.stations.push_back(station);
  }
  return result;
}

}  // namespace eyeloop::sim
