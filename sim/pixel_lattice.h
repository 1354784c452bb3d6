// Where the rays of a pixel go, for the simulated cameras' antialiasing (target_camera.h,
// scene_camera.h): a rank-1 lattice of n offsets in the pixel, all n columns and all n rows
// distinct, so that an edge aligned with the pixel grid is placed to 1 / (2 n) px, not
// 1 / (2 sqrt(n)) px as with a regular sqrt(n) x sqrt(n) grid.
#pragma once

#include <cmath>
#include <numeric>
#include <vector>

namespace eyeloop::sim {

/// The offset (du, dv) of a ray from its pixel's centre, pixels, each in (-0.5, 0.5).
struct PixelOffset {
  double du = 0.0;
  double dv = 0.0;
};

/// du_k = (k + 0.5) / n - 0.5 and dv_k = ((k * stride) mod n + 0.5) / n - 0.5, k = 0..n-1,
/// with stride the largest number coprime with n at most 0.618 n (a golden-ratio lattice).
/// Precondition: samples >= 1.
inline std::vector<PixelOffset> RankOneLattice(int samples) {
  int stride = 1;
  for (int candidate = static_cast<int>(std::lround(0.618 * samples)); candidate > 1; --candidate) {
    if (std::gcd(candidate, samples) == 1) {
      stride = candidate;
      break;
    }
  }
  std::vector<PixelOffset> offsets(static_cast<size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    offsets[static_cast<size_t>(k)] = {(k + 0.5) / samples - 0.5,
                                       ((k * stride) % samples + 0.5) / samples - 0.5};
  }
  return offsets;
}

}  // namespace eyeloop::sim
