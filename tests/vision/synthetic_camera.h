// Synthetic camera images of planar targets with a known pose, for the vision tests: a ray
// tracer through the camera model of vision/camera_intrinsics.h (distortion included), box
// filtered over supersamples of each pixel, with seeded Gaussian noise.
#pragma once

#include "sim/printed_target.h"
#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <vector>

namespace eyeloop::test {

constexpr double kDark = 25.0;
constexpr double kLight = 230.0;
constexpr double kBackground = 128.0;

/// The vision tests' camera: 640x480 images, no distortion, the principal point near the centre.
constexpr int kWidth = 640;
constexpr int kHeight = 480;
inline vision::CameraIntrinsics TestIntrinsics() {
  return vision::MakeIntrinsicsWithoutDistortion(600.0, 602.0, 321.5, 238.7);
}

/// Grey level of the target plane (z = 0 of frame o) at (x, y), metres.
using PlaneTexture = std::function<double(double x, double y)>;

/// Blurs a width x height row-major image by a separable Gaussian of `sigma` px (edges
/// clamped), as a lens would.
inline void GaussianBlur(int width, int height, double sigma, std::vector<double>* values) {
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> kernel(static_cast<size_t>(2 * radius + 1));
  double total = 0.0;
  for (int k = -radius; k <= radius; ++k) {
    total += kernel[static_cast<size_t>(k + radius)] = std::exp(-0.5 * k * k / (sigma * sigma));
  }
  for (double& weight : kernel) weight /= total;
  std::vector<double> pass(values->size());
  for (int direction = 0; direction < 2; ++direction) {
    for (int v = 0; v < height; ++v) {
      for (int u = 0; u < width; ++u) {
        double sum = 0.0;
        for (int k = -radius; k <= radius; ++k) {
          const int uu = direction == 0 ? std::clamp(u + k, 0, width - 1) : u;
          const int vv = direction == 1 ? std::clamp(v + k, 0, height - 1) : v;
          sum += kernel[static_cast<size_t>(k + radius)] *
                 (*values)[static_cast<size_t>(vv) * width + uu];
        }
        pass[static_cast<size_t>(v) * width + u] = sum;
      }
    }
    values->swap(pass);
  }
}

/// The image of plane z = 0 of frame o with pose cMo, `background` where a ray misses the plane,
/// each pixel the mean of supersampling^2 rays, one at a random place in each cell of a
/// supersampling x supersampling grid over the pixel (pixel (u, v) covers
/// [u - 0.5, u + 0.5] x [v - 0.5, v + 0.5]), blurred by a Gaussian of `blur_sigma` px when
/// positive, plus Gaussian noise of `noise_sigma` grey levels.
inline vision::GrayImage RenderPlane(const vision::CameraIntrinsics& intrinsics, int width,
                                     int height, const Eigen::Isometry3d& cMo,
                                     const PlaneTexture& texture, std::mt19937* rng,
                                     double noise_sigma = 2.0, double blur_sigma = 0.0,
                                     int supersampling = 4) {
  const Eigen::Isometry3d oMc = cMo.inverse();
  const Eigen::Vector3d o_camera = oMc.translation();
  vision::GrayImage image;
  image.width = width;
  image.height = height;
  image.name = "synthetic";
  image.pixels.resize(static_cast<size_t>(width) * static_cast<size_t>(height));
  std::vector<double> values(image.pixels.size());
  std::normal_distribution<double> noise(0.0, noise_sigma);
  // Stratified (jittered) samples: a regular grid would quantize the coverage of an
  // axis-aligned edge to 1 / supersampling, moving such edges by up to 1 / (2 supersampling) px.
  std::uniform_real_distribution<double> jitter(0.0, 1.0);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      double sum = 0.0;
      for (int a = 0; a < supersampling; ++a) {
        for (int b = 0; b < supersampling; ++b) {
          const Eigen::Vector2d uv(u - 0.5 + (a + jitter(*rng)) / supersampling,
                                   v - 0.5 + (b + jitter(*rng)) / supersampling);
          const Eigen::Vector2d xy = vision::PixelToNormalized(intrinsics, uv);
          const Eigen::Vector3d o_direction = oMc.linear() * Eigen::Vector3d(xy.x(), xy.y(), 1.0);
          const double t = -o_camera.z() / o_direction.z();
          if (!(t > 0.0) || !std::isfinite(t)) {
            sum += kBackground;
            continue;
          }
          const Eigen::Vector3d o_point = o_camera + t * o_direction;
          sum += texture(o_point.x(), o_point.y());
        }
      }
      values[static_cast<size_t>(v) * width + u] = sum / (supersampling * supersampling);
    }
  }
  if (blur_sigma > 0.0) GaussianBlur(width, height, blur_sigma, &values);
  for (size_t k = 0; k < values.size(); ++k) {
    image.pixels[k] =
        static_cast<std::uint8_t>(std::clamp(std::lround(values[k] + noise(*rng)), 0L, 255L));
  }
  return image;
}

