// Synthetic ChArUco boards for the vision and app tests: the plane texture of a board as
// OpenCV 4.6 (or 4.5) lays it out, for RenderPlane (vision/synthetic_camera.h). The dictionary is
// the one the options name.
#pragma once

#include "vision/aruco_dictionary.h"
#include "vision/charuco_estimator.h"
#include "vision/synthetic_camera.h"

#include <opencv2/aruco/dictionary.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <vector>

namespace eyeloop::test {

// OpenCV 4.6's layout, or 4.5's (the bottom-left square dark; the same as 4.6's when squares_y
// is odd), markers numbered row by row from the top left in both.
enum class CharucoLayout { kOpenCv46, kLegacy };

// The board's plane texture in frame o (vision/charuco_estimator.h): square (i, j), i along x
// and j along y from the top-left one, dark when i + j is even (4.6) or i + squares_y - 1 - j is
// (4.5); the light squares numbered row by row from the top left, light square k holding marker
// k centred in it, drawn cell by cell from the dictionary (one cell of black border); a light
// margin of one square, `kBackground` beyond. Drawn analytically rather than sampled from
// CharucoBoard::draw's raster, which places edges only to its pixel.
inline PlaneTexture CharucoTexture(const vision::CharucoOptions& options,
                                   CharucoLayout layout = CharucoLayout::kOpenCv46) {
  const cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(vision::FindArucoDictionary(options.dictionary).opencv_id);
  const int cells = dictionary->markerSize + 2;
  std::vector<cv::Mat> markers;
  for (int k = 0; k < vision::CharucoMarkerCount(options); ++k) {
    markers.emplace_back();
    dictionary->drawMarker(k, cells, markers.back(), 1);
  }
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
    if (mx < 0 || my < 0 || mx >= options.marker_m || my >= options.marker_m) {
      return kLight;
    }
    const int column = static_cast<int>(mx / options.marker_m * cells);
    const int row = static_cast<int>(my / options.marker_m * cells);
    return markers[static_cast<size_t>(marker)].at<std::uint8_t>(row, column) < 128 ? kDark
                                                                                    : kLight;
  };
}

}  // namespace eyeloop::test
