// A simulated camera that sees an unknown textured scene (no target): a few opaque planar
// rectangles covered with a seeded procedural texture, rendered by ray casting through a pinhole
// camera, with or without lens distortion, antialiased by several rays per pixel, with seeded
// Gaussian pixel noise. For hand-eye calibration from images of the scene (feature matching,
// essential matrix or homography, triangulation), where the scene's geometry is the ground truth.
#pragma once

#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

namespace eyeloop::sim {

/// One opaque textured rectangle of a scene.
///
/// Patch frame p: the rectangle is |x| <= width_m / 2, |y| <= height_m / 2 of the plane z = 0 of
/// p, centred on p's origin. Its textured front face looks along +z of p; the back face is not
/// textured (it shows SceneCameraOptions::background_grey_level) but hides what is behind it.
struct ScenePatch {
  /// The pose of the patch frame p in the scene frame w (maps p-coordinates to w-coordinates),
  /// translation in metres; its rotation must be a rotation (orthonormal to 1e-9, determinant
  /// +1).
  Eigen::Isometry3d wMp = Eigen::Isometry3d::Identity();
  double width_m = 0.0;   ///< extent along x of p, metres; > 0
  double height_m = 0.0;  ///< extent along y of p, metres; > 0
  /// Seed of the patch's texture: patches with different seeds have unrelated textures.
  std::uint32_t texture_seed = 1;
  /// > 0: the patch is a chessboard instead (a repetitive texture): squares of this size,
  /// metres, from its corner (-width_m / 2, -height_m / 2), that corner's square dark, in
  /// SceneOptions' dark and light grey levels; texture_seed is unused. 0: the dead-leaves
  /// texture. >= 0.
  double chessboard_square_m = 0.0;
};

/// A scene: its patches and the texture they are covered with.
///
/// The texture of each patch is a "dead leaves" picture, defined analytically in the patch's
/// (x, y) plane, so that it is exact at any distance and pose (no texel aliasing): flat-grey
/// rectangles and ellipses (half each) of random sizes, aspect ratios (1/2.5 .. 2.5),
/// orientations and grey levels (uniform in dark_grey_level..light_grey_level), drawn one on top
/// of the other in random order, each patch from its own texture_seed. Sizes (the geometric mean of
/// a shape's two edge lengths or diameters) follow a density proportional to size^-3 between
/// smallest_feature_m and largest_feature_m, so that each octave of sizes covers the same area:
/// the picture has corners and blobs at every scale in that range, none repeated, as SIFT
/// needs. Where no shape lies (a fraction exp(-coverage) of the patch) the texture is the mean
/// of the two grey levels.
struct SceneOptions {
  std::vector<ScenePatch> patches;    ///< at least one
  double smallest_feature_m = 0.002;  ///< smallest shape size, metres; > 0
  double largest_feature_m = 0.032;   ///< largest shape size, metres; >= smallest_feature_m
  /// How many shapes lie over a point of a patch, on average (the area of all shapes over the
  /// patch's area); 0.5..20.
  double coverage = 3.0;
  double dark_grey_level = 20.0;    ///< darkest shape, 0..255
  double light_grey_level = 235.0;  ///< lightest shape, 0..255; >= dark_grey_level
};

/// Where a ray meets a scene.
struct SceneHit {
  int patch = -1;                                 ///< index in SceneOptions::patches
  Eigen::Vector3d w_p = Eigen::Vector3d::Zero();  ///< the point hit, scene frame w, metres
  double distance = 0.0;    ///< along the ray, in units of the ray direction's length
  bool front_face = false;  ///< the textured face was hit (the ray goes against the normal)
};

/// A scene of textured patches, with their textures built. Immutable; copies share the
/// textures, so copying is cheap and a scene can be read by several threads at once.
class TexturedScene {
 public:
  /// Builds the textures of all the patches: for the layered scene, 0.34 million shapes (about
  /// 15 MB) in about 0.15 s on one core; for the planar scene, 0.13 million in 0.08 s.
  /// @throws InputError naming the option when an option or a patch is out of range or not
  ///         finite, or when the patches' area and coverage over the mean shape area ask for
  ///         more than 5 million shapes.
  explicit TexturedScene(const SceneOptions& options);

