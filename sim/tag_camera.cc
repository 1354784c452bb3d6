#include "sim/tag_camera.h"

#include "calib/input_error.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/robot/vpImageSimulator.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

namespace eyeloop::sim {
namespace {

// Texels per tag cell: 100 keeps the texture's sampling error (a texel is tag_size / 800) far
// below what the pose estimator can see.
constexpr int kTexelsPerCell = 100;

void Require(bool condition, const std::string& message) {
  if (!condition) throw InputError("TagCameraOptions: " + message);
}

bool IsGreyLevel(double value) { return std::isfinite(value) && value >= 0.0 && value <= 255.0; }

}  // namespace

struct TagCamera::Renderer {
  vpImageSimulator simulator;
  int total_width_cells = 0;
  int width_at_border_cells = 0;
};

TagCamera::TagCamera(const TagCameraOptions& options)
    : options_(options), renderer_(std::make_unique<Renderer>()), rng_(options.seed) {
  Require(options.width > 0 && options.height > 0, "width and height must be > 0");
  Require(std::isfinite(options.px) && std::isfinite(options.py) && options.px > 0.0 &&
              options.py > 0.0,
          "px and py must be finite and > 0");
  Require(std::isfinite(options.u0) && std::isfinite(options.v0), "u0 and v0 must be finite");
  Require(options.tag_id >= 0 && options.tag_id <= 586,
          "tag_id " + std::to_string(options.tag_id) + " is not in 0..586 (AprilTag 36h11)");
  Require(std::isfinite(options.tag_size_m) && options.tag_size_m > 0.0,
          "tag_size_m must be finite and > 0");
  Require(std::isfinite(options.noise_grey_levels) && options.noise_grey_levels >= 0.0,
          "noise_grey_levels must be finite and >= 0");
  Require(IsGreyLevel(options.background_grey_level) && IsGreyLevel(options.dark_grey_level) &&
              IsGreyLevel(options.light_grey_level),
          "grey levels must be in 0..255");
  Require(options.samples_per_pixel >= 1 && options.samples_per_pixel <= 256,
          "samples_per_pixel must be in 1..256");

  apriltag_family_t* family = tag36h11_create();
  image_u8_t* tag = apriltag_to_image(family, options.tag_id);
  renderer_->total_width_cells = family->total_width;
  renderer_->width_at_border_cells = family->width_at_border;
  const int cells = family->total_width;
  const auto dark = static_cast<unsigned char>(std::lround(options.dark_grey_level));
  const auto light = static_cast<unsigned char>(std::lround(options.light_grey_level));
  // vpImageSimulator (SIMPLE) shows texel floor(s (n - 1)) at the fraction s in (0, 1) of the
  // card, so texels 0 .. n - 2 span the card: one texel more than the cells need keeps every
  // cell exactly 1 / cells of the card wide (the last row and column are never shown).
  const int texels = cells * kTexelsPerCell + 1;
  vpImage<unsigned char> texture(static_cast<unsigned>(texels), static_cast<unsigned>(texels));
  for (int row = 0; row < texels; ++row) {
    for (int column = 0; column < texels; ++column) {
      const int cell_row = std::min(row / kTexelsPerCell, cells - 1);
      const int cell_column = std::min(column / kTexelsPerCell, cells - 1);
      texture[static_cast<unsigned>(row)][static_cast<unsigned>(column)] =
          tag->buf[cell_row * tag->stride + cell_column] > 127 ? light : dark;
    }
  }
  image_u8_destroy(tag);
  tag36h11_destroy(family);

  // The card's corners in frame o (y up on the printed tag, texture row 0 at the top), in
  // vpImageSimulator's order: texture top-left, top-right, bottom-right, bottom-left.
  const double half =
      0.5 * options.tag_size_m * renderer_->total_width_cells / renderer_->width_at_border_cells;
  const double corners[4][2] = {{-half, half}, {half, half}, {half, -half}, {-half, -half}};
  vpColVector o_corners[4];
  for (int k = 0; k < 4; ++k) {
    o_corners[k].resize(3);
    o_corners[k][0] = corners[k][0];
    o_corners[k][1] = corners[k][1];
    o_corners[k][2] = 0.0;
  }
  renderer_->simulator.setInterpolationType(vpImageSimulator::SIMPLE);
  renderer_->simulator.init(texture, o_corners);
}

TagCamera::~TagCamera() = default;

vision::GrayImage TagCamera::Render(const Eigen::Isometry3d& cMo) {
  if (!cMo.matrix().allFinite()) throw InputError("TagCamera::Render: cMo is not finite");
  const int width = options_.width;
  const int height = options_.height;

  // The card's corners in front of the camera? vpImageSimulator clips a card partly behind
  // the camera; one wholly behind it is not drawn at all.
  const double half =
      0.5 * options_.tag_size_m * renderer_->total_width_cells / renderer_->width_at_border_cells;
  bool any_in_front = false;
  for (const double x : {-half, half}) {
    for (const double y : {-half, half}) {
      any_in_front = any_in_front || (cMo * Eigen::Vector3d(x, y, 0.0)).z() > 0.0;
    }
  }

  // Antialiasing: each pixel is the mean of `samples_per_pixel` rays, each pass of
  // vpImageSimulator shifting the principal point so that pixel (u, v) shows the ray through
  // (u + du, v + dv). The offsets form a rank-1 lattice, du_k = (k + 0.5) / n and
  // dv_k = ((k * stride) mod n + 0.5) / n, minus 0.5: all n columns and all n rows distinct, so
  // an edge aligned with the pixel grid is placed to 1 / (2 n) px, not 1 / (2 sqrt(n)) px as with
  // a regular sqrt(n) x sqrt(n) grid (a frontal tag 0.3 m away then reads 0.2 % too small).
  const int samples = options_.samples_per_pixel;
  int stride = 1;
  for (int candidate = static_cast<int>(std::lround(0.618 * samples)); candidate > 1; --candidate) {
    if (std::gcd(candidate, samples) == 1) {
      stride = candidate;
      break;
    }
  }
  const auto background = static_cast<unsigned char>(std::lround(options_.background_grey_level));
  std::vector<int> sums(static_cast<size_t>(width) * static_cast<size_t>(height),
                        any_in_front ? 0 : background * samples);
  if (any_in_front) {
    vpHomogeneousMatrix cMo_visp;
    for (unsigned i = 0; i < 4; ++i) {
      for (unsigned j = 0; j < 4; ++j) cMo_visp[i][j] = cMo.matrix()(i, j);
    }
    renderer_->simulator.setCameraPosition(cMo_visp);
    vpImage<unsigned char> pass(static_cast<unsigned>(height), static_cast<unsigned>(width));
    for (int k = 0; k < samples; ++k) {
      const double du = (k + 0.5) / samples - 0.5;
      const double dv = ((k * stride) % samples + 0.5) / samples - 0.5;
      const vpCameraParameters shifted(options_.px, options_.py, options_.u0 - du,
                                       options_.v0 - dv);
      pass = background;
      renderer_->simulator.getImage(pass, shifted);
      const unsigned char* bitmap = pass.bitmap;
      for (size_t i = 0; i < sums.size(); ++i) sums[i] += bitmap[i];
    }
  }

  vision::GrayImage image;
  image.width = width;
  image.height = height;
  image.name = "tag_camera";
  image.pixels.resize(sums.size());
  std::normal_distribution<double> noise(0.0, 1.0);
  for (size_t i = 0; i < sums.size(); ++i) {
    const double value =
        static_cast<double>(sums[i]) / samples + options_.noise_grey_levels * noise(rng_);
    image.pixels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
  }
  return image;
}

}  // namespace eyeloop::sim