/// The print of `printed` (sim/printed_target.h) in grey levels: kDark ink, kLight paper,
/// kBackground off the page.
inline PlaneTexture TextureOf(const sim::PrintedTarget& printed) {
  const sim::PrintPattern pattern = printed.pattern;
  return [pattern](double x, double y) {
    const sim::Print print = pattern(x, y);
    return print == sim::Print::kInk ? kDark : print == sim::Print::kPaper ? kLight : kBackground;
  };
}

/// The corners of the page of `printed`, in frame o, to check that it lies in the image.
inline std::vector<Eigen::Vector3d> PageOutline(const sim::PrintedTarget& printed) {
  const Eigen::Vector2d low = printed.page.min();
  const Eigen::Vector2d high = printed.page.max();
  return {{low.x(), low.y(), 0},
          {high.x(), low.y(), 0},
          {high.x(), high.y(), 0},
          {low.x(), high.y(), 0}};
}

/// sim::PrintedChessboard: inner corner (i, j) at (i, j) * square, the square beyond corner
/// (0, 0) dark, one light square of margin around the board, `kBackground` beyond.
inline PlaneTexture ChessboardTexture(int cols, int rows, double square) {
  return TextureOf(sim::PrintedChessboard({cols, rows, square}));
}

inline std::vector<Eigen::Vector3d> ChessboardOutline(int cols, int rows, double square) {
  return PageOutline(sim::PrintedChessboard({cols, rows, square}));
}

/// Tag `id` of size `tag_size` (black border edge) centred at (cx, cy) in frame o with x to the
/// right and y up on the printed tag (vision/apriltag_estimator.h), on a light card of
/// `card_cells` extra cells (sim::PrintedAprilTag); `kBackground` beyond. Texture `under` shows
/// elsewhere if given.
inline PlaneTexture AprilTagTexture(int id, double tag_size, double cx = 0.0, double cy = 0.0,
                                    int card_cells = 2, PlaneTexture under = nullptr) {
  const PlaneTexture tag = TextureOf(sim::PrintedAprilTag(id, tag_size, card_cells));
  return [=](double x, double y) {
    const double grey = tag(x - cx, y - cy);
    return grey == kBackground && under ? under(x, y) : grey;
  };
}

/// cMo of a plane target seen with its point `o_centre` (frame o) at `offset` (metres, x and y)
/// from the optical axis and `depth` along it: frame o as `frontal` puts it (identity: x along
/// the image's u, y along v, z away from the camera), turned by `spin` about its z axis, then
/// tilted by `tilt` about a random in-plane axis (TiltAboutRandomInPlaneAxis).
inline Eigen::Isometry3d PlanePose(std::mt19937& rng, const Eigen::Vector3d& o_centre, double depth,
                                   const Eigen::Vector2d& offset, double spin, double tilt,
                                   const Eigen::Matrix3d& frontal = Eigen::Matrix3d::Identity());

/// True when all `o_points` project into the image with `margin_px` to spare.
inline bool AllInImage(const vision::CameraIntrinsics& intrinsics, int width, int height,
                       const Eigen::Isometry3d& cMo, const std::vector<Eigen::Vector3d>& o_points,
                       double margin_px) {
  for (const Eigen::Vector3d& o_p : o_points) {
    const Eigen::Vector2d uv = vision::ProjectToPixel(intrinsics, cMo * o_p);
    if (!(uv.x() >= margin_px && uv.y() >= margin_px && uv.x() <= width - 1 - margin_px &&
          uv.y() <= height - 1 - margin_px)) {
      return false;
    }
  }
  return true;
}

/// A rotation about a uniformly random axis in the plane z = 0 by `tilt` rad.
inline Eigen::Matrix3d TiltAboutRandomInPlaneAxis(std::mt19937& rng, double tilt) {
  std::uniform_real_distribution<double> azimuth(-M_PI, M_PI);
  const double phi = azimuth(rng);
  return Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0))
      .toRotationMatrix();
}

inline Eigen::Isometry3d PlanePose(std::mt19937& rng, const Eigen::Vector3d& o_centre, double depth,
                                   const Eigen::Vector2d& offset, double spin, double tilt,
                                   const Eigen::Matrix3d& frontal) {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = frontal * Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                 TiltAboutRandomInPlaneAxis(rng, tilt);
  cMo.translation() = Eigen::Vector3d(offset.x(), offset.y(), depth) - cMo.linear() * o_centre;
  return cMo;
}

}  // namespace eyeloop::test
