// Synthetic ArUco boards for the vision and app tests: the plane textures of a ChArUco board as
// OpenCV 4.6 (or 4.5) lays it out and of an ArUco grid board (sim/printed_target.h), for
// RenderPlane (vision/synthetic_camera.h), and the ChArUco board the tests use.
#pragma once

#include "sim/printed_target.h"
#include "vision/aruco_grid_estimator.h"
#include "vision/charuco_estimator.h"
#include "vision/synthetic_camera.h"

namespace eyeloop::test {

// The ChArUco board the tests and bench_loop_latency use: 7x5 squares of 3 cm, 2.2 cm markers of
// 5X5_100, 24 inner corners (the target file {"target": "charuco", "board": [7, 5],
// "square": 0.03, "marker": 0.022, "dictionary": "5X5_100"}).
inline vision::CharucoOptions SevenByFiveCharuco() {
  vision::CharucoOptions options;
  options.squares_x = 7;
  options.squares_y = 5;
  options.square_m = 0.03;
  options.marker_m = 0.022;
  options.dictionary = "5X5_100";
  return options;
}

// OpenCV 4.6's layout, or 4.5's (the bottom-left square dark; the same as 4.6's when squares_y
// is odd), markers numbered row by row from the top left in both.
enum class CharucoLayout { kOpenCv46, kLegacy };

// The board's plane texture in frame o (sim::PrintedCharuco), in `layout` whatever
// options.legacy_layout says.
inline PlaneTexture CharucoTexture(vision::CharucoOptions options,
                                   CharucoLayout layout = CharucoLayout::kOpenCv46) {
  options.legacy_layout = layout == CharucoLayout::kLegacy;
  return TextureOf(sim::PrintedCharuco(options));
}

// An ArUco grid board in frame o (sim::PrintedArucoGrid).
inline PlaneTexture ArucoGridTexture(const vision::ArucoGridOptions& options) {
  return TextureOf(sim::PrintedArucoGrid(options));
}

}  // namespace eyeloop::test
