// Simulated keypoints and matches of a sequence of images of a scene of points, for the
// autocalibration benchmark and tests: what a perfect feature detector would report, with
// Gaussian image noise and wrong matches added, without rendering images. Besides the general
// scenes, the adverse ones of the autocalibration benchmark: a feature-poor scene (a few small
// clusters of points), a repetitive one (a grid, whose matches slip by a period), and a broken
// chain (a pair of images without a match).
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
  /// A repetitive scene's look-alikes (RepetitiveScene::look_alikes; empty: none): each entry
  /// maps every scene point to the point it is mistaken for under one shift of the pattern, -1
  /// when none. For each pair one shift is drawn, and look_alike_match_fraction of the matches
  /// whose point has a look-alike seen in the second image go to that look-alike's keypoint:
  /// consistent wrong matches, which all agree with the pattern moved by one period (what a
  /// chessboard gives a descriptor matcher). Applied before wrong_match_fraction.
  std::vector<std::vector<int>> look_alikes;
  double look_alike_match_fraction = 0.0;  ///< in [0, 1]
  /// Broken chain: the pairs (i: images i and i + 1) that share no match at all (an occlusion,
  /// a blurred image, a view of something else); their match lists are empty.
  std::vector<int> broken_pairs;
  std::uint32_t seed = 1;
};

/// `count` points spread over several depth layers in front of the scene's origin (z of w
/// towards the cameras): a general, non-planar scene like sim/scene_camera.h's layered one,
/// x in +-0.5, y in +-0.4, z in -0.2..0.2 metres.
std::vector<Eigen::Vector3d> LayeredScenePoints(int count, std::uint32_t seed);

/// `count` points on the plane z = 0 of w, x in +-0.5, y in +-0.4 metres.
std::vector<Eigen::Vector3d> PlanarScenePoints(int count, std::uint32_t seed);

/// A feature-poor scene: `cluster_count` small textured spots on otherwise plain surfaces, each
/// `points_per_cluster` points uniform in a disc of radius cluster_radius_m on a plane z = const
/// of w; the centres uniform in x in +-0.45, y in +-0.35 metres, each at one of the layered
/// scene's five depths z in -0.2..0.2 metres.
/// @throws InputError when a count is below 1 or the radius is not positive.
std::vector<Eigen::Vector3d> ClusteredScenePoints(int cluster_count, int points_per_cluster,
                                                  double cluster_radius_m, std::uint32_t seed);

/// A repetitive scene: points on a regular grid, and which points look alike.
struct RepetitiveScene {
  std::vector<Eigen::Vector3d> points;  ///< scene frame w, metres
  /// look_alikes[d][j]: the point one period from point j along +x, -x, +y, -y of w for d = 0,
  /// 1, 2, 3; -1 past the grid's edge (FeatureSimulationOptions::look_alikes).
  std::vector<std::vector<int>> look_alikes;
};

/// `columns` x `rows` points period_m apart on the plane z = 0 of w, centred on its origin,
/// point j = row * columns + column at x = (column - (columns - 1) / 2) period_m, y likewise:
/// the corners of a chessboard's squares of one colour (period: two squares).
/// @throws InputError when columns or rows is below 2 or the period is not positive.
RepetitiveScene GridScenePoints(int columns, int rows, double period_m);

/// Every point in front of camera i and inside its image becomes a keypoint of image i (in a
/// shuffled order, with noise); consecutive images are matched through the points both see,
/// then the look-alike slips and wrong_match_fraction of random pairings replace some of those
/// matches; broken pairs get none.
/// @throws InputError when an option is out of range, a look-alike map is not one entry per
///         scene point (each -1 or a point's index), or a broken pair is not a pair's index.
vision::FeatureSequence SimulateFeatureSequence(const std::vector<Eigen::Isometry3d>& cMw,
                                                   const std::vector<Eigen::Vector3d>& w_points,
                                                   const FeatureSimulationOptions& options = {});

}  // namespace eyeloop::sim
