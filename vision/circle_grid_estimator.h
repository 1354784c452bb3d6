// The pose of a symmetric grid of dark circles on a light board (ViSP's calibration grid,
// OpenCV's circles grid) in an image, with OpenCV (findCirclesGrid, solvePnP).
#pragma once

#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"
#include "vision/target_observation.h"

#include <Eigen/Core>

#include <vector>

namespace eyeloop::vision {

/// A grid of `cols` x `rows` dark circles, their centres `spacing_m` apart along rows and
/// columns (ViSP's grid36 is 6 x 6, 0.034 m apart).
///
/// Target frame o: origin at the first circle's centre, x along a row (towards the other
/// `cols - 1` circles of the row), y along a column, z = x cross y, INTO the board (away from a
/// camera that sees the printed face). The model points (TargetObservation::model_points_o) are
/// the centres row by row: point j * cols + i is at (i * spacing_m, j * spacing_m, 0).
///
/// Which circle is first: such a grid looks the same turned by 180 degrees (and by 90 degrees
/// when square), so no image tells its corners apart. The estimator numbers the circles so that
/// x, y, z are right-handed with z into the board and, among the numberings the grid's symmetry
/// allows, x points closest to the image's +u (rightwards). Frame o is therefore the same
/// physical frame in every image only while the camera's roll about its optical axis, relative
/// to the grid, stays within +-45 degrees of the first image's (+-90 degrees for a grid that is
/// not square): keep the camera's roll small between views, or use an AprilTag or a chessboard
/// with one odd and one even inner-corner count.
///
/// The circle centres are the centroids of the dark blobs OpenCV finds. Under perspective, an
/// ellipse's centroid is not quite the image of the circle's centre: the bias grows with the
/// circle's size and the board's tilt (for ViSP's grid at 0.3 m and 40 degrees of tilt, some
/// 0.1 px).
struct CircleGridOptions {
  int cols = 0;            ///< circles along a row, >= 2
  int rows = 0;            ///< circles along a column, >= 2; cols * rows >= 4
  double spacing_m = 0.0;  ///< distance between neighbouring centres, metres, > 0
};

/// @throws InputError naming the value: fewer than 2x2 circles, or a spacing that is not a positive
/// length.
void CheckCircleGridOptions(const CircleGridOptions& options);

/// Numbers the grid's circle centres `centres_px` (pixels, cols x rows of them, row by row in
/// any of the orders a detector may return) as frame o above requires.
/// @throws InputError when the number of centres does not match the grid.
std::vector<Eigen::Vector2d> CanonicalCircleGridOrder(const CircleGridOptions& options,
                                                      std::vector<Eigen::Vector2d> centres_px);

/// Finds the grid (cv::findCirclesGrid, symmetric grid, OpenCV's default blob detector: dark
/// circles on a light background; as rows x cols too, when the grid is not square and turned by
/// about 90 degrees in the image) and estimates cMo from the centres
/// (EstimatePlanarTargetPose: OpenCV's solvePnP through the lens model).
///
/// Not detected (with the reason) when no grid of that size is found or no pose fits.
/// @throws InputError when cols or rows < 2, cols * rows < 4, spacing_m <= 0 or not finite, the
///         image is empty, or its size differs from the intrinsics' one.
TargetObservation EstimateCircleGridPose(const GrayImage& image, const CameraIntrinsics& intrinsics,
                                         const CircleGridOptions& options);

}  // namespace eyeloop::vision
