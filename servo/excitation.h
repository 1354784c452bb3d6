// RR-3507's trajectory 2 (RR-3507, 3.6.2): two large initial motions about distinct axes before
// the servo's small, exponentially decaying ones. Rotations about two axes determine all of eMc
// (Table 3.1), so an online updater starting from nothing has a full estimate after them, and
// the servo's later small motions only refine it.
//
// Each motion turns the camera about the tag's centre, so the tag stays where it is in the image
// and in view: the first about the camera's x axis, the second about its optical axis (z, the
// wrist's last joint on most arms), both from the view where the excitation starts. The servo
// does not know the arm's joint limits: an excitation goal not reached in max_time_s is given
// up (the motion made so far still counts) and the servo goes on.
#pragma once

#include "servo/mission.h"

#include <Eigen/Geometry>

#include <vector>

namespace eyeloop::servo {

struct ExcitationOptions {
  /// The turn of each motion, rad; 0: no excitation. The sign is the sense of the first turn
  /// about the camera's x axis: the default's lifts the simulated Viper 850's camera, away from
  /// its shoulder's limit at the home pose.
  double angle_rad = -15.0 * M_PI / 180.0;
  /// An excitation goal not reached within this many seconds (image time) is given up.
  double max_time_s = 8.0;
  /// An excitation goal counts as reached when the measured tag-pose error (TagPoseError) is
  /// within these: the motion has been made; its fine convergence teaches the updater nothing.
  double reached_translation_m = 2e-3;
  double reached_rotation_rad = 0.5 * M_PI / 180.0;
};

/// The two goals, named "excitation 1" and "excitation 2", from the view cMo (tag in the camera
/// frame, m): the camera turned by `angle_rad` about its x axis, then by |angle_rad| about its
/// optical axis z (from the starting view), each about the tag's centre.
std::vector<Goal> ExcitationGoals(const Eigen::Isometry3d& cMo, double angle_rad);

}  // namespace eyeloop::servo
