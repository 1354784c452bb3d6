#include "vision/circle_grid_estimator.h"

#include "core/input_error.h"
#include "vision/planar_target_pose.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <sstream>
#include <utility>

namespace eyeloop::vision {
namespace {

std::string GridName(const CircleGridOptions& options) {
  return std::to_string(options.cols) + "x" + std::to_string(options.rows);
}

using Numbering = std::vector<Eigen::Vector2d>;

// The grid relabelled by turning it a quarter turn in its plane: new (i, j) is old
// (n - 1 - j, i). Square grids only.
Numbering QuarterTurn(const Numbering& grid, int n) {
  Numbering turned(grid.size());
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      turned[static_cast<size_t>(j * n + i)] = grid[static_cast<size_t>(i * n + (n - 1 - j))];
    }
  }
  return turned;
}

// The direction of the grid's x axis in the image: from the first circle of row 0 to its last.
Eigen::Vector2d AlongX(const Numbering& grid, int cols) {
  return (grid[static_cast<size_t>(cols - 1)] - grid[0]).normalized();
}

}  // namespace

std::vector<Eigen::Vector2d> CanonicalCircleGridOrder(const CircleGridOptions& options,
                                                      std::vector<Eigen::Vector2d> centres_px) {
  const int cols = options.cols;
  const int rows = options.rows;
  if (cols < 2 || rows < 2 || centres_px.size() != static_cast<size_t>(cols * rows)) {
    throw InputError("circle grid centre list of " + std::to_string(centres_px.size()) +
                     " points does not match a " + GridName(options) + " grid");
  }
  const Numbering grid = RightHandedGridOrder(cols, rows, std::move(centres_px));
  // The numberings the grid's symmetry allows, all right-handed: turned by 180 degrees (the
  // list reversed), and by 90 degrees when square. Keep the one whose x points most rightwards.
  std::vector<Numbering> candidates = {grid};
  if (cols == rows) {
    for (int turn = 1; turn < 4; ++turn) candidates.push_back(QuarterTurn(candidates.back(), cols));
  } else {
    candidates.emplace_back(grid.rbegin(), grid.rend());
  }
  size_t best = 0;
  for (size_t k = 1; k < candidates.size(); ++k) {
    if (AlongX(candidates[k], cols).x() > AlongX(candidates[best], cols).x()) best = k;
  }
  return candidates[best];
}

void CheckCircleGridOptions(const CircleGridOptions& options) {
  if (options.cols < 2 || options.rows < 2 || options.cols * options.rows < 4) {
    throw InputError("circle grid needs at least 2x2 circles, got " + GridName(options));
  }
  if (!std::isfinite(options.spacing_m) || !(options.spacing_m > 0.0)) {
    std::ostringstream message;
    message << "circle grid spacing must be a positive length in metres, got " << options.spacing_m;
    throw InputError(message.str());
  }
}

TargetObservation EstimateCircleGridPose(const GrayImage& image, const CameraIntrinsics& intrinsics,
                                         const CircleGridOptions& options) {
  ValidateGrayImage(image);
  ValidateIntrinsicsForImage(intrinsics, image.width, image.height, image.name);
  CheckCircleGridOptions(options);

  const cv::Mat gray(image.height, image.width, CV_8UC1,
                     const_cast<std::uint8_t*>(image.pixels.data()));
  const size_t count = static_cast<size_t>(options.cols) * static_cast<size_t>(options.rows);
  std::vector<cv::Point2f> centres;
  // OpenCV looks for a grid with `cols` circles along the image's rows: a grid turned by about
  // 90 degrees is found as rows x cols, row by row of that, i.e. column by column of ours.
  bool transposed = false;
  // OpenCV throws on images it cannot process (too small for its blob detector's windows).
  try {
    bool found = cv::findCirclesGrid(gray, cv::Size(options.cols, options.rows), centres,
                                     cv::CALIB_CB_SYMMETRIC_GRID);
    if (!found && options.cols != options.rows) {
      transposed = found = cv::findCirclesGrid(gray, cv::Size(options.rows, options.cols), centres,
                                               cv::CALIB_CB_SYMMETRIC_GRID);
    }
    if (!found || centres.size() != count) {
      return NotDetected("no grid of " + GridName(options) + " circles found");
    }
  } catch (const cv::Exception& error) {
    return NotDetected("OpenCV could not find the circle grid: " + error.msg);
  }
  std::vector<Eigen::Vector2d> centres_px(count);
  for (int j = 0; j < options.rows; ++j) {
    for (int i = 0; i < options.cols; ++i) {
      const cv::Point2f& centre =
          centres[static_cast<size_t>(transposed ? i * options.rows + j : j * options.cols + i)];
      centres_px[static_cast<size_t>(j * options.cols + i)] = {centre.x, centre.y};
    }
  }
  centres_px = CanonicalCircleGridOrder(options, std::move(centres_px));

  std::vector<Eigen::Vector3d> model_points_o;
  for (int j = 0; j < options.rows; ++j) {
    for (int i = 0; i < options.cols; ++i) {
      model_points_o.emplace_back(i * options.spacing_m, j * options.spacing_m, 0.0);
    }
  }
  return EstimatePlanarTargetPose(intrinsics, std::move(model_points_o), std::move(centres_px),
                                  "circle grid");
}

}  // namespace eyeloop::vision
