// The calibration targets eyeloop reads (vision/), as printed: where each one is inked on its
// page, in the target's own frame o, for the simulated cameras (sim/target_camera.h) and the
// tests' ray tracer. Metres.
#pragma once

#include "vision/apriltag_bundle_estimator.h"
#include "vision/apriltag_grid_estimator.h"
#include "vision/aruco_grid_estimator.h"
#include "vision/charuco_estimator.h"
#include "vision/chessboard_estimator.h"
#include "vision/circle_grid_estimator.h"

#include <Eigen/Geometry>

#include <functional>

namespace eyeloop::sim {

/// What a point of the target's plane shows.
enum class Print {
  kNothing,  ///< off the page: the scene's background
  kPaper,    ///< the page, not inked (light)
  kInk,      ///< inked (dark)
};

/// The print at (x, y) of plane z = 0 of frame o, metres.
using PrintPattern = std::function<Print(double x, double y)>;

/// A planar target as printed.
struct PrintedTarget {
  PrintPattern pattern;
  /// The page: every point the pattern does not give as kNothing lies inside, frame o, metres.
  Eigen::AlignedBox2d page;
  /// The texel of a texture that shows the print (metres): the edges that lie on multiples of it
  /// from page.min() exactly (a tag's cells, a chessboard's or ChArUco board's squares, an ArUco
  /// grid's markers), the others to half of it, a fiftieth of the finest detail (a tag's or
  /// marker's cell, a square, a disc; a 25th of a ChArUco board's marker cells).
  double detail_m = 0.0;
  /// Frame o in the page frame p: origin at the page's centre, x to the right and y up as the
  /// print is read, z out of the printed face (the AprilTag's convention, so a camera looking
  /// straight at an upright page has cRp = diag(1, -1, -1)).
  Eigen::Isometry3d pMo = Eigen::Isometry3d::Identity();
};

/// AprilTag 36h11 number `id` (0..586) as libapriltag's apriltag_to_image draws it: the black
/// border `size_m` wide, the one-cell white border of the family around it, and `margin_cells`
/// more cells of paper; frame o of vision/apriltag_estimator.h (centre of the tag, x right, y up,
/// z out of the print).
/// @throws InputError when id or size_m is out of range or margin_cells < 0.
PrintedTarget PrintedAprilTag(int id, double size_m, int margin_cells = 0);

/// A bundle's tags (vision/apriltag_bundle_estimator.h), each on a card one cell wider than its
/// white border, on a page reaching a quarter of the largest tag beyond the outermost cards.
/// @throws InputError as vision::AprilTagBundleEstimator's options.
PrintedTarget PrintedAprilTagBundle(const vision::AprilTagBundleOptions& bundle);

/// A grid of AprilTags (vision/apriltag_grid_estimator.h): its bundle (vision::BundleOfGrid) on
/// a page reaching one spacing beyond the outer tags' centres.
/// @throws InputError as vision::AprilTagGridEstimator's options.
PrintedTarget PrintedAprilTagGrid(const vision::AprilTagGridOptions& grid);

/// A chessboard (vision/chessboard_estimator.h): (cols + 1) x (rows + 1) squares, the square
/// diagonally beyond the first inner corner dark, with one square of paper around them.
/// @throws InputError when the options are out of range.
PrintedTarget PrintedChessboard(const vision::ChessboardOptions& board);

/// A circle grid (vision/circle_grid_estimator.h): dark discs of radius 0.3 spacing, with one
/// spacing of paper beyond the outer centres.
/// @throws InputError when the options are out of range.
PrintedTarget PrintedCircleGrid(const vision::CircleGridOptions& grid);

/// A ChArUco board (vision/charuco_estimator.h) as OpenCV 4.6 lays it out, or OpenCV 4.5 when
/// `board.legacy_layout`: square (i, j), i along x and j along y from the top-left one, dark
/// when i + j is even (4.6) or i + squares_y - 1 - j is (4.5); light square k (row by row from
/// the top left) holding marker k centred in it; one square of paper around the board.
/// @throws InputError when the options are out of range or the dictionary is unknown.
PrintedTarget PrintedCharuco(const vision::CharucoOptions& board);

/// An ArUco grid board (vision/aruco_grid_estimator.h): marker (i, j) with its top-left corner
/// at (i, j) * (marker + separation), paper between the markers and for one marker around them.
/// @throws InputError when the options are out of range or the dictionary is unknown.
PrintedTarget PrintedArucoGrid(const vision::ArucoGridOptions& board);

}  // namespace eyeloop::sim
