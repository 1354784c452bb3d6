// The pose of an ArUco grid board (markers in rows and columns, cv::aruco::GridBoard) in an
// image, with OpenCV's aruco module: every corner of every marker of the board seen.
#pragma once

#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"
#include "vision/target_observation.h"

#include <string>

namespace eyeloop::vision {

/// An ArUco grid board as OpenCV 4.6 makes it (cv::aruco::GridBoard::create): `markers_x` x
/// `markers_y` markers of `marker_m` from `dictionary` (vision/aruco_dictionary.h),
/// `separation_m` apart, numbered from `first_marker` row by row from the top left.
///
/// Target frame o, OpenCV 4.6's: origin at the top-left corner of the top-left marker as printed
/// (OpenCV's GridBoard::draw), x along the top row, y down the first column, z = x cross y, INTO
/// the board. The model points (TargetObservation::model_points_o) are the four corners of each
/// marker seen (top-left, top-right, bottom-right, bottom-left as printed), by increasing marker
/// id; marker (i, j) has its top-left corner at (i, j) * (marker_m + separation_m). The markers
/// are all different, so frame o is the same physical frame in every image, however the board is
/// turned, and a partial view still gives a pose.
struct ArucoGridOptions {
  int markers_x = 0;          ///< markers along a row, >= 1; markers_x * markers_y >= 2
  int markers_y = 0;          ///< markers along a column, >= 1
  double marker_m = 0.0;      ///< edge of a marker, metres, > 0
  double separation_m = 0.0;  ///< gap between neighbouring markers, metres, > 0
  std::string dictionary;     ///< e.g. "5X5_100"; it must hold the board's markers
  int first_marker = 0;       ///< id of the top-left marker, >= 0
  /// The fewest markers a pose is estimated from; >= 1. One marker alone is a square, whose pose
  /// has a mirror ambiguity at a distance (vision/target_observation.h): 2 by default.
  int min_markers = 2;
};

/// @throws InputError when the options are out of range (see ArucoGridOptions), the dictionary
///         is unknown, or the board's ids go beyond it.
void CheckArucoGridOptions(const ArucoGridOptions& options);

/// Detects the board's markers (cv::aruco::detectMarkers, corners refined to sub-pixel by
/// OpenCV's CORNER_REFINE_SUBPIX) and estimates cMo from all their corners
/// (EstimatePlanarTargetPose: OpenCV's solvePnP through the lens model, with outlier rejection).
/// Markers of the dictionary that are not the board's are ignored; a board id seen twice (two
/// boards, or a false detection) leaves that id out. observation.image_points_px holds the
/// corners used.
///
/// Not detected (with the reason) when fewer than min_markers of the board's markers are found,
/// or no pose fits.
/// @throws InputError as CheckArucoGridOptions, or when the image is empty or its size differs
///         from the intrinsics' one.
TargetObservation EstimateArucoGridPose(const GrayImage& image, const CameraIntrinsics& intrinsics,
                                        const ArucoGridOptions& options);

}  // namespace eyeloop::vision
