// servo/point_subset.h: the four points that span a board's part in view.
#include "servo/point_subset.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

namespace eyeloop::servo {
namespace {

// The inner corners (i, j) * 0.03 m of a COLS x ROWS grid, row by row.
std::vector<Eigen::Vector3d> Grid(int cols, int rows) {
  std::vector<Eigen::Vector3d> points;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) points.emplace_back(0.03 * i, 0.03 * j, 0.0);
  }
  return points;
}

TEST(PointSubsetTest, AGridGivesItsFourCorners) {
  // 6 x 4: corners at indices 0, 5, 18, 23.
  EXPECT_THAT(SpanningPoints(Grid(6, 4)), testing::ElementsAre(0, 5, 18, 23));
}

TEST(PointSubsetTest, FourOrFewerPointsAreAllKept) {
  EXPECT_THAT(SpanningPoints(Grid(2, 2)), testing::ElementsAre(0, 1, 2, 3));
  EXPECT_THAT(SpanningPoints(Grid(3, 1)), testing::ElementsAre(0, 1, 2));
  EXPECT_TRUE(SpanningPoints({}).empty());
}

TEST(PointSubsetTest, APartialViewGivesTheCornersOfWhatIsSeen) {
  // An L-shaped part of the grid: the extremes along the diagonals, each once.
  std::vector<Eigen::Vector3d> seen = {{0.0, 0.0, 0.0},  {0.03, 0.0, 0.0}, {0.06, 0.0, 0.0},
                                       {0.0, 0.03, 0.0}, {0.0, 0.06, 0.0}, {0.03, 0.06, 0.0}};
  EXPECT_THAT(SpanningPoints(seen), testing::ElementsAre(0, 2, 4, 5));
  // One row: its two ends only.
  EXPECT_THAT(SpanningPoints(Grid(7, 1)), testing::ElementsAre(0, 6));
}

}  // namespace
}  // namespace eyeloop::servo
