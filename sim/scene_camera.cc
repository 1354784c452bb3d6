#include "sim/scene_camera.h"

#include "core/input_error.h"
#include "core/units.h"
#include "sim/pixel_lattice.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace eyeloop::sim {
namespace {

// More shapes than this (28 bytes each, plus their grid entries) is a mistake in the options.
constexpr double kMaxShapes = 5e6;
// Rays meet patches only this far in front of their origin, so that a camera lying in a
// patch's plane does not see the patch at distance 0.
constexpr double kMinDistance = 1e-9;

bool IsGreyLevel(double value) { return std::isfinite(value) && value >= 0.0 && value <= 255.0; }

// A uniform sample in (0, 1) from one 32-bit draw: std::uniform_real_distribution's output is
// not specified by the standard, this is, so textures are the same with any standard library.
double Uniform(std::mt19937& rng) { return (static_cast<double>(rng()) + 0.5) / 4294967296.0; }

// One flat-grey shape of a texture, in the patch's plane (metres): a rectangle or an ellipse
// centred at (cx, cy), its local axes turned by an angle with cosine cos_a and sine sin_a, with
// half extents 1 / inverse_half_x and 1 / inverse_half_y along them. Floats: patch coordinates
// are below a metre, so positions are exact to 1e-7 m, and a texture is half the memory.
struct Shape {
  float cx, cy, cos_a, sin_a, inverse_half_x, inverse_half_y;
  bool is_ellipse;
  std::uint8_t grey;

  bool Contains(float x, float y) const {
    const float dx = x - cx;
    const float dy = y - cy;
    const float a = (cos_a * dx + sin_a * dy) * inverse_half_x;
    const float b = (cos_a * dy - sin_a * dx) * inverse_half_y;
    return is_ellipse ? a * a + b * b <= 1.0f : std::abs(a) <= 1.0f && std::abs(b) <= 1.0f;
  }
};

// The texture of one patch: its shapes, and a uniform grid over the patch listing, for each
// cell, the shapes that overlap it, topmost first (compressed rows: the shapes of cell i are
// cell_shapes[cell_start[i] .. cell_start[i + 1])). A point's grey level is that of the first
// listed shape of its cell that contains it: with cells twice the smallest shape size a cell
// lists about 10 shapes and the first that contains the point comes after about 3 of them.
struct PatchTexture {
  double half_width = 0.0;
  double half_height = 0.0;
  double inverse_cell = 0.0;
  int columns = 0;
  int rows = 0;
  std::uint8_t uncovered_grey = 128;
  std::vector<Shape> shapes;
  std::vector<std::uint32_t> cell_start;
  std::vector<std::uint32_t> cell_shapes;
  // A chessboard (ScenePatch::chessboard_square_m > 0) instead of shapes.
  double chessboard_inverse_square = 0.0;
  std::uint8_t dark_grey = 0;
  std::uint8_t light_grey = 255;

