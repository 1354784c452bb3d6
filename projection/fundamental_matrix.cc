#include "projection/fundamental_matrix.h"

#include <array>
#include <string>

namespace eyeloop::projection {

double StackedMinor(const Matrix34d& P1, const Matrix34d& P2, int a, int b, int c, int d) {
  const std::array<int, 4> rows{a, b, c, d};
  Eigen::Matrix4d minor;
  for (int k = 0; k < 4; ++k) {
    const int row = rows[static_cast<size_t>(k)];
    if (row < 1 || row > 6) {
      throw InputError("stacked minor: row index " + std::to_string(row) +
                       " is outside 1..6 (the rows of [P1; P2])");
    }
    minor.row(k) = row <= 3 ? P1.row(row - 1) : P2.row(row - 4);
  }
  return minor.determinant();
}

Eigen::Matrix3d FundamentalMatrix(const Matrix34d& P1, const Matrix34d& P2) {
  Eigen::Matrix3d F;
  for (int i = 1; i <= 3; ++i) {    // column of F: coordinate i of m1, row i of P1 left out
    for (int j = 1; j <= 3; ++j) {  // row of F: coordinate j of m2, row 3 + j left out
      std::array<int, 4> rows{};
      size_t k = 0;
      for (int r = 1; r <= 3; ++r) {
        if (r != i) rows[k++] = r;
      }
      for (int r = 4; r <= 6; ++r) {
        if (r != 3 + j) rows[k++] = r;
      }
      const double sign = (i + j) % 2 == 0 ? 1.0 : -1.0;
      F(j - 1, i - 1) = sign * StackedMinor(P1, P2, rows[0], rows[1], rows[2], rows[3]);
    }
  }
  return F;
}

Eigen::Matrix3d FundamentalMatrix(const Camera& camera1, const Camera& camera2) {
  return FundamentalMatrix(ProjectionMatrix(camera1), ProjectionMatrix(camera2));
}

}  // namespace eyeloop::projection
