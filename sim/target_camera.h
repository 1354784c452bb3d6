// A simulated camera that sees one printed target (sim/printed_target.h; by default one AprilTag
// 36h11): 8-bit grey images rendered with ViSP's vpImageSimulator through a pinhole camera, or by
// casting each pixel's rays through a distorted lens (vision/lens_distortion.h), antialiased by
// several rays per pixel, with seeded Gaussian pixel noise.
#pragma once

#include "sim/printed_target.h"
#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"
#include "vision/lens_distortion.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace eyeloop::sim {

/// What the simulated camera sees and how. Pixels and grey levels unless stated.
struct TargetCameraOptions {
  int width = 640;   ///< image width, pixels; > 0
  int height = 480;  ///< image height, pixels; > 0
  /// Pinhole intrinsics without distortion (vision/camera_intrinsics.h, ViSP's model): a point
  /// c_p = (X, Y, Z) of the camera frame c (x right, y down, z along the optical axis) is seen
  /// at u = u0 + px X / Z, v = v0 + py Y / Z; pixel (0, 0) is the centre of the top-left pixel.
  double px = 600.0;
  double py = 600.0;
  double u0 = 320.0;
  double v0 = 240.0;
  /// The lens: none by default. With distortion, the point is seen at u = u0 + px x',
  /// v = v0 + py y', (x', y') = vision::Distort(distortion, (X / Z, Y / Z)), as
  /// vision::ProjectToPixel; a pixel whose ray the model cannot give (past the model's fold)
  /// shows the background. Rendering then casts each ray itself (the rays are computed once,
  /// 8 bytes per pixel and ray: 39 MB at 640 x 480 and 16 rays) instead of vpImageSimulator,
  /// which knows no lens but ViSP's.
  vision::LensDistortion distortion;
  /// What the camera sees; null: AprilTag 36h11 number tag_id, tag_size_m wide, on its card
  /// (PrintedAprilTag(tag_id, tag_size_m)).
  std::shared_ptr<const PrintedTarget> target;
  int tag_id = 0;            ///< AprilTag 36h11 id, 0..586, without a target
  double tag_size_m = 0.08;  ///< edge length of the black border, metres; > 0, without a target
  /// Standard deviation of the Gaussian noise added to each pixel, grey levels; >= 0. Each
  /// pixel's standard normal sample comes from 16 bits of the generator: one of 2^16 bins of
  /// equal probability, the bin's median, except in the two outermost bins (beyond 4.17 sigma),
  /// which draw exactly from the normal's tails. 0: no noise is drawn.
  double noise_grey_levels = 2.0;
  std::uint32_t seed = 1;                ///< seed of the noise generator
  double background_grey_level = 128.0;  ///< where the target's page is not seen, 0..255
  double dark_grey_level = 25.0;         ///< the target's ink, 0..255
  double light_grey_level = 230.0;       ///< the target's paper, 0..255
  /// Antialiasing: each pixel is the mean of this many rays through it, at distinct rows and
  /// columns of the pixel (a rank-1 lattice), so edges are placed to 1 / (2 n) px; 1..256.
  /// Rendering time grows linearly with it.
  int samples_per_pixel = 16;
};

/// The camera's model (vision/camera_intrinsics.h) with its image size.
vision::CameraIntrinsics CameraIntrinsicsOf(const TargetCameraOptions& options);

/// `options` with the model of `intrinsics`: its focal lengths, principal point and lens, and
/// its image size when it states one (else the options' own).
TargetCameraOptions WithIntrinsics(TargetCameraOptions options,
                                   const vision::CameraIntrinsics& intrinsics);

/// Renders images of the target: a texture of its print (PrintedTarget::detail_m texels, or a
/// whole number of them for a page wider than 4096 of them) spanning its page, each texel the
/// print at its centre.
///
/// The default target is AprilTag 36h11 number `tag_id` as printed by libapriltag's
/// apriltag_to_image: the 8 x 8 cells inside and including the black border, `tag_size_m` wide,
/// plus the one-cell white margin around it (the printed card is 10 x 10 cells,
/// 1.25 tag_size_m wide). Nothing else is in the scene. Its target frame o is the one of
/// vision/apriltag_estimator.h (ViSP's tag frame): origin at the centre of the tag, x towards the
/// right edge and y towards the top edge of the tag as printed, z = x cross y out of the printed
/// face; the tag lies in the plane z = 0. A camera looking straight at an upright tag has
/// cRo = diag(1, -1, -1). The black border's corners are at (+-tag_size_m / 2, +-tag_size_m / 2,
/// 0), so vision::EstimateAprilTagPose on a rendered image, with the same intrinsics and tag
/// size, returns the cMo it was rendered at. The other targets' frames are their estimators'
/// (vision/), likewise.
///
/// Not thread-safe: Render advances the noise generator, so successive images have different
/// noise and two cameras built with the same options render the same sequence of images.
class TargetCamera {
 public:
  /// @throws InputError naming the option when an option is out of range or not finite.
  explicit TargetCamera(const TargetCameraOptions& options);
  ~TargetCamera();
  TargetCamera(const TargetCamera&) = delete;
  TargetCamera& operator=(const TargetCamera&) = delete;

  const TargetCameraOptions& options() const { return options_; }

  /// The image seen by the camera at pose cMo: the pose of the target frame o in the camera
  /// frame c (maps o-coordinates to c-coordinates), translation in metres. A target behind the
  /// camera or out of view gives an image of background and noise only. The image is named
  /// "target_camera".
  /// @throws InputError when cMo is not finite.
  vision::GrayImage Render(const Eigen::Isometry3d& cMo);

 private:
  struct Renderer;
  TargetCameraOptions options_;
  std::unique_ptr<Renderer> renderer_;
  std::mt19937 rng_;
};

}  // namespace eyeloop::sim