  double Grey(double x, double y) const {
    if (chessboard_inverse_square > 0.0) {
      const long long column =
          static_cast<long long>(std::floor((x + half_width) * chessboard_inverse_square));
      const long long row =
          static_cast<long long>(std::floor((y + half_height) * chessboard_inverse_square));
      return ((column + row) & 1) == 0 ? dark_grey : light_grey;
    }
    const int column =
        std::clamp(static_cast<int>(std::floor((x + half_width) * inverse_cell)), 0, columns - 1);
    const int row =
        std::clamp(static_cast<int>(std::floor((y + half_height) * inverse_cell)), 0, rows - 1);
    const size_t cell = static_cast<size_t>(row) * static_cast<size_t>(columns) + column;
    const float xf = static_cast<float>(x);
    const float yf = static_cast<float>(y);
    for (std::uint32_t k = cell_start[cell]; k < cell_start[cell + 1]; ++k) {
      const Shape& shape = shapes[cell_shapes[k]];
      if (shape.Contains(xf, yf)) return shape.grey;
    }
    return uncovered_grey;
  }
};

// The mean of size^2 for sizes of density proportional to size^-3 on [smallest, largest].
double MeanSquaredSize(double smallest, double largest) {
  if (largest <= smallest * (1.0 + 1e-12)) return smallest * smallest;
  return std::log(largest / smallest) /
         (0.5 * (1.0 / (smallest * smallest) - 1.0 / (largest * largest)));
}

// Shapes are half rectangles (area size^2) and half ellipses (area pi / 4 size^2).
double MeanShapeArea(const SceneOptions& options) {
  return 0.5 * (1.0 + 0.25 * M_PI) *
         MeanSquaredSize(options.smallest_feature_m, options.largest_feature_m);
}

// The area over which a patch's shape centres are drawn: the patch grown by half the largest
// shape on each side, so that the texture near the edges is as dense as in the middle.
double CentreArea(const ScenePatch& patch, double largest) {
  return (patch.width_m + largest) * (patch.height_m + largest);
}

PatchTexture MakeTexture(const ScenePatch& patch, const SceneOptions& options) {
  PatchTexture texture;
  texture.half_width = 0.5 * patch.width_m;
  texture.half_height = 0.5 * patch.height_m;
  texture.uncovered_grey = static_cast<std::uint8_t>(
      std::lround(0.5 * (options.dark_grey_level + options.light_grey_level)));
  if (patch.chessboard_square_m > 0.0) {
    texture.chessboard_inverse_square = 1.0 / patch.chessboard_square_m;
    texture.dark_grey = static_cast<std::uint8_t>(std::lround(options.dark_grey_level));
    texture.light_grey = static_cast<std::uint8_t>(std::lround(options.light_grey_level));
    return texture;
  }
  const double smallest = options.smallest_feature_m;
  const double largest = options.largest_feature_m;
  const double cell = 2.0 * smallest;
  texture.inverse_cell = 1.0 / cell;
  texture.columns = std::max(1, static_cast<int>(std::ceil(patch.width_m / cell)));
  texture.rows = std::max(1, static_cast<int>(std::ceil(patch.height_m / cell)));

  std::mt19937 rng(patch.texture_seed);
  const double margin = 0.5 * largest;
  const double area_to_cover = options.coverage * CentreArea(patch, largest);
  const double inverse_smallest_squared = 1.0 / (smallest * smallest);
  const double inverse_range = inverse_smallest_squared - 1.0 / (largest * largest);
  const double log_aspect_limit = std::log(2.5);
  const int dark = static_cast<int>(std::lround(options.dark_grey_level));
  const int light = static_cast<int>(std::lround(options.light_grey_level));
  texture.shapes.reserve(static_cast<size_t>(area_to_cover / MeanShapeArea(options) * 1.05) + 16);
  double area = 0.0;
  while (area < area_to_cover) {
    // Inverse transform sampling of the size density, proportional to size^-3.
    const double size = 1.0 / std::sqrt(inverse_smallest_squared - Uniform(rng) * inverse_range);
    const double aspect = std::exp(log_aspect_limit * (2.0 * Uniform(rng) - 1.0));
    const double half_x = 0.5 * size * std::sqrt(aspect);
    const double half_y = 0.5 * size / std::sqrt(aspect);
    const double angle = M_PI * Uniform(rng);
    Shape shape;
    shape.cx =
        static_cast<float>(-texture.half_width - margin + (patch.width_m + largest) * Uniform(rng));
    shape.cy = static_cast<float>(-texture.half_height - margin +
                                  (patch.height_m + largest) * Uniform(rng));
    shape.cos_a = static_cast<float>(std::cos(angle));
    shape.sin_a = static_cast<float>(std::sin(angle));
    shape.inverse_half_x = static_cast<float>(1.0 / half_x);
    shape.inverse_half_y = static_cast<float>(1.0 / half_y);
    shape.is_ellipse = (rng() & 1u) != 0;
    shape.grey = static_cast<std::uint8_t>(
        std::min(light, dark + static_cast<int>(Uniform(rng) * (light - dark + 1))));
    texture.shapes.push_back(shape);
    area += (shape.is_ellipse ? 0.25 * M_PI : 1.0) * size * size;
  }

  const auto cell_of = [&](double value, double half, int count) {
    return std::clamp(static_cast<int>(std::floor((value + half) * texture.inverse_cell)), 0,
                      count - 1);
  };

  // The grid cells each shape's axis-aligned bounding box overlaps, counted then filled, the
  // shapes taken from the last drawn (topmost) to the first.
  const size_t cells = static_cast<size_t>(texture.columns) * static_cast<size_t>(texture.rows);
  struct CellRange {
    int column_begin, column_end, row_begin, row_end;
  };
  std::vector<CellRange> ranges(texture.shapes.size());
  std::vector<std::uint32_t> counts(cells + 1, 0);
  for (size_t k = 0; k < texture.shapes.size(); ++k) {
    const Shape& shape = texture.shapes[k];
    const double c = std::abs(shape.cos_a);
    const double s = std::abs(shape.sin_a);
    const double hx = 1.0 / shape.inverse_half_x;
    const double hy = 1.0 / shape.inverse_half_y;
    const double extent_x = shape.is_ellipse ? std::hypot(c * hx, s * hy) : c * hx + s * hy;
    const double extent_y = shape.is_ellipse ? std::hypot(s * hx, c * hy) : s * hx + c * hy;
    CellRange& range = ranges[k];
    range.column_begin = cell_of(shape.cx - extent_x, texture.half_width, texture.columns);
    range.column_end = cell_of(shape.cx + extent_x, texture.half_width, texture.columns) + 1;
    range.row_begin = cell_of(shape.cy - extent_y, texture.half_height, texture.rows);
    range.row_end = cell_of(shape.cy + extent_y, texture.half_height, texture.rows) + 1;
    // A shape wholly beyond one edge lands in the clamped edge cells only, where it is never
    // seen inside the patch but harmless.
    for (int row = range.row_begin; row < range.row_end; ++row) {
      for (int column = range.column_begin; column < range.column_end; ++column) {
        ++counts[static_cast<size_t>(row) * texture.columns + column + 1];
      }
    }
  }
  std::partial_sum(counts.begin(), counts.end(), counts.begin());
  texture.cell_start = counts;
  texture.cell_shapes.resize(texture.cell_start.back());
  std::vector<std::uint32_t> next(texture.cell_start.begin(), texture.cell_start.end() - 1);
  for (size_t k = texture.shapes.size(); k-- > 0;) {
    const CellRange& range = ranges[k];
    for (int row = range.row_begin; row < range.row_end; ++row) {
      for (int column = range.column_begin; column < range.column_end; ++column) {
        texture.cell_shapes[next[static_cast<size_t>(row) * texture.columns + column]++] =
            static_cast<std::uint32_t>(k);
      }
    }
  }
  return texture;
}

void RequireScene(bool condition, const std::string& message) {
  if (!condition) throw InputError("SceneOptions: " + message);
}

void ValidateScene(const SceneOptions& options) {
  RequireScene(!options.patches.empty(), "patches must not be empty");
  RequireScene(std::isfinite(options.smallest_feature_m) && options.smallest_feature_m > 0.0,
               "smallest_feature_m must be > 0 and finite");
  RequireScene(std::isfinite(options.largest_feature_m) &&
                   options.largest_feature_m >= options.smallest_feature_m,
               "largest_feature_m must be finite and >= smallest_feature_m");
  RequireScene(
      std::isfinite(options.coverage) && options.coverage >= 0.5 && options.coverage <= 20.0,
      "coverage must be in 0.5..20");
  RequireScene(IsGreyLevel(options.dark_grey_level), "dark_grey_level must be in 0..255");
  RequireScene(
      IsGreyLevel(options.light_grey_level) && options.light_grey_level >= options.dark_grey_level,
      "light_grey_level must be in 0..255 and >= dark_grey_level");
  double shapes = 0.0;
  for (size_t k = 0; k < options.patches.size(); ++k) {
    const ScenePatch& patch = options.patches[k];
    const std::string name = "patches[" + std::to_string(k) + "]";
    RequireScene(std::isfinite(patch.width_m) && patch.width_m > 0.0 &&
                     std::isfinite(patch.height_m) && patch.height_m > 0.0,
                 name + ": width_m and height_m must be > 0 and finite");
    RequireScene(patch.wMp.matrix().allFinite(), name + ": wMp is not finite");
    const Eigen::Matrix3d wRp = patch.wMp.linear();
    RequireScene(
        (wRp.transpose() * wRp - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
            wRp.determinant() > 0.0,
        name + ": the rotation of wMp is not orthonormal and right-handed");
    RequireScene(std::isfinite(patch.chessboard_square_m) && patch.chessboard_square_m >= 0.0,
                 name + ": chessboard_square_m must be >= 0 and finite");
    if (patch.chessboard_square_m > 0.0) continue;  // no shapes
    shapes +=
        options.coverage * CentreArea(patch, options.largest_feature_m) / MeanShapeArea(options);
  }
  RequireScene(shapes <= kMaxShapes, "smallest_feature_m is too small for the patches' area: " +
                                         std::to_string(static_cast<long long>(shapes)) +
                                         " shapes (at most " +
                                         std::to_string(static_cast<long long>(kMaxShapes)) + ")");
}

// Pose of a patch frame p in w from its origin and the w-directions of its x and y axes.
ScenePatch Patch(const Eigen::Vector3d& w_origin, const Eigen::Vector3d& w_x,
                 const Eigen::Vector3d& w_y, double width_m, double height_m) {
  ScenePatch patch;
  patch.wMp.linear().col(0) = w_x;
  patch.wMp.linear().col(1) = w_y;
  patch.wMp.linear().col(2) = w_x.cross(w_y);
  patch.wMp.translation() = w_origin;
  patch.width_m = width_m;
  patch.height_m = height_m;
  return patch;
}

// A box x in x_range, y in y_range, z in z_range of w: its front face (normal +z) and its four
// sides (normals +x, -x, +y, -y), each textured outside. Its back, on the wall, is left out.
void AddBox(const Eigen::Vector2d& x_range, const Eigen::Vector2d& y_range,
            const Eigen::Vector2d& z_range, std::vector<ScenePatch>& patches) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const double cx = 0.5 * (x_range[0] + x_range[1]);
  const double cy = 0.5 * (y_range[0] + y_range[1]);
  const double cz = 0.5 * (z_range[0] + z_range[1]);
  const double sx = x_range[1] - x_range[0];
  const double sy = y_range[1] - y_range[0];
  const double sz = z_range[1] - z_range[0];
  patches.push_back(Patch({cx, cy, z_range[1]}, x, y, sx, sy));   // front, normal +z
  patches.push_back(Patch({x_range[1], cy, cz}, -z, y, sz, sy));  // right, normal +x
  patches.push_back(Patch({x_range[0], cy, cz}, z, y, sz, sy));   // left, normal -x
  patches.push_back(Patch({cx, y_range[1], cz}, x, -z, sx, sz));  // top, normal +y
  patches.push_back(Patch({cx, y_range[0], cz}, x, z, sx, sz));   // bottom, normal -y
}

// Distinct, well-mixed texture seeds for the patches of a scene of seed `seed`.
void SeedTextures(std::uint32_t seed, std::vector<ScenePatch>& patches) {
  for (size_t k = 0; k < patches.size(); ++k) {
    std::seed_seq sequence{seed, static_cast<std::uint32_t>(k)};
    std::uint32_t texture_seed = 0;
    sequence.generate(&texture_seed, &texture_seed + 1);
    patches[k].texture_seed = texture_seed;
  }
}

}  // namespace

