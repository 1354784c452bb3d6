// Finding the stations whose target pose is wrong (a planar target's pose flip, a bad
// detection): with a hand-eye estimate, every station implies a target pose in the robot base,
// fMo_i = fMe_i * eMc * cMo_i, and a wrong station implies a far one.
#pragma once

#include "calib/station.h"

#include <Eigen/Geometry>

#include <vector>

namespace eyeloop::calib {

/// How far each station's implied target pose lies from their robust centre (component-wise
/// median): rotation angle (rad) and distance (m).
struct StationDeviations {
  std::vector<double> angles;
  std::vector<double> distances;
  double median_angle = 0.0;
  double median_distance = 0.0;
};

/// Deviations for eye-in-hand stations and an estimate eMc; `scale` multiplies the camera
/// translations (1 for metric poses).
StationDeviations DeviationsOfStations(const std::vector<Station>& stations,
                                       const Eigen::Isometry3d& eMc, double scale = 1.0);

/// Stations whose angle or distance exceeds `factor` times the median one (a median-based
/// threshold, valid with up to half the stations wrong). For chi-distributed deviations of 3
/// degrees of freedom, factor 3.5 is about 5.4 sigma. Returned sorted.
std::vector<int> OutlyingStations(const StationDeviations& deviations, double factor = 3.5);

}  // namespace eyeloop::calib
