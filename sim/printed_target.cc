#include "sim/printed_target.h"

#include "core/input_error.h"
#include "vision/apriltag_estimator.h"
#include "vision/aruco_dictionary.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <opencv2/aruco/dictionary.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace eyeloop::sim {
namespace {

// The bits of AprilTag 36h11 number `id` as libapriltag's apriltag_to_image draws them:
// total_width^2 cells, row 0 at the top, the black border width_at_border cells wide.
struct TagBits {
  int total_width = 0;
  int width_at_border = 0;
  std::vector<bool> white;  // row-major

  explicit TagBits(int id) {
    apriltag_family_t* family = tag36h11_create();
    image_u8_t* image = apriltag_to_image(family, id);
    total_width = family->total_width;
    width_at_border = family->width_at_border;
    white.resize(static_cast<size_t>(total_width * total_width));
    for (int row = 0; row < total_width; ++row) {
      for (int column = 0; column < total_width; ++column) {
        white[static_cast<size_t>(row * total_width + column)] =
            image->buf[row * image->stride + column] > 127;
      }
    }
    image_u8_destroy(image);
    tag36h11_destroy(family);
  }
};

// The print of a tag of `size_m` centred at the origin, x right and y up, on a card of
// `card_cells` cells beyond its family's white border (kNothing beyond the card).
PrintPattern TagPattern(const std::shared_ptr<const TagBits>& bits, double size_m, int card_cells) {
  const double cell = size_m / bits->width_at_border;
  return [bits, cell, card_cells](double x, double y) {
    const int n = bits->total_width;
    const double column = x / cell + n / 2.0;
    const double row = n / 2.0 - y / cell;
    if (column >= 0.0 && row >= 0.0 && column < n && row < n) {
      return bits->white[static_cast<size_t>(static_cast<int>(row) * n + static_cast<int>(column))]
                 ? Print::kPaper
                 : Print::kInk;
    }
    if (column >= -card_cells && row >= -card_cells && column < n + card_cells &&
        row < n + card_cells) {
      return Print::kPaper;
    }
    return Print::kNothing;
  };
}

// Half the width of a tag's card of `card_cells` beyond its white border, metres.
double CardHalfWidth(const TagBits& bits, double size_m, int card_cells) {
  return (bits.total_width / 2.0 + card_cells) * size_m / bits.width_at_border;
}

// Frame o in the page frame for a print whose frame o has y up and z out of the print (the
// AprilTag's) or, `y_down`, y down and z into it (OpenCV's boards).
Eigen::Isometry3d PageFromTarget(const Eigen::AlignedBox2d& page, bool y_down) {
  Eigen::Isometry3d pMo = Eigen::Isometry3d::Identity();
  if (y_down) pMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  const Eigen::Vector2d centre = page.center();
  pMo.translation() = -(pMo.linear() * Eigen::Vector3d(centre.x(), centre.y(), 0.0));
  return pMo;
}

// Marker `id` of `dictionary` with its one-cell black border, one element per cell, row 0 at
// the top (true: white).
struct MarkerBits {
  int cells = 0;
  std::vector<bool> white;
};

std::vector<MarkerBits> DrawMarkers(const std::string& dictionary, int first, int count) {
  const cv::Ptr<cv::aruco::Dictionary> markers =
      cv::aruco::getPredefinedDictionary(vision::FindArucoDictionary(dictionary).opencv_id);
  std::vector<MarkerBits> drawn;
  for (int id = first; id < first + count; ++id) {
    cv::Mat image;
    markers->drawMarker(id, markers->markerSize + 2, image, 1);
    MarkerBits bits;
    bits.cells = image.rows;
    for (int row = 0; row < image.rows; ++row) {
      for (int column = 0; column < image.cols; ++column) {
        bits.white.push_back(image.at<std::uint8_t>(row, column) >= 128);
      }
    }
    drawn.push_back(std::move(bits));
  }
  return drawn;
}

// The print of `marker` of edge `size` at (mx, my) from its top-left corner, inside it.
Print MarkerPrint(const MarkerBits& marker, double mx, double my, double size) {
  const int column = std::min(static_cast<int>(mx / size * marker.cells), marker.cells - 1);
  const int row = std::min(static_cast<int>(my / size * marker.cells), marker.cells - 1);
  return marker.white[static_cast<size_t>(row * marker.cells + column)] ? Print::kPaper
                                                                        : Print::kInk;
}

// The markers' cell edge of `dictionary`, for a marker of `marker_m`.
double MarkerCell(const std::string& dictionary, double marker_m) {
  const cv::Ptr<cv::aruco::Dictionary> markers =
      cv::aruco::getPredefinedDictionary(vision::FindArucoDictionary(dictionary).opencv_id);
  return marker_m / (markers->markerSize + 2);
}

}  // namespace