struct TexturedScene::Data {
  SceneOptions options;
  std::vector<PatchTexture> textures;
};

TexturedScene::TexturedScene(const SceneOptions& options) {
  ValidateScene(options);
  auto data = std::make_shared<Data>();
  data->options = options;
  data->textures.reserve(options.patches.size());
  for (const ScenePatch& patch : options.patches) {
    data->textures.push_back(MakeTexture(patch, options));
  }
  data_ = std::move(data);
}

const SceneOptions& TexturedScene::options() const { return data_->options; }

int TexturedScene::patch_count() const { return static_cast<int>(data_->textures.size()); }

double TexturedScene::TextureGreyLevel(int patch, double x_m, double y_m) const {
  if (patch < 0 || patch >= patch_count()) {
    throw InputError("TexturedScene::TextureGreyLevel: patch " + std::to_string(patch) +
                     " is not in 0.." + std::to_string(patch_count() - 1));
  }
  return data_->textures[static_cast<size_t>(patch)].Grey(x_m, y_m);
}

std::optional<SceneHit> TexturedScene::Intersect(const Eigen::Vector3d& w_origin,
                                                 const Eigen::Vector3d& w_direction) const {
  if (!w_origin.allFinite() || !w_direction.allFinite() || w_direction.squaredNorm() == 0.0) {
    throw InputError(
        "TexturedScene::Intersect: the ray's origin or direction is not finite, or "
        "its direction is zero");
  }
  std::optional<SceneHit> nearest;
  const std::vector<ScenePatch>& patches = data_->options.patches;
  for (size_t k = 0; k < patches.size(); ++k) {
    const Eigen::Isometry3d& wMp = patches[k].wMp;
    const Eigen::Vector3d w_normal = wMp.linear().col(2);
    const double along_normal = w_normal.dot(w_direction);
    if (along_normal == 0.0) continue;
    const double distance = w_normal.dot(wMp.translation() - w_origin) / along_normal;
    if (!(distance > kMinDistance) || (nearest && distance >= nearest->distance)) continue;
    const Eigen::Vector3d w_p = w_origin + distance * w_direction;
    const Eigen::Vector3d p_p = wMp.linear().transpose() * (w_p - wMp.translation());
    if (std::abs(p_p.x()) > 0.5 * patches[k].width_m ||
        std::abs(p_p.y()) > 0.5 * patches[k].height_m) {
      continue;
    }
    nearest = SceneHit{static_cast<int>(k), w_p, distance, along_normal < 0.0};
  }
  return nearest;
}

