// `eyeloop demo --autocalibrate`: hand-eye calibration without a target, all simulated. An
// arm carries the camera round an unknown textured scene (sim/scene_camera.h), an image is
// rendered at each station, and eyeloop autocalibrate's pipeline finds eMc and the scale from
// the images and the robot poses alone; the result is compared with the simulator's truth.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

namespace eyeloop::app {

struct AutocalibrationDemoOptions {
  int stations = 12;
  std::uint32_t seed = 1;
  bool planar_scene = false;    ///< one textured plane: the homography path
  bool pure_rotations = false;  ///< the flange only rotates: lambda unobservable (RR-3507 4.2)
  /// Where the images, robot_poses.csv, autocalibration.json and scene.ply go.
  std::string output = "eyeloop-demo";
  std::string json_copy;  ///< also write the JSON result here, when not empty
};

/// Runs the demo, printing progress and the result on `out`.
/// @return the exit code (as eyeloop autocalibrate's: 3 when the data determine nothing).
int RunAutocalibrationDemo(const AutocalibrationDemoOptions& options, std::ostream& out);

}  // namespace eyeloop::app
