// Synthetic ArUco boards for the vision and app tests: the plane textures of a ChArUco board as
// OpenCV 4.6 (or 4.5) lays it out and of an ArUco grid board, for RenderPlane
// (vision/synthetic_camera.h). The dictionary is the one the options name. Drawn analytically,
// marker cell by marker cell, rather than sampled from OpenCV's draw() rasters, which place edges
// only to their pixel.
#pragma once

#include "vision/aruco_dictionary.h"
#include "vision/aruco_grid_estimator.h"
#include "vision/charuco_estimator.h"
#include "vision/synthetic_camera.h"

#include <opencv2/aruco/dictionary.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <string>
#include <vector>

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

// Markers first..first + count - 1 of `dictionary`, one pixel per cell, with one cell of black
// border.
inline std::vector<cv::Mat> DrawMarkers(const std::string& dictionary, int first, int count) {
  const cv::Ptr<cv::aruco::Dictionary> markers =
      cv::aruco::getPredefinedDictionary(vision::FindArucoDictionary(dictionary).opencv_id);
  std::vector<cv::Mat> drawn;
  for (int k = first; k < first + count; ++k) {
    drawn.emplace_back();
    markers->drawMarker(k, markers->markerSize + 2, drawn.back(), 1);
  }
  return drawn;
}

// Grey level of `marker` (DrawMarkers) at (mx, my) from its top-left corner, for a marker of edge
// `size`.
inline double MarkerGray(const cv::Mat& marker, double mx, double my, double size) {
  const int column = static_cast<int>(mx / size * marker.cols);
  const int row = static_cast<int>(my / size * marker.rows);
  return marker.at<std::uint8_t>(row, column) < 128 ? kDark : kLight;
}

// OpenCV 4.6's layout, or 4.5's (the bottom-left square dark; the same as 4.6's when squares_y
// is odd), markers numbered row by row from the top left in both.
enum class CharucoLayout { kOpenCv46, kLegacy };

// The board's plane texture in frame o (vision/charuco_estimator.h): square (i, j), i along x
// and j along y from the top-left one, dark when i + j is even (4.6) or i + squares_y - 1 - j is
// (4.5); the light squares numbered row by row from the top left, light square k holding marker
// k centred in it; a light margin of one square, `kBackground` beyond.
inline PlaneTexture CharucoTexture(const vision::CharucoOptions& options,
                                   CharucoLayout layout = CharucoLayout::kOpenCv46) {
  const std::vector<cv::Mat> markers =
      DrawMarkers(options.dictionary, 0, vision::CharucoMarkerCount(options));
  return [=](double x, double y) {
    const double s = options.square_m;
    if (x < -s || y < -s || x > (options.squares_x + 1) * s || y > (options.squares_y + 1) * s) {
      return kBackground;
    }
    const int i = static_cast<int>(std::floor(x / s));
    const int j = static_cast<int>(std::floor(y / s));
    if (i < 0 || j < 0 || i >= options.squares_x || j >= options.squares_y) return kLight;
    const int from_bottom = options.squares_y - 1 - j;
    if (((layout == CharucoLayout::kOpenCv46 ? j : from_bottom) + i) % 2 == 0) return kDark;
    const int marker = (j * options.squares_x + i) / 2;
    const double half = options.marker_m / 2.0;
    const double mx = x - (i + 0.5) * s + half;  // from the marker's top-left corner
    const double my = y - (j + 0.5) * s + half;
    if (mx < 0 || my < 0 || mx >= options.marker_m || my >= options.marker_m) return kLight;
    return MarkerGray(markers[static_cast<size_t>(marker)], mx, my, options.marker_m);
  };
}

// An ArUco grid board in frame o (vision/aruco_grid_estimator.h): marker (i, j) with its top-left
// corner at (i, j) * (marker + separation), light between the markers and in a margin of one
// marker around them, `kBackground` beyond.
inline PlaneTexture ArucoGridTexture(const vision::ArucoGridOptions& options) {
  const std::vector<cv::Mat> markers =
      DrawMarkers(options.dictionary, options.first_marker, options.markers_x * options.markers_y);
  return [=](double x, double y) {
    const double pitch = options.marker_m + options.separation_m;
    const double m = options.marker_m;
    if (x < -m || y < -m || x > options.markers_x * pitch + m ||
        y > options.markers_y * pitch + m) {
      return kBackground;
    }
    const int i = static_cast<int>(std::floor(x / pitch));
    const int j = static_cast<int>(std::floor(y / pitch));
    if (i < 0 || j < 0 || i >= options.markers_x || j >= options.markers_y) return kLight;
    const double mx = x - i * pitch;
    const double my = y - j * pitch;
    if (mx >= m || my >= m) return kLight;  // the separation
    return MarkerGray(markers[static_cast<size_t>(j * options.markers_x + i)], mx, my, m);
  };
}

}  // namespace eyeloop::test