SceneOptions LayeredSceneOptions(std::uint32_t seed) {
  SceneOptions options;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  options.patches.push_back(Patch({0.0, 0.0, -0.2}, x, y, 1.4, 1.1));   // the wall
  AddBox({-0.20, -0.04}, {0.03, 0.17}, {-0.2, 0.05}, options.patches);  // box A
  AddBox({0.04, 0.16}, {-0.14, -0.03}, {-0.2, 0.2}, options.patches);   // box B
  const Eigen::Matrix3d turn_c = Eigen::AngleAxisd(35.0 * kDegree, y).toRotationMatrix();
  options.patches.push_back(
      Patch({0.20, 0.12, -0.05}, turn_c.col(0), turn_c.col(1), 0.20, 0.16));  // panel C
  const Eigen::Matrix3d turn_d = Eigen::AngleAxisd(30.0 * kDegree, x).toRotationMatrix();
  options.patches.push_back(
      Patch({-0.14, -0.14, 0.0}, turn_d.col(0), turn_d.col(1), 0.22, 0.12));  // panel D
  SeedTextures(seed, options.patches);
  return options;
}

TexturedScene MakeLayeredScene(std::uint32_t seed) {
  return TexturedScene(LayeredSceneOptions(seed));
}

SceneOptions PlanarSceneOptions(std::uint32_t seed) {
  SceneOptions options;
  options.patches.push_back(
      Patch(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 1.2, 1.0));
  SeedTextures(seed, options.patches);
  return options;
}