  const SceneOptions& options() const;
  int patch_count() const;

  /// The texture's grey level (0..255) of patch `patch` at point (x_m, y_m) of its plane,
  /// patch frame p, metres; points beyond the rectangle have the grey level of its nearest edge
  /// cell's shapes and are not otherwise meaningful.
  /// @throws InputError when `patch` is not an index of a patch.
  double TextureGreyLevel(int patch, double x_m, double y_m) const;

  /// The nearest point where the ray w_origin + t w_direction, t > 0, meets a patch (either
  /// face), scene frame w, metres; nullopt when it meets none.
  /// @throws InputError when the origin or direction is not finite or the direction is zero.
  std::optional<SceneHit> Intersect(const Eigen::Vector3d& w_origin,
                                    const Eigen::Vector3d& w_direction) const;

 private:
  friend class SceneCamera;  // renders from the textures directly
  struct Data;
  std::shared_ptr<const Data> data_;
};

/// The options of the default non-planar scene, in the scene frame w: origin at the centre of
/// the scene, x to the right and y up as seen by the cameras, z = x cross y from the scene
/// towards where the cameras stand. A camera at distance d straight in front of the scene looks
/// along -z of w: cMw has cRw = diag(1, -1, -1) and ctw = (0, 0, d) (like the tag frame of
/// target_camera.h). Made for cameras at d of about 0.6 m, which see the scene 0.4..0.8 m away:
///   - a back wall, 1.4 m x 1.1 m, in the plane z = -0.2 (x, y in +-0.7, +-0.55);
///   - box A: x in -0.20..-0.04, y in 0.03..0.17, z in -0.2..0.05 (front face and four sides);
///   - box B: x in 0.04..0.16, y in -0.14..-0.03, z in -0.2..0.2 (front face and four sides);
///   - panel C: 0.20 m x 0.16 m centred at (0.20, 0.12, -0.05), turned 35 degrees about y of w
///     (its normal leans towards +x);
///   - panel D: 0.22 m x 0.12 m centred at (-0.14, -0.14, 0.0), turned 30 degrees about x of w
///     (its normal leans towards -y).
/// A camera 0.6 m in front of the scene's centre, looking straight at it, sees all of them
/// whole, and the wall fills its 640 x 480 view with px = py = 600.
/// 13 patches, none crossing another; patch k's texture seed is drawn from (seed, k) by
/// std::seed_seq. Texture options are SceneOptions' defaults.
SceneOptions LayeredSceneOptions(std::uint32_t seed = 1);

/// TexturedScene(LayeredSceneOptions(seed)).
TexturedScene MakeLayeredScene(std::uint32_t seed = 1);

/// The options of a single-plane scene, for the homography path: one patch 1.2 m x 1.0 m in the
/// plane z = 0 of w (x, y in +-0.6, +-0.5), textured face towards +z, frame w as in
/// LayeredSceneOptions; its texture seed is drawn from (seed, 0) by std::seed_seq.
SceneOptions PlanarSceneOptions(std::uint32_t seed = 1);

/// TexturedScene(PlanarSceneOptions(seed)).
TexturedScene MakePlanarScene(std::uint32_t seed = 1);

/// A feature-poor scene (frame w as in LayeredSceneOptions): six textured squares 6 cm wide,
/// textured face towards +z, before a plain background (SceneCameraOptions::
/// background_grey_level, wherever a ray meets no patch); their centres drawn from `seed`, x in
/// +-0.45, y in +-0.35 metres, z one of -0.2, -0.1, 0, 0.1, 0.2 metres (the layered scene's
/// depths); texture seeds as in LayeredSceneOptions. A camera 0.6 m away sees some 100-300 SIFT
/// keypoints.
SceneOptions FeaturePoorSceneOptions(std::uint32_t seed = 1);

/// A repetitive scene (frame w as in LayeredSceneOptions): a chessboard of 2 cm squares, 36 x 27
/// of them (0.72 m x 0.54 m), in the plane z = 0 of w, centred on its origin, face towards +z: a
/// camera 0.6 m in front sees nothing else.
SceneOptions ChessboardSceneOptions();

/// What the simulated camera is and how it renders. Pixels and grey levels unless stated.
struct SceneCameraOptions {
  int width = 640;   ///< image width, pixels; > 0
  int height = 480;  ///< image height, pixels; > 0
  /// Pinhole intrinsics without distortion (vision/camera_intrinsics.h, ViSP's model): a point
  /// c_p = (X, Y, Z) of the camera frame c (x right, y down, z along the optical axis) is seen
  /// at u = u0 + px X / Z, v = v0 + py Y / Z; pixel (0, 0) is the centre of the top-left pixel.
  double px = 600.0;
  double py = 600.0;
  double u0 = 320.0;
  double v0 = 240.0;
  /// The lens: none by default. With distortion, a point is seen where vision::ProjectToPixel
  /// puts it, each ray cast through vision::PixelToNormalized (the rays computed once, 8 bytes
  /// per pixel and ray); a ray the model cannot give (past the model's fold) shows the
  /// background. The model must invert over the whole image (vision::ValidateIntrinsics).
  vision::LensDistortion distortion;
  /// Standard deviation of the Gaussian noise added to each pixel, grey levels; >= 0. Samples
  /// come from std::normal_distribution on the seeded generator; 0: no noise is drawn.
  double noise_grey_levels = 2.0;
  std::uint32_t seed = 1;  ///< seed of the noise generator
  /// Where a ray meets no patch, or meets a patch's back face, 0..255.
  double background_grey_level = 128.0;
  /// Antialiasing: each pixel is the mean of this many rays through it, at distinct rows and
  /// columns of the pixel (a rank-1 lattice, as in TargetCamera); 1..256. Rendering time grows
  /// linearly with it.
  int samples_per_pixel = 8;
};

/// Renders images of a TexturedScene by ray casting: each ray shows the nearest patch it meets,
/// so nearer patches hide farther ones.
///
/// Not thread-safe: Render advances the noise generator, so successive images have different
/// noise and two cameras built with the same options and scene render the same sequence of
/// images.
class SceneCamera {
 public:
  /// @throws InputError naming the option when an option is out of range or not finite.
  SceneCamera(const SceneCameraOptions& options, TexturedScene scene);

