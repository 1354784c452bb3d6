#include "vision/charuco_estimator.h"

#include "core/input_error.h"
#include "vision/aruco_dictionary.h"
#include "vision/opencv_camera.h"
#include "vision/planar_target_pose.h"

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

namespace eyeloop::vision {
namespace {

std::string BoardName(const CharucoOptions& options) {
  return std::to_string(options.squares_x) + "x" + std::to_string(options.squares_y) +
         " ChArUco board";
}

const ArucoDictionary& CheckedDictionary(const CharucoOptions& options) {
  if (options.squares_x < 2 || options.squares_y < 2 || options.squares_x * options.squares_y < 5) {
    throw InputError("a ChArUco board needs at least 2x2 squares and 5 in all, got " +
                     std::to_string(options.squares_x) + "x" + std::to_string(options.squares_y));
  }
  if (!std::isfinite(options.square_m) || !(options.square_m > 0.0) ||
      !std::isfinite(options.marker_m) || !(options.marker_m > 0.0) ||
      !(options.marker_m < options.square_m)) {
    std::ostringstream message;
    message << "a ChArUco board needs 0 < marker size < square size (metres), got square "
            << options.square_m << " and marker " << options.marker_m;
    throw InputError(message.str());
  }
  if (options.min_corners < 4) {
    throw InputError("a ChArUco pose needs at least 4 corners, got a minimum of " +
                     std::to_string(options.min_corners));
  }
  const ArucoDictionary& dictionary = FindArucoDictionary(options.dictionary);
  if (CharucoMarkerCount(options) > dictionary.markers) {
    throw InputError("a " + BoardName(options) + " has " +
                     std::to_string(CharucoMarkerCount(options)) + " markers, more than the " +
                     std::to_string(dictionary.markers) + " of ArUco dictionary " +
                     dictionary.name);
  }
  return dictionary;
}

// The board position (i, j) of inner corner `id`: it lies at (i, j) * square_m in frame o.
std::pair<int, int> CornerPosition(const CharucoOptions& options, int id) {
  return {id % (options.squares_x - 1) + 1, id / (options.squares_x - 1) + 1};
}

// Refines the corners by cornerSubPix, in eyeloop's (and cornerSubPix's) pixel convention.
// OpenCV 4.6's interpolateCornersCharuco returns its own cornerSubPix result moved by
// (+0.5, +0.5) px (opencv/opencv#25539, fixed after 4.6 by opencv/opencv#28380): measured on
// this project's synthetic boards, every corner 0.5 px right of and below its true place. The
// window stays within the light gap between the corner and the nearest markers, (square -
// marker) / 2, at the smallest corner spacing seen.
void RefineCorners(const cv::Mat& gray, const CharucoOptions& options, const std::vector<int>& ids,
                   std::vector<cv::Point2f>* corners) {
  double spacing_px = INFINITY;
  for (size_t a = 0; a < ids.size(); ++a) {
    for (size_t b = a + 1; b < ids.size(); ++b) {
      const auto [ia, ja] = CornerPosition(options, ids[a]);
      const auto [ib, jb] = CornerPosition(options, ids[b]);
      const double squares = std::hypot(ia - ib, ja - jb);
      spacing_px = std::min(spacing_px, cv::norm((*corners)[a] - (*corners)[b]) / squares);
    }
  }
  const double gap_px =
      spacing_px * (options.square_m - options.marker_m) / (2.0 * options.square_m);
  if (!std::isfinite(gap_px)) return;
  const int half_window = std::clamp(static_cast<int>(0.8 * gap_px), 2, 11);
  cv::cornerSubPix(gray, *corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
}

// OpenCV 4.5's layout (before opencv_contrib#3174; OpenCV 4.7's setLegacyPattern(true)), which
// differs from 4.6's when squares_y is even: the bottom-left square dark, the markers in the
// other light squares, still numbered row by row from the top left. Rebuilds the board's
// markers and, as CharucoBoard::create does, each inner corner's nearest markers (those whose
// centres are nearest it, two on such a board) and their corner nearest it.
void UseLegacyLayout(const CharucoOptions& options, cv::aruco::CharucoBoard* board) {
  const float s = static_cast<float>(options.square_m);
  const float m = static_cast<float>(options.marker_m);
  const float inset = (s - m) / 2.0f;
  board->objPoints.clear();
  for (int j = 0; j < options.squares_y; ++j) {
    for (int i = 0; i < options.squares_x; ++i) {
      if ((i + options.squares_y - 1 - j) % 2 == 0) continue;  // dark
      const float x = i * s + inset;
      const float y = j * s + inset;
      board->objPoints.push_back({cv::Point3f(x, y, 0), cv::Point3f(x + m, y, 0),
                                  cv::Point3f(x + m, y + m, 0), cv::Point3f(x, y + m, 0)});
    }
  }
  board->nearestMarkerIdx.assign(board->chessboardCorners.size(), {});
  board->nearestMarkerCorners.assign(board->chessboardCorners.size(), {});
  for (size_t c = 0; c < board->chessboardCorners.size(); ++c) {
    const cv::Point3f& corner = board->chessboardCorners[c];
    std::vector<double> distances;
    for (const std::vector<cv::Point3f>& marker : board->objPoints) {
      const cv::Point3f centre = (marker[0] + marker[2]) * 0.5f;
      distances.push_back(cv::norm(centre - corner));
    }
    const double nearest = *std::min_element(distances.begin(), distances.end());
    for (size_t k = 0; k < distances.size(); ++k) {
      if (distances[k] > nearest + 1e-3 * s) continue;
      int closest = 0;
      for (int q = 1; q < 4; ++q) {
        if (cv::norm(board->objPoints[k][static_cast<size_t>(q)] - corner) <
            cv::norm(board->objPoints[k][static_cast<size_t>(closest)] - corner)) {
          closest = q;
        }
      }
      board->nearestMarkerIdx[c].push_back(static_cast<int>(k));
      board->nearestMarkerCorners[c].push_back(closest);
    }
  }
}

}  // namespace

void CheckCharucoOptions(const CharucoOptions& options) { CheckedDictionary(options); }

int CharucoMarkerCount(const CharucoOptions& options) {
  return options.squares_x * options.squares_y / 2;
}

TargetObservation EstimateCharucoPose(const GrayImage& image, const CameraIntrinsics& intrinsics,
                                      const CharucoOptions& options) {
  ValidateGrayImage(image);
  ValidateIntrinsicsForImage(intrinsics, image.width, image.height, image.name);
  const ArucoDictionary& dictionary = CheckedDictionary(options);

  const cv::Mat gray(image.height, image.width, CV_8UC1,
                     const_cast<std::uint8_t*>(image.pixels.data()));
  std::vector<int> corner_ids;
  std::vector<cv::Point2f> corners;
  cv::Ptr<cv::aruco::CharucoBoard> board;
  // OpenCV throws on images it cannot process (smaller than its windows).
  try {
    const cv::Ptr<cv::aruco::Dictionary> markers =
        cv::aruco::getPredefinedDictionary(dictionary.opencv_id);
    board = cv::aruco::CharucoBoard::create(options.squares_x, options.squares_y,
                                            static_cast<float>(options.square_m),
                                            static_cast<float>(options.marker_m), markers);
    if (options.legacy_layout) UseLegacyLayout(options, board.get());
    std::vector<std::vector<cv::Point2f>> marker_corners;
    std::vector<int> marker_ids;
    cv::aruco::detectMarkers(gray, markers, marker_corners, marker_ids);
    // Only this board's markers: another board or stray markers of the same dictionary must not
    // lend it corners.
    std::vector<std::vector<cv::Point2f>> board_corners;
    std::vector<int> board_ids;
    for (size_t k = 0; k < marker_ids.size(); ++k) {
      if (marker_ids[k] >= 0 && marker_ids[k] < CharucoMarkerCount(options)) {
        board_corners.push_back(marker_corners[k]);
        board_ids.push_back(marker_ids[k]);
      }
    }
    if (board_ids.empty()) {
      return NotDetected("no marker of the " + BoardName(options) + " (ArUco " + dictionary.name +
                         ") found");
    }
    if (std::optional<cv::Mat> distortion = OpenCvDistortionCoefficients(intrinsics)) {
      cv::aruco::interpolateCornersCharuco(board_corners, board_ids, gray, board, corners,
                                           corner_ids, cv::Mat(OpenCvCameraMatrix(intrinsics)),
                                           *distortion);
    } else {
      cv::aruco::interpolateCornersCharuco(board_corners, board_ids, gray, board, corners,
                                           corner_ids);
    }
    if (corners.size() >= 2) RefineCorners(gray, options, corner_ids, &corners);
  } catch (const cv::Exception& error) {
    return NotDetected("OpenCV could not find the ChArUco board: " + error.msg);
  }
  if (static_cast<int>(corner_ids.size()) < options.min_corners) {
    return NotDetected("only " + std::to_string(corner_ids.size()) + " corners of the " +
                       BoardName(options) + " found, fewer than " +
                       std::to_string(options.min_corners));
  }
  // Corners on one row or one column of the board do not fix its plane's rotation about that
  // line.
  std::set<int> columns;
  std::set<int> rows;
  for (const int id : corner_ids) {
    columns.insert(id % (options.squares_x - 1));
    rows.insert(id / (options.squares_x - 1));
  }
  if (columns.size() < 2 || rows.size() < 2) {
    return NotDetected("the " + std::to_string(corner_ids.size()) + " corners of the " +
                       BoardName(options) + " found lie on one line of the board");
  }
  std::vector<std::pair<int, cv::Point2f>> by_id;
  for (size_t k = 0; k < corner_ids.size(); ++k) by_id.emplace_back(corner_ids[k], corners[k]);
  std::sort(by_id.begin(), by_id.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Eigen::Vector3d> model_points_o;
  std::vector<Eigen::Vector2d> image_points_px;
  for (const auto& [id, corner] : by_id) {
    // OpenCV's board->chessboardCorners[id], in double precision.
    const auto [i, j] = CornerPosition(options, id);
    model_points_o.emplace_back(i * options.square_m, j * options.square_m, 0.0);
    image_points_px.emplace_back(corner.x, corner.y);
  }
  OutlierRejection rejection;
  rejection.min_points = options.min_corners;
  TargetObservation observation =
      EstimatePlanarTargetPose(intrinsics, std::move(model_points_o), std::move(image_points_px),
                               "ChArUco board", rejection);
  if (observation.detected && observation.reprojection_rms_px > kMaxCharucoRmsPx) {
    std::ostringstream reason;
    reason << "the " << BoardName(options) << "'s corners do not fit one pose (reprojection RMS "
           << observation.reprojection_rms_px << " px): check the board's description and the "
           << "lens model; a board with an even number of rows printed by OpenCV 4.5 or earlier "
           << "(or for its layout) needs the legacy layout";
    return NotDetected(reason.str());
  }
  return observation;
}

}  // namespace eyeloop::vision