PrintedTarget PrintedAprilTag(int id, double size_m, int margin_cells) {
  if (id < 0 || id >= vision::kTag36h11Count) {
    throw InputError("AprilTag id " + std::to_string(id) + " is not in 0..586 (36h11)");
  }
  if (!std::isfinite(size_m) || !(size_m > 0.0)) {
    throw InputError("an AprilTag's size must be a positive length in metres");
  }
  if (margin_cells < 0) throw InputError("an AprilTag's margin must be >= 0 cells");
  const auto bits = std::make_shared<const TagBits>(id);
  const double half = CardHalfWidth(*bits, size_m, margin_cells);
  PrintedTarget printed;
  printed.pattern = TagPattern(bits, size_m, margin_cells);
  printed.page = Eigen::AlignedBox2d(Eigen::Vector2d(-half, -half), Eigen::Vector2d(half, half));
  printed.detail_m = size_m / bits->width_at_border / 50.0;
  return printed;
}

PrintedTarget PrintedAprilTagBundle(const vision::AprilTagBundleOptions& bundle) {
  vision::CheckAprilTagBundleOptions(bundle);
  // Each tag's pattern, its card's bounding box in frame o, and a coarse grid of buckets over
  // the page listing the tags whose card may cover each bucket: evaluating the pattern looks at
  // one bucket's tags, not at all of them.
  struct Placed {
    vision::AprilTagBundleTag tag;
    PrintPattern pattern;
    Eigen::AlignedBox2d box;
  };
  std::vector<Placed> placed;
  Eigen::AlignedBox2d cards;
  double largest = 0.0;
  double finest = INFINITY;
  for (const vision::AprilTagBundleTag& tag : bundle.tags) {
    const auto bits = std::make_shared<const TagBits>(tag.id);
    const double half = CardHalfWidth(*bits, tag.size_m, 1);
    // The rotated card's extent about its centre.
    const double reach =
        half * (std::abs(std::cos(tag.angle_rad)) + std::abs(std::sin(tag.angle_rad)));
    const Eigen::Vector2d extent(reach, reach);
    placed.push_back({tag, TagPattern(bits, tag.size_m, 1),
                      Eigen::AlignedBox2d(tag.centre_m - extent, tag.centre_m + extent)});
    cards.extend(placed.back().box);
    largest = std::max(largest, tag.size_m);
    finest = std::min(finest, tag.size_m / bits->width_at_border);
  }
  const Eigen::Vector2d margin = Eigen::Vector2d::Constant(largest / 4.0);
  const Eigen::AlignedBox2d page(cards.min() - margin, cards.max() + margin);

  const double bucket = 2.0 * CardHalfWidth(TagBits(bundle.tags.front().id), largest, 1);
  const Eigen::Vector2d origin = page.min();
  const int columns = static_cast<int>(std::ceil(page.sizes().x() / bucket)) + 1;
  const int rows = static_cast<int>(std::ceil(page.sizes().y() / bucket)) + 1;
  auto buckets = std::make_shared<std::vector<std::vector<int>>>(static_cast<size_t>(columns) *
                                                                 static_cast<size_t>(rows));
  for (size_t k = 0; k < placed.size(); ++k) {
    const Eigen::Vector2d low = (placed[k].box.min() - origin) / bucket;
    const Eigen::Vector2d high = (placed[k].box.max() - origin) / bucket;
    for (int j = static_cast<int>(low.y()); j <= std::min(static_cast<int>(high.y()), rows - 1);
         ++j) {
      for (int i = static_cast<int>(low.x());
           i <= std::min(static_cast<int>(high.x()), columns - 1); ++i) {
        (*buckets)[static_cast<size_t>(j * columns + i)].push_back(static_cast<int>(k));
      }
    }
  }
  const auto tags = std::make_shared<const std::vector<Placed>>(std::move(placed));

  PrintedTarget printed;
  printed.pattern = [tags, buckets, page, origin, bucket, columns](double x, double y) {
    if (!page.contains(Eigen::Vector2d(x, y))) return Print::kNothing;
    const int i = static_cast<int>((x - origin.x()) / bucket);
    const int j = static_cast<int>((y - origin.y()) / bucket);
    for (const int k : (*buckets)[static_cast<size_t>(j * columns + i)]) {
      const Placed& one = (*tags)[static_cast<size_t>(k)];
      // The point in the tag's own frame: turned back by its angle about its centre.
      const double dx = x - one.tag.centre_m.x();
      const double dy = y - one.tag.centre_m.y();
      const double c = std::cos(one.tag.angle_rad);
      const double s = std::sin(one.tag.angle_rad);
      const Print print = one.pattern(c * dx + s * dy, -s * dx + c * dy);
      if (print != Print::kNothing) return print;
    }
    return Print::kPaper;
  };
  printed.page = page;
  printed.detail_m = finest / 50.0;
  printed.pMo = PageFromTarget(page, false);
  return printed;
}