  const SceneCameraOptions& options() const { return options_; }
  const TexturedScene& scene() const { return scene_; }

  /// The image seen by the camera at pose cMw: the pose of the scene frame w in the camera frame
  /// c (maps w-coordinates to c-coordinates), translation in metres. The image is named
  /// "scene_camera".
  /// @throws InputError when cMw is not finite.
  vision::GrayImage Render(const Eigen::Isometry3d& cMw);

  /// The point of the scene seen through pixel (u, v) (continuous pixel coordinates, (0, 0) the
  /// centre of the top-left pixel) by the camera at pose cMw: the nearest patch point on the ray,
  /// camera frame c, metres (Z > 0), on either face of the patch. nullopt when the ray meets
  /// no patch. Projecting it with the options' intrinsics gives (u, v) back.
  /// @throws InputError when cMw, u or v is not finite.
  std::optional<Eigen::Vector3d> PointSeenAt(const Eigen::Isometry3d& cMw, double u,
                                             double v) const;

 private:
  SceneCameraOptions options_;
  TexturedScene scene_;
  std::mt19937 rng_;
  vision::CameraIntrinsics intrinsics_;  ///< the options' model, with the image size
  /// With distortion: the undistorted ray (x, y) of each sample of each pixel, pixel by pixel
  /// (NaN: no ray); empty without.
  std::vector<Eigen::Vector2f> rays_;
};

}  // namespace eyeloop::sim
