// Simulated calibration stations: a robot arm with an eye-in-hand camera looking at a fixed
// target from several viewpoints, with camera-pose noise, robot noise and wrong detections.
// The demo, the benchmarks and the tests make their own data with it.
//
// Frames (ViSP's aMb): f robot base, e end-effector, c camera, o target. Truth:
//   fMe_i * eMc * cMo_i = fMo.
// Noise, all zero-mean Gaussian:
//   cMo: R_meas = exp([n_R]x) R_true, t_meas = t_true + n_t, (n_t, n_R) in the camera frame with
//        standard deviations (sigma_t, sigma_t, depth_factor * sigma_t) and sigma_R per axis;
//   fMe: fMe_meas = fMe_true * exp of (translation, rotation) noise in the end-effector frame.
// Units: metres, radians.
#pragma once

#include "calib/station.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace eyeloop::sim {

struct StationSimulationOptions {
  int station_count = 20;
  double viewing_distance_m = 0.5;  ///< camera to target, on average
  double view_angle_rad = 0.5;      ///< spread of the viewing directions about the target normal
  double roll_angle_rad = 0.6;      ///< spread of the rotation about the optical axis
  double distance_spread_m = 0.08;
  double camera_translation_noise_m = 5e-4;  ///< x, y; z gets depth_noise_factor times more
  double depth_noise_factor = 3.0;
  double camera_rotation_noise_rad = 1e-3;
  double robot_translation_noise_m = 0.0;
  double robot_rotation_noise_rad = 0.0;
  double outlier_fraction = 0.0;  ///< stations whose target pose is replaced by a wrong one
  /// Camera translations are reported divided by this (a reconstruction up to scale: the
  /// calibration should find scale = metric / reported = this value).
  double scale = 1.0;
  std::uint32_t seed = 1;
};

struct SimulatedStations {
  std::vector<calib::Station> stations;  ///< measured (noisy) stations
  Eigen::Isometry3d eMc;                 ///< truth
  Eigen::Isometry3d fMo;                 ///< truth
  std::vector<int> outliers;             ///< indices of the stations made wrong
  /// Covariance of the camera-pose noise (translation, rotation), camera frame.
  Eigen::Matrix<double, 6, 6> camera_noise_covariance;
};

/// A realistic set of stations for a default hand-eye transform (camera 5-10 cm off the
/// flange, rotated about 90 degrees).
SimulatedStations SimulateStations(const StationSimulationOptions& options);

/// The same, for a given truth.
SimulatedStations SimulateStations(const StationSimulationOptions& options,
                                   const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& fMo);

/// oMc: a camera `distance` metres from the origin of frame o (a target, or a scene), looking at
/// it along o's -z (camera z towards o), from a direction tilted by tilt_x and tilt_y (rad,
/// about o's x and y) and rolled by `roll` about its optical axis. tilt_x = tilt_y = roll = 0
/// gives oRc = diag(1, -1, -1).
Eigen::Isometry3d CameraInTarget(double tilt_x, double tilt_y, double roll, double distance);

/// A plausible true eMc: camera 5-10 cm off the flange, rotated about 90 degrees about z and
/// a little about x and y, drawn from `seed`.
Eigen::Isometry3d DefaultHandEye(std::uint32_t seed);

}  // namespace eyeloop::sim
