// The fundamental matrix of two cameras of any of RR-3682's models (Lingrand, RR-3682, section
// 5.2): the coplanarity of the two viewing rays of one scene point, written as the vanishing 6x6
// determinant of eq. 15 and expanded into 4x4 minors d_abcd of the stacked projection matrices.
//
// Frames: P1 and P2 map homogeneous world points (frame w, metres) to homogeneous pixels of
// images 1 and 2 (ProjectionMatrix of camera_model.h). RR-3682 takes w = c1 and writes the
// second matrix A2 [R | t] with [R | t] = c2Mc1 = c2Mw * inv(c1Mw); any common world frame gives
// the same F. Pixels (u, v, 1) of the two images satisfy m2^T F m1 = 0 (eq. 14).
#pragma once

#include "projection/camera_model.h"

#include <Eigen/Core>

namespace eyeloop::projection {

/// d_abcd of RR-3682 5.2: the determinant of the rows a, b, c, d (1-based, as in RR-3682) of the
/// 6x4 matrix [P1; P2], whose rows are RR-3682's a_1 .. a_6.
/// @throws InputError unless 1 <= a, b, c, d <= 6.
double StackedMinor(const Matrix34d& P1, const Matrix34d& P2, int a, int b, int c, int d);

/// The fundamental matrix of RR-3682 5.2, valid for every model:
///   F = [  d2356  -d1356   d1256 ]
///       [ -d2346   d1346  -d1246 ]
///       [  d2345  -d1345   d1245 ],
/// i.e. F(j, i) = (-1)^(i+j) d({1,2,3} \ {i} U {4,5,6} \ {3+j}), the cofactors of the 6x6
/// determinant of eq. 15 expanded along its first two columns; m2^T F m1 = 0 for the images m1,
/// m2 of any scene point. Not normalised (its scale is the product of the two cameras' scales);
/// det F = 0 for any P1, P2. F is zero when the two cameras have the same centre (for example a
/// perspective pair related by a pure rotation, RR-3682 6.1).
Eigen::Matrix3d FundamentalMatrix(const Matrix34d& P1, const Matrix34d& P2);

/// FundamentalMatrix(ProjectionMatrix(camera1), ProjectionMatrix(camera2)).
/// @throws InputError as ProjectionMatrix.
Eigen::Matrix3d FundamentalMatrix(const Camera& camera1, const Camera& camera2);

}  // namespace eyeloop::projection