TexturedScene MakePlanarScene(std::uint32_t seed) {
  return TexturedScene(PlanarSceneOptions(seed));
}

SceneOptions FeaturePoorSceneOptions(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-0.45, 0.45), y(-0.35, 0.35);
  std::uniform_int_distribution<int> layer(0, 4);
  SceneOptions options;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d w_centre{x(rng), y(rng),
                                   -0.2 + 0.1 * layer(rng)};  // braces: drawn left to right
    options.patches.push_back(
        Patch(w_centre, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 0.06, 0.06));
  }
  SeedTextures(seed, options.patches);
  return options;
}

SceneOptions ChessboardSceneOptions() {
  SceneOptions options;
  options.patches.push_back(Patch(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                  Eigen::Vector3d::UnitY(), 36 * 0.02, 27 * 0.02));
  options.patches.back().chessboard_square_m = 0.02;
  return options;
}

namespace {

void RequireCamera(bool condition, const std::string& message) {
  if (!condition) throw InputError("SceneCameraOptions: " + message);
}

// A patch as seen from a camera at one pose, for casting the rays of pixels m = (u, v, 1): the
// ray through m is t d, d = K^-1 m (so that t is the depth Z), and meets the patch's plane,
// normal n through point q (camera frame), at t = (n . q) / (n . d), where its patch coordinates
// are x = t (r1 . d) - r1 . q, y = t (r2 . d) - r2 . q (r1, r2 the patch's x and y axes).
// n . d, r1 . d and r2 . d are linear in m: rows normal_row, x_row, y_row, such that
// n . d = normal_row . m.
struct PatchView {
  int patch = 0;
  Eigen::Vector3d normal_row, x_row, y_row;
  double normal_q = 0.0, x_q = 0.0, y_q = 0.0;
  double half_width = 0.0, half_height = 0.0;
  bool camera_in_front = false;  // the camera sees the textured face
  // The pixels whose rays may meet the patch (inclusive).
  int u_begin = 0, u_end = -1, v_begin = 0, v_end = -1;
};

}  // namespace

