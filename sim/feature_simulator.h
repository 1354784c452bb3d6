// Simulated keypoints and matches of a sequence of images of a scene of points, for the
// autocalibration benchmark and tests: what a perfect feature detector would report, with
// Gaussian image noise and wrong matches added, without rendering images.
//
// Frames: w the scene's frame, c_i the camera at image i; cMw[i] maps w- to c_i-coordinates.
// Units: metres; noise in pixels, converted to normalized coordinates with focal_px.
#pragma once

#include "vision/feature_sequence.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace eyeloop::sim {

struct FeatureSimulationOptions {
  double focal_px = 600.0;  ///< > 0
  int width = 640;          ///< image size, pixels: only points inside are seen
  int height = 480;
  double u0 = 320.0;
  double v0 = 240.0;
  double noise_px = 0.5;              ///< Gaussian, per coordinate; >= 0
  double wrong_match_fraction = 0.1;  ///< of each pair's matches, replaced by random pairings
  std::uint32_t seed = 1;
};

/// `count` points spread over several depth layers in front of the scene's origin (z of w
/// towards the cameras): a general, non-planar scene like sim/scene_camera.h's layered one,
/// x in +-0.5, y in +-0.4, z in -0.2..0.2 metres.
std::vector<Eigen::Vector3d> LayeredScenePoints(int count, std::uint32_t seed);

/// `count` points on the plane z = 0 of w, x in +-0.5, y in +-0.4 metres.
std::vector<Eigen::Vector3d> PlanarScenePoints(int count, std::uint32_t seed);

/// Every point in front of camera i and inside its image becomes a keypoint of image i (in a
/// shuffled order, with noise); consecutive images are matched through the points both see,
/// then wrong_match_fraction of those matches are replaced by random pairings.
vision::FeatureSequence SimulateFeatureSequence(const std::vector<Eigen::Isometry3d>& cMw,
                                                   const std::vector<Eigen::Vector3d>& w_points,
                                                   const FeatureSimulationOptions& options = {});

}  // namespace eyeloop::sim