PrintedTarget PrintedAprilTagGrid(const vision::AprilTagGridOptions& grid) {
  PrintedTarget printed = PrintedAprilTagBundle(vision::BundleOfGrid(grid));
  const double s = grid.spacing_m;
  printed.page =
      Eigen::AlignedBox2d(Eigen::Vector2d(-s, -grid.rows * s), Eigen::Vector2d(grid.cols * s, s));
  const PrintPattern tags = printed.pattern;
  const Eigen::AlignedBox2d page = printed.page;
  printed.pattern = [tags, page](double x, double y) {
    if (!page.contains(Eigen::Vector2d(x, y))) return Print::kNothing;
    const Print print = tags(x, y);
    return print == Print::kNothing ? Print::kPaper : print;
  };
  printed.pMo = PageFromTarget(page, false);
  return printed;
}

PrintedTarget PrintedChessboard(const vision::ChessboardOptions& board) {
  vision::CheckChessboardOptions(board);
  const double s = board.square_size_m;
  const int cols = board.cols;
  const int rows = board.rows;
  PrintedTarget printed;
  // Square (i, j) spans [i, i + 1] x [j, j + 1] squares; the board's squares are i in
  // -1..cols - 1, j in -1..rows - 1, and (-1, -1) is dark.
  printed.pattern = [s, cols, rows](double x, double y) {
    const int i = static_cast<int>(std::floor(x / s));
    const int j = static_cast<int>(std::floor(y / s));
    if (i < -2 || j < -2 || i > cols || j > rows) return Print::kNothing;
    if (i == -2 || j == -2 || i == cols || j == rows) return Print::kPaper;
    return (i + j) % 2 == 0 ? Print::kInk : Print::kPaper;
  };
  printed.page = Eigen::AlignedBox2d(Eigen::Vector2d(-2.0 * s, -2.0 * s),
                                     Eigen::Vector2d((cols + 1) * s, (rows + 1) * s));
  printed.detail_m = s / 50.0;
  printed.pMo = PageFromTarget(printed.page, true);
  return printed;
}

PrintedTarget PrintedCircleGrid(const vision::CircleGridOptions& grid) {
  vision::CheckCircleGridOptions(grid);
  const double s = grid.spacing_m;
  const int cols = grid.cols;
  const int rows = grid.rows;
  PrintedTarget printed;
  printed.pattern = [s, cols, rows](double x, double y) {
    if (x < -s || y < -s || x > cols * s || y > rows * s) return Print::kNothing;
    const double i = std::clamp(std::round(x / s), 0.0, cols - 1.0);
    const double j = std::clamp(std::round(y / s), 0.0, rows - 1.0);
    return std::hypot(x - i * s, y - j * s) < 0.3 * s ? Print::kInk : Print::kPaper;
  };
  printed.page = Eigen::AlignedBox2d(Eigen::Vector2d(-s, -s), Eigen::Vector2d(cols * s, rows * s));
  printed.detail_m = 0.6 * s / 50.0;
  printed.pMo = PageFromTarget(printed.page, true);
  return printed;
}

