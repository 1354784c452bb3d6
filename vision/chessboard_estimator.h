// The pose of a chessboard in an image, with OpenCV (findChessboardCorners or
// findChessboardCornersSB, cornerSubPix, solvePnP).
#pragma once

#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"
#include "vision/target_observation.h"

#include <Eigen/Core>

#include <vector>

namespace eyeloop::vision {

/// A chessboard by its inner corners (where four squares meet): `cols` of them along a row and
/// `rows` along a column, `square_size_m` apart.
///
/// Target frame o: origin at the first inner corner, x along a row of the board (towards the
/// other `cols - 1` corners of the row), y along a column (towards the other `rows - 1` rows),
/// z = x cross y, INTO the board (away from a camera that sees the printed face). The model
/// points (TargetObservation::model_points_o) are the inner corners row by row:
/// point j * cols + i is at (i * square_size_m, j * square_size_m, 0). A camera looking
/// straight at the board with its rows horizontal thus has cRo = identity.
///
/// Which corner is first: the estimator orders OpenCV's corners so that x, y, z are right-handed
/// with z into the board, and, when exactly one of cols and rows is odd, so that the outer
/// square diagonally beyond the first corner is dark (as in OpenCV's pattern.png, whose
/// top-left square is black). Such a board looks different turned by 180 degrees, so frame o is
/// the same physical frame in every image. When cols and rows are both odd or both even the
/// board looks the same turned by 180 degrees (and by 90 degrees when square), and the first
/// corner is whichever end OpenCV starts from; see ChessboardOriginIsUnique.
struct ChessboardOptions {
  int cols = 0;                ///< inner corners along a row, >= 2
  int rows = 0;                ///< inner corners along a column, >= 2
  double square_size_m = 0.0;  ///< edge of a square, metres, > 0
};

/// @throws InputError naming the value: fewer than 2x2 inner corners, or a square size that is not
/// a positive length.
void CheckChessboardOptions(const ChessboardOptions& options);

/// True when exactly one of cols and rows is odd: the first corner is then the same physical
/// corner in every image.
bool ChessboardOriginIsUnique(const ChessboardOptions& options);

/// Orders the board's inner corners `corners_px` (pixels, cols x rows of them, row by row in
/// either of the orders a detector may return) as frame o above requires: rows reversed when x,
/// y, z would not be right-handed with z into the board; then, when ChessboardOriginIsUnique,
/// the whole list reversed when the outer square beyond the first corner is lighter than the
/// one beyond the last corner (grey levels from `image`). EstimateChessboardPose applies it to
/// OpenCV's corners (OpenCV 4.6 already returns this order on the synthetic test images).
/// @throws InputError when the number of corners does not match the board.
std::vector<Eigen::Vector2d> CanonicalChessboardCornerOrder(
    const GrayImage& image, const ChessboardOptions& options,
    std::vector<Eigen::Vector2d> corners_px);

/// Finds the board's inner corners with OpenCV's classic detector (cv::findChessboardCorners)
/// or, when it finds none, its sector-based one (cv::findChessboardCornersSB, exhaustive and
/// accurate mode), refines them by cv::cornerSubPix with a window smaller than half the
/// smallest corner spacing, and estimates cMo from them
/// (EstimatePlanarTargetPose: OpenCV's solvePnP through the lens model).
///
/// Not detected (with the reason) when no board of that size is found or no pose fits.
/// @throws InputError when cols or rows < 2, square_size_m <= 0 or not finite, the image is
///         empty, or its size differs from the intrinsics' one.
TargetObservation EstimateChessboardPose(const GrayImage& image, const CameraIntrinsics& intrinsics,
                                         const ChessboardOptions& options);

}  // namespace eyeloop::vision
