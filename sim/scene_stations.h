// A sequence of robot stations around an unknown scene, for hand-eye autocalibration from
// images (autocalib/): an eye-in-hand camera that keeps the scene in view while the arm moves
// from one station to the next by a rotation of some 10-20 degrees about a changing axis, so
// that consecutive images overlap (their features match) and the rotations span several axes
// (Andreff et al., RR-3507, 3.2: two independent rotation axes determine eMc).
//
// Frames (ViSP's aMb): f robot base, e end-effector, c camera, w the scene's frame
// (sim/scene_camera.h: cameras in front of the scene look along its -z). Truth:
//   fMe_i * eMc * cMw_i = fMw   for every station i.
// Units: metres, radians.
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace eyeloop::sim {

struct SceneStationOptions {
  int station_count = 12;           ///< >= 3
  double viewing_distance_m = 0.6;  ///< camera centre to the scene's origin; > 0
  /// Largest tilt of the viewing direction from the scene's normal (+z of w); the stations
  /// go round a cone of directions up to this.
  double view_angle_rad = 0.35;
  double roll_angle_rad = 0.5;  ///< largest rotation about the optical axis
  /// The end-effector only rotates about the flange's centre (t_B = 0, RR-3507 4.2: the scale is
  /// then unobservable): tilts of up to view_angle_rad from the first station's orientation,
  /// then a roll of up to roll_angle_rad about the optical axis.
  bool pure_rotations = false;
  /// One dominant rotation axis (an adverse sequence: RR-3507 3.2 needs two independent
  /// rotation axes; about a single axis, eMc's rotation about it and its translation along it
  /// are not determined): the viewing direction swings back and forth about x of w only, by up
  /// to view_angle_rad, and the tilt about y of w and the roll are drawn uniformly within
  /// +-off_axis_rad (0: every motion is exactly about x of w). With pure_rotations too, the
  /// flange turns the same way about its centre.
  bool dominant_axis = false;
  double off_axis_rad = 0.02;  ///< >= 0; used with dominant_axis only
  /// Small motions (an adverse sequence): every tilt and roll from the first station's view,
  /// and the spread of the viewing distances (+-10 %), are scaled by this; in (0, 1]. 0.1
  /// makes consecutive stations 1-2 deg and some 1-2 cm apart instead of 10-20 deg and 10-20 cm.
  double motion_scale = 1.0;
  std::uint32_t seed = 1;
};

struct SceneStations {
  std::vector<Eigen::Isometry3d> fMe;  ///< end-effector in the robot base, per station
  std::vector<Eigen::Isometry3d> cMw;  ///< scene in the camera, per station (truth)
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();  ///< truth
  Eigen::Isometry3d fMw = Eigen::Isometry3d::Identity();  ///< truth
};

/// The scene 0.7 m in front of the robot base, turned 0.3 rad about its z: fMw.
Eigen::Isometry3d DefaultSceneInBase();

/// The stations for DefaultHandEye(options.seed) and DefaultSceneInBase().
/// @throws InputError naming the option when one is out of range.
SceneStations SimulateSceneStations(const SceneStationOptions& options);

/// The true distance (metres) between the camera centres of stations `first` and `second`: the
/// metric length of a reconstruction's unit when those are its first two cameras
/// (autocalib/sequence_reconstruction.h), i.e. the true lambda.
double DistanceBetweenCameras(const SceneStations& stations, int first, int second);

/// The stations for the given truth.
/// @throws InputError naming the option when one is out of range.
SceneStations SimulateSceneStations(const SceneStationOptions& options,
                                    const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& fMw);

}  // namespace eyeloop::sim