PrintedTarget PrintedCharuco(const vision::CharucoOptions& board) {
  vision::CheckCharucoOptions(board);
  const auto markers = std::make_shared<const std::vector<MarkerBits>>(
      DrawMarkers(board.dictionary, 0, vision::CharucoMarkerCount(board)));
  const double s = board.square_m;
  const double m = board.marker_m;
  const int nx = board.squares_x;
  const int ny = board.squares_y;
  const bool legacy = board.legacy_layout;
  PrintedTarget printed;
  printed.pattern = [markers, s, m, nx, ny, legacy](double x, double y) {
    if (x < -s || y < -s || x > (nx + 1) * s || y > (ny + 1) * s) return Print::kNothing;
    const int i = static_cast<int>(std::floor(x / s));
    const int j = static_cast<int>(std::floor(y / s));
    if (i < 0 || j < 0 || i >= nx || j >= ny) return Print::kPaper;
    if (((legacy ? ny - 1 - j : j) + i) % 2 == 0) return Print::kInk;
    const int marker = (j * nx + i) / 2;
    const double mx = x - (i + 0.5) * s + m / 2.0;  // from the marker's top-left corner
    const double my = y - (j + 0.5) * s + m / 2.0;
    if (mx < 0 || my < 0 || mx >= m || my >= m) return Print::kPaper;
    return MarkerPrint((*markers)[static_cast<size_t>(marker)], mx, my, m);
  };
  printed.page =
      Eigen::AlignedBox2d(Eigen::Vector2d(-s, -s), Eigen::Vector2d((nx + 1) * s, (ny + 1) * s));
  // Texels that divide the square exactly (its corners are the board's points), at most a
  // 25th of a marker's cell (the markers only tell the corners apart).
  printed.detail_m = s / std::ceil(25.0 * s / MarkerCell(board.dictionary, m));
  printed.pMo = PageFromTarget(printed.page, true);
  return printed;
}

PrintedTarget PrintedArucoGrid(const vision::ArucoGridOptions& board) {
  vision::CheckArucoGridOptions(board);
  const auto markers = std::make_shared<const std::vector<MarkerBits>>(
      DrawMarkers(board.dictionary, board.first_marker, board.markers_x * board.markers_y));
  const double m = board.marker_m;
  const double pitch = m + board.separation_m;
  const int nx = board.markers_x;
  const int ny = board.markers_y;
  PrintedTarget printed;
  printed.page =
      Eigen::AlignedBox2d(Eigen::Vector2d(-m, -m),
                          Eigen::Vector2d((nx - 1) * pitch + 2.0 * m, (ny - 1) * pitch + 2.0 * m));
  const Eigen::AlignedBox2d page = printed.page;
  printed.pattern = [markers, m, pitch, nx, ny, page](double x, double y) {
    if (!page.contains(Eigen::Vector2d(x, y))) return Print::kNothing;
    const int i = static_cast<int>(std::floor(x / pitch));
    const int j = static_cast<int>(std::floor(y / pitch));
    if (i < 0 || j < 0 || i >= nx || j >= ny) return Print::kPaper;
    const double mx = x - i * pitch;
    const double my = y - j * pitch;
    if (mx >= m || my >= m) return Print::kPaper;  // the separation
    return MarkerPrint((*markers)[static_cast<size_t>(j * nx + i)], mx, my, m);
  };
  // Texels that divide the marker exactly, at most a fiftieth of its cell.
  printed.detail_m = m / std::ceil(50.0 * m / MarkerCell(board.dictionary, m));
  printed.pMo = PageFromTarget(printed.page, true);
  return printed;
}

}  // namespace eyeloop::sim
