#include "sim/scene_stations.h"

#include "core/input_error.h"
#include "core/rotation.h"
#include "sim/station_simulator.h"

#include <cmath>
#include <random>

namespace eyeloop::sim {
namespace {

using eyeloop::RotationExp;

void Validate(const SceneStationOptions& options) {
  if (options.station_count < 3) throw InputError("scene stations: station_count must be >= 3");
  if (!(options.viewing_distance_m > 0.0)) {
    throw InputError("scene stations: viewing_distance_m must be > 0");
  }
  if (!(options.view_angle_rad >= 0.0 && options.view_angle_rad < 1.2)) {
    throw InputError("scene stations: view_angle_rad must be in [0, 1.2)");
  }
  if (!(options.roll_angle_rad >= 0.0 && options.roll_angle_rad <= M_PI)) {
    throw InputError("scene stations: roll_angle_rad must be in [0, pi]");
  }
  if (!(options.off_axis_rad >= 0.0 && options.off_axis_rad <= 0.5)) {
    throw InputError("scene stations: off_axis_rad must be in [0, 0.5]");
  }
  if (!(options.motion_scale > 0.0 && options.motion_scale <= 1.0)) {
    throw InputError("scene stations: motion_scale must be in (0, 1]");
  }
}

}  // namespace

Eigen::Isometry3d DefaultSceneInBase() {
  Eigen::Isometry3d fMw = Eigen::Isometry3d::Identity();
  fMw.linear() = RotationExp(Eigen::Vector3d(0.0, 0.0, 0.3));
  fMw.translation() = Eigen::Vector3d(0.7, 0.1, 0.0);
  return fMw;
}

SceneStations SimulateSceneStations(const SceneStationOptions& options) {
  return SimulateSceneStations(options, DefaultHandEye(options.seed), DefaultSceneInBase());
}

double DistanceBetweenCameras(const SceneStations& stations, int first, int second) {
  const Eigen::Vector3d first_centre = stations.cMw.at(first).inverse().translation();
  const Eigen::Vector3d second_centre = stations.cMw.at(second).inverse().translation();
  return (second_centre - first_centre).norm();
}

SceneStations SimulateSceneStations(const SceneStationOptions& options,
                                    const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& fMw) {
  Validate(options);
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  SceneStations result;
  result.eMc = eMc;
  result.fMw = fMw;
  const int n = options.station_count;
  // Directions round a cone, 1.3 turns over the sequence, the cone's opening breathing
  // between half and all of view_angle_rad; the roll swings back and forth: consecutive
  // stations differ by a rotation about an axis that turns as the sequence goes. With
  // dominant_axis the direction swings on the arc about x of w instead, and the cone's draws
  // are left unused, so that the default sequence stays what it was.
  const Eigen::Isometry3d wMc_first = CameraInTarget(0.0, 0.0, 0.0, options.viewing_distance_m);
  const Eigen::Isometry3d fMe_first = fMw * wMc_first * eMc.inverse();
  for (int i = 0; i < n; ++i) {
    const double phase = 2.0 * M_PI * 1.3 * i / n + 0.2 * unit(rng);
    const double opening = options.view_angle_rad * (0.75 + 0.25 * std::cos(3.0 * phase));
    double tilt_x = opening * std::cos(phase);
    double tilt_y = opening * std::sin(phase);
    double roll = options.roll_angle_rad * std::sin(2.0 * M_PI * 0.9 * i / n) + 0.05 * unit(rng);
    if (options.dominant_axis) {
      tilt_x = options.view_angle_rad * std::sin(phase);
      tilt_y = options.off_axis_rad * unit(rng);
      roll = options.off_axis_rad * unit(rng);
    }
    tilt_x *= options.motion_scale;
    tilt_y *= options.motion_scale;
    roll *= options.motion_scale;
    Eigen::Isometry3d fMe;
    if (options.pure_rotations) {
      // Same flange centre; the orientation turned as the camera would be by the tilts.
      const Eigen::Matrix3d turn = RotationExp(Eigen::Vector3d(tilt_x, tilt_y, 0.0));
      const Eigen::Matrix3d fRe = fMw.linear() * turn * fMw.linear().transpose() *
                                  fMe_first.linear() *
                                  RotationExp(eMc.linear() * Eigen::Vector3d(0, 0, roll));
      fMe = fMe_first;
      fMe.linear() = fRe;
    } else {
      const double distance =
          options.viewing_distance_m * (1.0 + 0.1 * options.motion_scale * unit(rng));
      const Eigen::Isometry3d wMc = CameraInTarget(tilt_x, tilt_y, roll, distance);
      fMe = fMw * wMc * eMc.inverse();
    }
    result.fMe.push_back(fMe);
    result.cMw.push_back((fMe * eMc).inverse() * fMw);
  }
  return result;
}

}  // namespace eyeloop::sim
