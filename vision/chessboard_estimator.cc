#include "vision/chessboard_estimator.h"

#include "core/input_error.h"
#include "vision/planar_target_pose.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace eyeloop::vision {
namespace {

std::string BoardName(const ChessboardOptions& options) {
  return std::to_string(options.cols) + "x" + std::to_string(options.rows);
}

// Bilinear grey level at (u, v), or NaN outside the image.
double SampleGray(const cv::Mat& gray, double u, double v) {
  const int u_floor = static_cast<int>(std::floor(u));
  const int v_floor = static_cast<int>(std::floor(v));
  if (u_floor < 0 || v_floor < 0 || u_floor + 1 >= gray.cols || v_floor + 1 >= gray.rows) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const double a = u - u_floor;
  const double b = v - v_floor;
  const auto at = [&](int row, int column) { return double(gray.at<std::uint8_t>(row, column)); };
  return (1 - b) * ((1 - a) * at(v_floor, u_floor) + a * at(v_floor, u_floor + 1)) +
         b * ((1 - a) * at(v_floor + 1, u_floor) + a * at(v_floor + 1, u_floor + 1));
}

// Mean grey level of the square centred at board coordinates (i, j) (in squares), sampled at
// 9 points over its middle half; NaN when any sample falls outside the image.
double SquareGray(const cv::Mat& gray, const cv::Matx33d& image_H_board, double i, double j) {
  double sum = 0.0;
  for (int a = -1; a <= 1; ++a) {
    for (int b = -1; b <= 1; ++b) {
      const cv::Vec3d p = image_H_board * cv::Vec3d(i + 0.25 * a, j + 0.25 * b, 1.0);
      sum += SampleGray(gray, p[0] / p[2], p[1] / p[2]);
    }
  }
  return sum / 9.0;
}

int SubPixelHalfWindow(const std::vector<cv::Point2f>& corners, int cols, int rows) {
  const auto corner = [&](int i, int j) { return corners[static_cast<size_t>(j * cols + i)]; };
  double spacing = std::numeric_limits<double>::infinity();
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      if (i + 1 < cols) spacing = std::min(spacing, cv::norm(corner(i + 1, j) - corner(i, j)));
      if (j + 1 < rows) spacing = std::min(spacing, cv::norm(corner(i, j + 1) - corner(i, j)));
    }
  }
  // The window must stay within the four squares around the corner: the other edges meeting at
  // the neighbouring corners would pull the estimate.
  return std::clamp(static_cast<int>(0.4 * spacing), 2, 11);
}

}  // namespace

std::vector<Eigen::Vector2d> CanonicalChessboardCornerOrder(
    const GrayImage& image, const ChessboardOptions& options,
    std::vector<Eigen::Vector2d> corners_px) {
  const int cols = options.cols;
  const int rows = options.rows;
  if (cols < 2 || rows < 2 || corners_px.size() != static_cast<size_t>(cols * rows)) {
    throw InputError("chessboard corner list of " + std::to_string(corners_px.size()) +
                     " points does not match a " + BoardName(options) + " board");
  }
  corners_px = RightHandedGridOrder(cols, rows, std::move(corners_px));
  std::vector<Eigen::Vector2d>& c = corners_px;
  if (!ChessboardOriginIsUnique(options)) return corners_px;
  std::vector<cv::Point2f> board;
  std::vector<cv::Point2f> image_points;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      board.emplace_back(float(i), float(j));
      const Eigen::Vector2d& p = c[static_cast<size_t>(j * cols + i)];
      image_points.emplace_back(float(p.x()), float(p.y()));
    }
  }
  const cv::Mat homography = cv::findHomography(board, image_points, 0);
  if (homography.empty()) return corners_px;
  const cv::Matx33d image_H_board(homography);
  const cv::Mat gray(image.height, image.width, CV_8UC1,
                     const_cast<std::uint8_t*>(image.pixels.data()));
  const double beyond_first = SquareGray(gray, image_H_board, -0.5, -0.5);
  const double beyond_last = SquareGray(gray, image_H_board, cols - 0.5, rows - 0.5);
  // Opposite colours on such a board; NaN (outside the image) compares false and keeps the order.
  if (beyond_first > beyond_last) std::reverse(c.begin(), c.end());
  return corners_px;
}

bool ChessboardOriginIsUnique(const ChessboardOptions& options) {
  return (options.cols % 2) != (options.rows % 2);
}

void CheckChessboardOptions(const ChessboardOptions& options) {
  if (options.cols < 2 || options.rows < 2) {
    throw InputError("chessboard needs at least 2x2 inner corners, got " + BoardName(options));
  }
  if (!std::isfinite(options.square_size_m) || !(options.square_size_m > 0.0)) {
    std::ostringstream message;
    message << "chessboard square size must be a positive length in metres, got "
            << options.square_size_m;
    throw InputError(message.str());
  }
}

TargetObservation EstimateChessboardPose(const GrayImage& image, const CameraIntrinsics& intrinsics,
                                         const ChessboardOptions& options) {
  ValidateGrayImage(image);
  ValidateIntrinsicsForImage(intrinsics, image.width, image.height, image.name);
  CheckChessboardOptions(options);

  const cv::Mat gray(image.height, image.width, CV_8UC1,
                     const_cast<std::uint8_t*>(image.pixels.data()));
  const cv::Size pattern(options.cols, options.rows);
  std::vector<cv::Point2f> corners;
  // OpenCV throws on images too small for its windows (a 1x1 image, a board larger than it).
  try {
    bool found = cv::findChessboardCorners(
        gray, pattern, corners,
        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
    // The sector-based detector finds boards the classic one misses (a defocused lens), but
    // its corners are less accurate than cornerSubPix's (docs/reference/targets.md): it
    // is the fallback, and its corners are refined as the classic ones are.
    if (!found) {
      found = cv::findChessboardCornersSB(gray, pattern, corners,
                                          cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    }
    if (!found || corners.size() != static_cast<size_t>(options.cols * options.rows)) {
      return NotDetected("no chessboard with " + BoardName(options) + " inner corners found");
    }
    const int half_window = SubPixelHalfWindow(corners, options.cols, options.rows);
    cv::cornerSubPix(gray, corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  } catch (const cv::Exception& error) {
    return NotDetected("OpenCV could not find the board: " + error.msg);
  }
  std::vector<Eigen::Vector2d> corners_px;
  for (const cv::Point2f& corner : corners) corners_px.emplace_back(corner.x, corner.y);
  corners_px = CanonicalChessboardCornerOrder(image, options, std::move(corners_px));

  std::vector<Eigen::Vector3d> model_points_o;
  for (int j = 0; j < options.rows; ++j) {
    for (int i = 0; i < options.cols; ++i) {
      model_points_o.emplace_back(i * options.square_size_m, j * options.square_size_m, 0.0);
    }
  }
  return EstimatePlanarTargetPose(intrinsics, std::move(model_points_o), std::move(corners_px),
                                  "board");
}

}  // namespace eyeloop::vision
