#include "sim/target_camera.h"

#include "core/input_error.h"
#include "sim/pixel_lattice.h"

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/robot/vpImageSimulator.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace eyeloop::sim {
namespace {

// The widest texture, texels: 16 MB at most.
constexpr double kMaxTexels = 4096.0;

void Require(bool condition, const std::string& message) {
  if (!condition) throw InputError("TargetCameraOptions: " + message);
}

bool IsGreyLevel(double value) { return std::isfinite(value) && value >= 0.0 && value <= 255.0; }

// The pixel noise's standard normal samples, by inverse transform sampling from a table (see
// TargetCameraOptions::noise_grey_levels). Drawing them with std::normal_distribution took 13 ms
// per 640 x 480 image here, more than half of a 16-ray render, and was done even at noise 0;
// the table takes 1 ms (bench/loop_latency_benchmark.cc, docs/benchmarks/servo_loop.md).
class StandardNormalTable {
 public:
  static constexpr int kIndexBits = 16;
  static constexpr std::uint32_t kSize = std::uint32_t{1} << kIndexBits;

  // Built once per process (thread-safe: C++11 static initialization), read-only afterwards.
  static const StandardNormalTable& Get() {
    static const StandardNormalTable table;
    return table;
  }

  // The sample of the bin `index` (< kSize): the median of the bin, or, in the two outermost
  // bins, an exact draw from the normal's tail beyond them, with uniforms from `rng`.
  double Sample(std::uint32_t index, std::mt19937& rng) const {
    if (index == 0) return -Tail(rng);
    if (index == kSize - 1) return Tail(rng);
    return quantiles_[index];
  }

 private:
  StandardNormalTable() : quantiles_(kSize) {
    for (std::uint32_t i = 0; i < kSize; ++i) {
      quantiles_[i] = static_cast<float>(Quantile((i + 0.5) / kSize));
    }
    tail_start_ = -Quantile(1.0 / kSize);
  }

  // The standard normal's quantile: Acklam's rational approximation (relative error 1.2e-9),
  // then one Halley step on the exact CDF, 0.5 erfc(-x / sqrt(2)), to full double precision.
  static double Quantile(double p) {
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                               -2.759285104469687e+02, 1.383577518672690e+02,
                               -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                               -1.556989798598866e+02, 6.680131188771972e+01,
                               -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                               -2.400758277161838e+00, -2.549732539343734e+00,
                               4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                               3.754408661907416e+00};
    const auto tail = [&](double q) {  // q = sqrt(-2 log(min(p, 1 - p)))
      return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
             ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    };
    constexpr double kLow = 0.02425;
    double x = 0.0;
    if (p < kLow) {
      x = tail(std::sqrt(-2.0 * std::log(p)));
    } else if (p > 1.0 - kLow) {
      x = -tail(std::sqrt(-2.0 * std::log(1.0 - p)));
    } else {
      const double q = p - 0.5;
      const double r = q * q;
      x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
          (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
    }
    const double error = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
    const double u = error * std::sqrt(2.0 * M_PI) * std::exp(0.5 * x * x);
    return x - u / (1.0 + 0.5 * x * u);
  }

  // A standard normal sample conditioned on exceeding tail_start_: Marsaglia's tail method
  // (Marsaglia 1964, as in the ziggurat's tail), uniforms in (0, 1) from 32-bit draws.
  double Tail(std::mt19937& rng) const {
    const auto uniform = [&rng]() { return (static_cast<double>(rng()) + 0.5) / 4294967296.0; };
    for (;;) {
      const double x = -std::log(uniform()) / tail_start_;
      const double y = -std::log(uniform());
      if (2.0 * y >= x * x) return tail_start_ + x;
    }
  }

  std::vector<float> quantiles_;
  double tail_start_ = 0.0;
};

std::uint8_t ToGreyLevel(double value) {
  if (!(value > 0.0)) return 0;
  if (value >= 255.0) return 255;
  return static_cast<std::uint8_t>(value + 0.5);
}

}  // namespace

struct TargetCamera::Renderer {
  vpImageSimulator simulator;
  // The print's texture: `columns` x `rows` texels of `texel` metres, row-major, row 0 at the top
  // (largest y of frame o), from `corner` = (x, y) of the texture's bottom-left corner in frame o.
  int columns = 0;
  int rows = 0;
  double texel = 0.0;
  Eigen::Vector2d corner = Eigen::Vector2d::Zero();
  std::vector<std::uint8_t> texels;
  // For a distorted lens: the undistorted ray (x, y) of each ray of each pixel, pass by pass
  // (NaN: no ray).
  std::vector<Eigen::Vector2f> rays;

  // The texture's corners in frame o, in vpImageSimulator's order: texture top-left, top-right,
  // bottom-right, bottom-left.
  std::vector<Eigen::Vector3d> Corners() const {
    const double x0 = corner.x(), y0 = corner.y();
    const double x1 = x0 + columns * texel, y1 = y0 + rows * texel;
    return {{x0, y1, 0.0}, {x1, y1, 0.0}, {x1, y0, 0.0}, {x0, y0, 0.0}};
  }

  // Adds to `sums` (one per pixel) the grey level each ray of each pass meets: the texel where
  // the ray meets the target's plane in front of the camera, else the background.
  void CastRays(const Eigen::Isometry3d& cMo, int background, int pixel_count,
                std::vector<int>* sums) const {
    // A ray c_p = lambda (x, y, 1) meets the target's plane n . c_p = n . c_t at
    // lambda = (n . c_t) / (n . d), and there o_p = oRc (lambda d - c_t).
    const Eigen::Matrix3d oRc = cMo.linear().transpose();
    const Eigen::Vector3d n = cMo.linear().col(2);
    const Eigen::Vector3d c_t = cMo.translation();
    const double n_t = n.dot(c_t);
    const Eigen::Vector3d o_t = oRc * c_t;
    const double texels_per_m = 1.0 / texel;
    const double top = corner.y() + rows * texel;
    for (size_t k = 0; k < rays.size(); ++k) {
      const Eigen::Vector2f& ray = rays[k];
      int grey = background;
      const Eigen::Vector3d d(ray.x(), ray.y(), 1.0);
      const double n_d = n.dot(d);
      const double lambda = n_t / n_d;
      if (std::isfinite(lambda) && lambda > 0.0) {
        const Eigen::Vector3d o_p = lambda * (oRc * d) - o_t;
        const double column = (o_p.x() - corner.x()) * texels_per_m;
        const double row = (top - o_p.y()) * texels_per_m;
        if (column >= 0.0 && column < columns && row >= 0.0 && row < rows) {
          grey = texels[static_cast<size_t>(row) * static_cast<size_t>(columns) +
                        static_cast<size_t>(column)];
        }
      }
      (*sums)[k % static_cast<size_t>(pixel_count)] += grey;
    }
  }
};

namespace {

// The rays of every pixel (u + du, v + dv) of every pass, undistorted once. Each pixel's centre
// is undistorted by vision::Undistort (with its checks); each ray of the pixel then takes two
// Newton steps from the centre's ray (a pixel away at most: the steps reach 1e-12), checked, and
// vision::Undistort again where they fall short. 16 full inversions per pixel took 6 s here.
std::vector<Eigen::Vector2f> PixelRays(const TargetCameraOptions& options,
                                       const std::vector<PixelOffset>& offsets) {
  const auto distorted_at = [&](double u, double v) {
    return Eigen::Vector2d((u - options.u0) / options.px, (v - options.v0) / options.py);
  };
  const size_t pixels = static_cast<size_t>(options.width) * static_cast<size_t>(options.height);
  std::vector<Eigen::Vector2d> centres;
  centres.reserve(pixels);
  for (int v = 0; v < options.height; ++v) {
    for (int u = 0; u < options.width; ++u) {
      centres.push_back(vision::Undistort(options.distortion, distorted_at(u, v)));
    }
  }
  std::vector<Eigen::Vector2f> rays;
  rays.reserve(offsets.size() * pixels);
  for (const PixelOffset& offset : offsets) {
    for (size_t i = 0; i < pixels; ++i) {
      const int u = static_cast<int>(i % static_cast<size_t>(options.width));
      const int v = static_cast<int>(i / static_cast<size_t>(options.width));
      const Eigen::Vector2d target = distorted_at(u + offset.du, v + offset.dv);
      Eigen::Vector2d ray = centres[i];
      for (int step = 0; step < 2 && ray.allFinite(); ++step) {
        ray -= vision::DistortJacobian(options.distortion, ray).inverse() *
               (vision::Distort(options.distortion, ray) - target);
      }
      if (!ray.allFinite() ||
          !((vision::Distort(options.distortion, ray) - target).norm() <= 1e-12)) {
        ray = vision::Undistort(options.distortion, target);
      }
      rays.push_back(ray.cast<float>());
    }
  }
  return rays;
}

}  // namespace

TargetCamera::TargetCamera(const TargetCameraOptions& options)
    : options_(options), renderer_(std::make_unique<Renderer>()), rng_(options.seed) {
  Require(options.width > 0 && options.height > 0, "width and height must be > 0");
  Require(std::isfinite(options.px) && std::isfinite(options.py) && options.px > 0.0 &&
              options.py > 0.0,
          "px and py must be finite and > 0");
  Require(std::isfinite(options.u0) && std::isfinite(options.v0), "u0 and v0 must be finite");
  if (!options.target) {
    Require(options.tag_id >= 0 && options.tag_id <= 586,
            "tag_id " + std::to_string(options.tag_id) + " is not in 0..586 (AprilTag 36h11)");
    Require(std::isfinite(options.tag_size_m) && options.tag_size_m > 0.0,
            "tag_size_m must be finite and > 0");
  } else {
    Require(options.target->pattern && !options.target->page.isEmpty() &&
                options.target->page.sizes().allFinite() && options.target->detail_m > 0.0,
            "the target needs a pattern, a page and a detail size > 0");
  }
  Require(std::isfinite(options.noise_grey_levels) && options.noise_grey_levels >= 0.0,
          "noise_grey_levels must be finite and >= 0");
  Require(IsGreyLevel(options.background_grey_level) && IsGreyLevel(options.dark_grey_level) &&
              IsGreyLevel(options.light_grey_level),
          "grey levels must be in 0..255");
  Require(options.samples_per_pixel >= 1 && options.samples_per_pixel <= 256,
          "samples_per_pixel must be in 1..256");
  for (const double coefficient : options.distortion.coefficients) {
    Require(std::isfinite(coefficient), "distortion coefficients must be finite");
  }

  const PrintedTarget printed =
      options.target ? *options.target : PrintedAprilTag(options.tag_id, options.tag_size_m);
  Renderer& r = *renderer_;
  const Eigen::Vector2d page = printed.page.sizes();
  // A whole number of detail_m, so that the edges on multiples of it stay on texel edges.
  r.texel =
      printed.detail_m * std::max(1.0, std::ceil(page.maxCoeff() / kMaxTexels / printed.detail_m));
  r.columns = std::max(1, static_cast<int>(std::ceil(page.x() / r.texel - 1e-9)));
  r.rows = std::max(1, static_cast<int>(std::ceil(page.y() / r.texel - 1e-9)));
  r.corner = printed.page.min();
  const auto background = static_cast<std::uint8_t>(std::lround(options.background_grey_level));
  const auto dark = static_cast<std::uint8_t>(std::lround(options.dark_grey_level));
  const auto light = static_cast<std::uint8_t>(std::lround(options.light_grey_level));
  r.texels.resize(static_cast<size_t>(r.columns) * static_cast<size_t>(r.rows));
  const double top = r.corner.y() + r.rows * r.texel;
  for (int row = 0; row < r.rows; ++row) {
    for (int column = 0; column < r.columns; ++column) {
      const Print print =
          printed.pattern(r.corner.x() + (column + 0.5) * r.texel, top - (row + 0.5) * r.texel);
      r.texels[static_cast<size_t>(row) * static_cast<size_t>(r.columns) +
               static_cast<size_t>(column)] = print == Print::kInk     ? dark
                                              : print == Print::kPaper ? light
                                                                       : background;
    }
  }
  if (vision::Distorts(options.distortion)) {
    r.rays = PixelRays(options, RankOneLattice(options.samples_per_pixel));
  }

  // vpImageSimulator (SIMPLE) shows texel floor(s (n - 1)) at the fraction s in (0, 1) of the
  // texture, so texels 0 .. n - 2 span it: one texel more in each direction keeps every texel
  // exactly `texel` wide (the last row and column, copies, are never shown). It draws a texture
  // only from the side its corners turn anticlockwise on: a target whose frame o has z into the
  // print (OpenCV's boards) gets its texture upside down, its corners from the bottom.
  const bool z_into_print = printed.pMo.linear()(2, 2) < 0.0;
  vpImage<unsigned char> texture(static_cast<unsigned>(r.rows + 1),
                                 static_cast<unsigned>(r.columns + 1));
  for (int row = 0; row <= r.rows; ++row) {
    const int from = std::min(z_into_print ? r.rows - 1 - row : row, r.rows - 1);
    for (int column = 0; column <= r.columns; ++column) {
      texture[static_cast<unsigned>(row)][static_cast<unsigned>(column)] =
          r.texels[static_cast<size_t>(std::max(from, 0)) * static_cast<size_t>(r.columns) +
                   static_cast<size_t>(std::min(column, r.columns - 1))];
    }
  }
  std::vector<Eigen::Vector3d> corners = r.Corners();
  if (z_into_print) corners = {corners[3], corners[2], corners[1], corners[0]};
  vpColVector o_corners[4];
  for (int k = 0; k < 4; ++k) {
    o_corners[k].resize(3);
    for (unsigned i = 0; i < 3; ++i) o_corners[k][i] = corners[static_cast<size_t>(k)][i];
  }
  r.simulator.setInterpolationType(vpImageSimulator::SIMPLE);
  r.simulator.init(texture, o_corners);
}

TargetCamera::~TargetCamera() = default;

vision::GrayImage TargetCamera::Render(const Eigen::Isometry3d& cMo) {
  if (!cMo.matrix().allFinite()) throw InputError("TargetCamera::Render: cMo is not finite");
  const int width = options_.width;
  const int height = options_.height;

  // The texture's corners in front of the camera? vpImageSimulator clips a texture partly
  // behind the camera; one wholly behind it is not drawn at all.
  bool any_in_front = false;
  for (const Eigen::Vector3d& corner : renderer_->Corners()) {
    any_in_front = any_in_front || (cMo * corner).z() > 0.0;
  }

  // Antialiasing: each pixel is the mean of `samples_per_pixel` rays, each pass of
  // vpImageSimulator shifting the principal point so that pixel (u, v) shows the ray through
  // (u + du, v + dv). The offsets form a rank-1 lattice (sim/pixel_lattice.h): with a regular
  // sqrt(n) x sqrt(n) grid instead, a frontal tag 0.3 m away reads 0.2 % too small.
  const int samples = options_.samples_per_pixel;
  const std::vector<PixelOffset> offsets = RankOneLattice(samples);
  const auto background = static_cast<unsigned char>(std::lround(options_.background_grey_level));
  std::vector<int> sums(static_cast<size_t>(width) * static_cast<size_t>(height),
                        any_in_front ? 0 : background * samples);
  if (any_in_front && !renderer_->rays.empty()) {
    renderer_->CastRays(cMo, background, width * height, &sums);
  } else if (any_in_front) {
    vpHomogeneousMatrix cMo_visp;
    for (unsigned i = 0; i < 4; ++i) {
      for (unsigned j = 0; j < 4; ++j) cMo_visp[i][j] = cMo.matrix()(i, j);
    }
    renderer_->simulator.setCameraPosition(cMo_visp);
    vpImage<unsigned char> pass(static_cast<unsigned>(height), static_cast<unsigned>(width));
    for (const PixelOffset& offset : offsets) {
      const vpCameraParameters shifted(options_.px, options_.py, options_.u0 - offset.du,
                                       options_.v0 - offset.dv);
      pass = background;
      renderer_->simulator.getImage(pass, shifted);
      const unsigned char* bitmap = pass.bitmap;
      for (size_t i = 0; i < sums.size(); ++i) sums[i] += bitmap[i];
    }
  }

  vision::GrayImage image;
  image.width = width;
  image.height = height;
  image.name = "target_camera";
  image.pixels.resize(sums.size());
  const double sigma = options_.noise_grey_levels;
  if (sigma == 0.0) {
    // The mean of the rays rounded half up, in integers (sums are >= 0): what lround of the
    // quotient gives, without drawing noise.
    for (size_t i = 0; i < sums.size(); ++i) {
      image.pixels[i] = static_cast<std::uint8_t>((2 * sums[i] + samples) / (2 * samples));
    }
    return image;
  }
  // Each 32-bit draw of the generator indexes the noise table twice, 16 bits each (a tail bin
  // draws more).
  const StandardNormalTable& table = StandardNormalTable::Get();
  constexpr std::uint32_t kIndexMask = StandardNormalTable::kSize - 1;
  const double inverse_samples = 1.0 / samples;
  const auto noisy = [&](size_t i, std::uint32_t index) {
    const double mean = static_cast<double>(sums[i]) * inverse_samples;
    image.pixels[i] = ToGreyLevel(mean + sigma * table.Sample(index, rng_));
  };
  size_t i = 0;
  for (; i + 1 < sums.size(); i += 2) {
    const std::uint32_t bits = rng_();
    noisy(i, bits & kIndexMask);
    noisy(i + 1, bits >> 16);
  }
  if (i < sums.size()) noisy(i, rng_() & kIndexMask);
  return image;
}

vision::CameraIntrinsics CameraIntrinsicsOf(const TargetCameraOptions& options) {
  vision::CameraIntrinsics intrinsics;
  intrinsics.px = options.px;
  intrinsics.py = options.py;
  intrinsics.u0 = options.u0;
  intrinsics.v0 = options.v0;
  intrinsics.distortion = options.distortion;
  intrinsics.image_width = static_cast<unsigned>(options.width);
  intrinsics.image_height = static_cast<unsigned>(options.height);
  return intrinsics;
}

TargetCameraOptions WithIntrinsics(TargetCameraOptions options,
                                   const vision::CameraIntrinsics& intrinsics) {
  options.px = intrinsics.px;
  options.py = intrinsics.py;
  options.u0 = intrinsics.u0;
  options.v0 = intrinsics.v0;
  options.distortion = intrinsics.distortion;
  if (intrinsics.image_width > 0) {
    options.width = static_cast<int>(intrinsics.image_width);
    options.height = static_cast<int>(intrinsics.image_height);
  }
  return options;
}

}  // namespace eyeloop::sim
