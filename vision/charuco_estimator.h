// The pose of a ChArUco board (a chessboard with ArUco markers in its light squares) in an
// image, with OpenCV's aruco module: markers, then the chessboard corners between them, then
// the pose from however many corners are seen.
#pragma once

#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"
#include "vision/target_observation.h"

#include <string>

namespace eyeloop::vision {

/// A ChArUco board as OpenCV 4.6 makes it (cv::aruco::CharucoBoard::create): `squares_x` x
/// `squares_y` squares of `square_m`, the top-left one dark, markers of `marker_m` from
/// `dictionary` (vision/aruco_dictionary.h) numbered from 0 in the light squares, row by row
/// from the top left.
///
/// Target frame o, OpenCV 4.6's: origin at the board's top-left outer corner as printed (OpenCV's
/// CharucoBoard::draw), x along the top row (towards its other squares), y down the first
/// column, z = x cross y, INTO the board (away from a camera that sees the printed face). The
/// model points (TargetObservation::model_points_o) are the inner corners seen, by increasing
/// ChArUco id; corner id = (j - 1) * (squares_x - 1) + (i - 1) is at (i, j) * square_m. The
/// markers tell the corners apart, so frame o is the same physical frame in every image, however
/// the board is turned, and a partial view still gives a pose.
struct CharucoOptions {
  int squares_x = 0;       ///< squares along a row, >= 2; squares_x * squares_y >= 5
  int squares_y = 0;       ///< squares along a column, >= 2
  double square_m = 0.0;   ///< edge of a square, metres, > 0
  double marker_m = 0.0;   ///< edge of a marker, metres, 0 < marker_m < square_m
  std::string dictionary;  ///< e.g. "5X5_100"; it must hold the board's markers
  /// The fewest inner corners a pose is estimated from; >= 4. The corners seen must not all lie
  /// on one row or one column of the board.
  int min_corners = 6;
  /// OpenCV 4.5's layout (OpenCV 4.7's setLegacyPattern(true)), which differs from 4.6's when
  /// squares_y is even: the top-left square light, the bottom-left one dark. Boards printed by
  /// OpenCV 4.5 or earlier, and many sold ones, have it. Frame o and the corner numbering are
  /// the same as for the default layout.
  bool legacy_layout = false;
};

/// The largest reprojection RMS of a ChArUco pose: beyond it the corners do not fit one board
/// pose (a wrong layout or board description, or a wrong lens model), and the image is not
/// detected. Measured: 0.05-0.11 px on the synthetic boards of the tests, 1.8-4.8 px for a board
/// of the other layout.
constexpr double kMaxCharucoRmsPx = 1.0;

/// @throws InputError as EstimateCharucoPose when the options are out of range or the
///         dictionary is unknown or too small for the board.
void CheckCharucoOptions(const CharucoOptions& options);

/// The number of markers on such a board: one per light square, floor(squares_x squares_y / 2).
int CharucoMarkerCount(const CharucoOptions& options);

/// Detects the board's markers (cv::aruco::detectMarkers, OpenCV's default parameters), the
/// inner corners between them (cv::aruco::interpolateCornersCharuco, which refines them by
/// cornerSubPix; through the camera model when OpenCV has the lens's, else by local
/// homographies; then by cornerSubPix again, which undoes OpenCV 4.6's half-pixel shift of its
/// result, opencv/opencv#25539), and estimates cMo from the corners seen
/// (EstimatePlanarTargetPose: OpenCV's solvePnP through the lens model, with outlier rejection:
/// OpenCV 4.6 is known to misplace some corners, opencv/opencv_contrib#3301 and #3367).
/// observation.image_points_px holds the corners used, rejected_points those left out.
///
/// OpenCV 4.6 lays out boards with an even number of rows differently from OpenCV 4.5 and
/// earlier (opencv_contrib#3291; see legacy_layout). With the wrong layout the markers are found
/// but the corners do not fit one pose (kMaxCharucoRmsPx), and the image is not detected rather
/// than given a wrong pose.
///
/// Not detected (with the reason) when no marker of the board is found, fewer than
/// min_corners corners are, they lie on one line, no pose fits, or the pose's reprojection RMS
/// exceeds kMaxCharucoRmsPx.
/// @throws InputError when the options are out of range (see CharucoOptions), the dictionary is
///         unknown or has fewer markers than the board needs, the image is empty, or its size
///         differs from the intrinsics' one.
TargetObservation EstimateCharucoPose(const GrayImage& image, const CameraIntrinsics& intrinsics,
                                      const CharucoOptions& options);

}  // namespace eyeloop::vision