SceneCamera::SceneCamera(const SceneCameraOptions& options, TexturedScene scene)
    : options_(options), scene_(std::move(scene)), rng_(options.seed) {
  RequireCamera(options.width > 0 && options.height > 0, "width and height must be > 0");
  RequireCamera(std::isfinite(options.px) && std::isfinite(options.py) && options.px > 0.0 &&
                    options.py > 0.0,
                "px and py must be > 0 and finite");
  RequireCamera(std::isfinite(options.u0) && std::isfinite(options.v0), "u0 and v0 must be finite");
  RequireCamera(std::isfinite(options.noise_grey_levels) && options.noise_grey_levels >= 0.0,
                "noise_grey_levels must be >= 0 and finite");
  RequireCamera(IsGreyLevel(options.background_grey_level),
                "background_grey_level must be in 0..255");
  RequireCamera(options.samples_per_pixel >= 1 && options.samples_per_pixel <= 256,
                "samples_per_pixel must be in 1..256");
  intrinsics_.px = options.px;
  intrinsics_.py = options.py;
  intrinsics_.u0 = options.u0;
  intrinsics_.v0 = options.v0;
  intrinsics_.distortion = options.distortion;
  intrinsics_.image_width = static_cast<unsigned>(options.width);
  intrinsics_.image_height = static_cast<unsigned>(options.height);
  if (!vision::Distorts(options.distortion)) return;
  vision::ValidateIntrinsics(intrinsics_, "SceneCameraOptions");
  const std::vector<PixelOffset> offsets = RankOneLattice(options.samples_per_pixel);
  rays_.reserve(static_cast<size_t>(options.width) * static_cast<size_t>(options.height) *
                offsets.size());
  for (int v = 0; v < options.height; ++v) {
    for (int u = 0; u < options.width; ++u) {
      for (const PixelOffset& offset : offsets) {
        rays_.push_back(
            vision::PixelToNormalized(intrinsics_, Eigen::Vector2d(u + offset.du, v + offset.dv))
                .cast<float>());
      }
    }
  }
}

std::optional<Eigen::Vector3d> SceneCamera::PointSeenAt(const Eigen::Isometry3d& cMw, double u,
                                                        double v) const {
  if (!cMw.matrix().allFinite() || !std::isfinite(u) || !std::isfinite(v)) {
    throw InputError("SceneCamera::PointSeenAt: cMw, u or v is not finite");
  }
  // The ray from the camera centre, in w, with the direction (x, y, 1) of the pixel's
  // undistorted normalized coordinates (K^-1 (u, v, 1) without a lens), whose hit distance is
  // then the depth Z.
  const Eigen::Isometry3d wMc = cMw.inverse();
  const Eigen::Vector2d xy = vision::PixelToNormalized(intrinsics_, Eigen::Vector2d(u, v));
  if (!xy.allFinite()) return std::nullopt;  // past the lens model's fold
  const Eigen::Vector3d c_direction(xy.x(), xy.y(), 1.0);
  const std::optional<SceneHit> hit =
      scene_.Intersect(wMc.translation(), wMc.linear() * c_direction);
  if (!hit) return std::nullopt;
  return cMw * hit->w_p;
}

vision::GrayImage SceneCamera::Render(const Eigen::Isometry3d& cMw) {
  if (!cMw.matrix().allFinite()) throw InputError("SceneCamera::Render: cMw is not finite");
  const int width = options_.width;
  const int height = options_.height;
  const double px = options_.px;
  const double py = options_.py;
  const double u0 = options_.u0;
  const double v0 = options_.v0;
  const TexturedScene::Data& scene = *scene_.data_;
  const bool lens = !rays_.empty();

  // Each patch in the camera frame, and the pixels its rectangle may cover: the bounding box of
  // its projected corners (exact for a convex patch wholly in front of the camera), grown by a
  // pixel for the rays' offsets; the whole image when it is cut by the camera's plane Z = 0.
  std::vector<PatchView> views;
  for (size_t k = 0; k < scene.options.patches.size(); ++k) {
    const ScenePatch& patch = scene.options.patches[k];
    const Eigen::Isometry3d cMp = cMw * patch.wMp;
    const Eigen::Matrix3d& cRp = cMp.linear();
    const Eigen::Vector3d& ctp = cMp.translation();
    // A row r of K^-T: r . m = c . K^-1 m for the camera-frame vector c. Through a lens the rays
    // are given as (x, y, 1) already: r = c.
    const auto row = [&](const Eigen::Vector3d& c) {
      if (lens) return c;
      return Eigen::Vector3d(c.x() / px, c.y() / py, c.z() - c.x() * u0 / px - c.y() * v0 / py);
    };
    PatchView view;
    view.patch = static_cast<int>(k);
    view.normal_row = row(cRp.col(2));
    view.x_row = row(cRp.col(0));
    view.y_row = row(cRp.col(1));
    view.normal_q = cRp.col(2).dot(ctp);
    view.x_q = cRp.col(0).dot(ctp);
    view.y_q = cRp.col(1).dot(ctp);
    view.half_width = 0.5 * patch.width_m;
    view.half_height = 0.5 * patch.height_m;
    view.camera_in_front = view.normal_q < 0.0;
    int in_front = 0;
    double u_min = std::numeric_limits<double>::infinity();
    double u_max = -u_min, v_min = u_min, v_max = -u_min;
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) {
        const Eigen::Vector3d c_corner =
            ctp + sx * view.half_width * cRp.col(0) + sy * view.half_height * cRp.col(1);
        if (c_corner.z() <= 1e-6) continue;
        ++in_front;
        const double u = u0 + px * c_corner.x() / c_corner.z();
        const double v = v0 + py * c_corner.y() / c_corner.z();
        u_min = std::min(u_min, u);
        u_max = std::max(u_max, u);
        v_min = std::min(v_min, v);
        v_max = std::max(v_max, v);
      }
    }
    if (in_front == 0) continue;  // wholly behind the camera (or in its plane)
    // Through a lens a straight edge bows: the corners do not bound the patch's pixels.
    if (in_front == 4 && !lens) {
      if (u_max < -1.0 || v_max < -1.0 || u_min > width || v_min > height) continue;
      view.u_begin = std::max(0, static_cast<int>(std::floor(u_min)) - 1);
      view.u_end = std::min(width - 1, static_cast<int>(std::ceil(u_max)) + 1);
      view.v_begin = std::max(0, static_cast<int>(std::floor(v_min)) - 1);
      view.v_end = std::min(height - 1, static_cast<int>(std::ceil(v_max)) + 1);
    } else {
      view.u_begin = 0;
      view.u_end = width - 1;
      view.v_begin = 0;
      view.v_end = height - 1;
    }
    views.push_back(view);
  }

  // The rays of a pixel: the rank-1 lattice TargetCamera uses too.
  const int samples = options_.samples_per_pixel;
  std::vector<double> du(static_cast<size_t>(samples));
  std::vector<double> dv(static_cast<size_t>(samples));
  const std::vector<PixelOffset> offsets = RankOneLattice(samples);
  for (size_t k = 0; k < offsets.size(); ++k) {
    du[k] = offsets[k].du;
    dv[k] = offsets[k].dv;
  }

  const double background = options_.background_grey_level;
  std::vector<double> means(static_cast<size_t>(width) * static_cast<size_t>(height), background);
  std::vector<const PatchView*> row_views;
  std::vector<const PatchView*> pixel_views;
  row_views.reserve(views.size());
  pixel_views.reserve(views.size());
  const double inverse_samples = 1.0 / samples;
  for (int v = 0; v < height; ++v) {
    row_views.clear();
    for (const PatchView& view : views) {
      if (v >= view.v_begin && v <= view.v_end) row_views.push_back(&view);
    }
    if (row_views.empty()) continue;
    for (int u = 0; u < width; ++u) {
      pixel_views.clear();
      for (const PatchView* view : row_views) {
        if (u >= view->u_begin && u <= view->u_end) pixel_views.push_back(view);
      }
      if (pixel_views.empty()) continue;
      double sum = 0.0;
      const size_t first_ray =
          (static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u)) *
          static_cast<size_t>(samples);
      for (int k = 0; k < samples; ++k) {
        // The sample's m = (us, vs, 1), or through a lens its ray (x, y, 1).
        double us = u + du[static_cast<size_t>(k)];
        double vs = v + dv[static_cast<size_t>(k)];
        if (lens) {
          const Eigen::Vector2f& ray = rays_[first_ray + static_cast<size_t>(k)];
          if (!ray.allFinite()) {
            sum += background;
            continue;
          }
          us = ray.x();
          vs = ray.y();
        }
        double nearest = std::numeric_limits<double>::infinity();
        const PatchView* seen = nullptr;
        double seen_x = 0.0, seen_y = 0.0;
        for (const PatchView* view : pixel_views) {
          const double along_normal =
              view->normal_row.x() * us + view->normal_row.y() * vs + view->normal_row.z();
          const double depth = view->normal_q / along_normal;
          if (!(depth > kMinDistance) || depth >= nearest) continue;
          const double x =
              depth * (view->x_row.x() * us + view->x_row.y() * vs + view->x_row.z()) - view->x_q;
          if (std::abs(x) > view->half_width) continue;
          const double y =
              depth * (view->y_row.x() * us + view->y_row.y() * vs + view->y_row.z()) - view->y_q;
          if (std::abs(y) > view->half_height) continue;
          nearest = depth;
          seen = view;
          seen_x = x;
          seen_y = y;
        }
        if (seen != nullptr && seen->camera_in_front) {
          sum += scene.textures[static_cast<size_t>(seen->patch)].Grey(seen_x, seen_y);
        } else {
          sum += background;
        }
      }
      means[static_cast<size_t>(v) * width + u] = sum * inverse_samples;
    }
  }

  vision::GrayImage image;
  image.width = width;
  image.height = height;
  image.name = "scene_camera";
  image.pixels.resize(means.size());
  const double sigma = options_.noise_grey_levels;
  std::normal_distribution<double> normal(0.0, 1.0);
  for (size_t i = 0; i < means.size(); ++i) {
    const double value = sigma == 0.0 ? means[i] : means[i] + sigma * normal(rng_);
    image.pixels[i] = value <= 0.0     ? 0
                      : value >= 255.0 ? 255
                                       : static_cast<std::uint8_t>(value + 0.5);
  }
  return image;
}

}  // namespace eyeloop::sim
