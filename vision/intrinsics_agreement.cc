#include "vision/intrinsics_agreement.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace eyeloop::vision {
namespace {

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

std::string Size(unsigned width, unsigned height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

std::string IntrinsicsSummary(const CameraIntrinsics& intrinsics) {
  return "px " + Number(intrinsics.px) + ", py " + Number(intrinsics.py) + ", u0 " +
         Number(intrinsics.u0) + ", v0 " + Number(intrinsics.v0) + ", " +
         DistortionDescription(intrinsics.distortion);
}

std::optional<std::string> IntrinsicsDisagreement(const CameraIntrinsics& own,
                                                  const CameraIntrinsics& camera) {
  const unsigned width = camera.image_width;
  const unsigned height = camera.image_height;
  if (own.image_width != 0 && (own.image_width != width || own.image_height != height)) {
    return "the camera's images are " + Size(width, height) +
           " but this node's intrinsics are for " + Size(own.image_width, own.image_height);
  }
  constexpr int kGrid = 9;
  double worst = 0.0;
  Eigen::Vector2d worst_pixel(0.0, 0.0);
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const Eigen::Vector2d pixel((width - 1.0) * i / (kGrid - 1),
                                  (height - 1.0) * j / (kGrid - 1));
      const Eigen::Vector2d xy = PixelToNormalized(camera, pixel);
      const Eigen::Vector2d projected = ProjectToPixel(own, Eigen::Vector3d(xy.x(), xy.y(), 1.0));
      // Also the other way, so that a pixel the own model cannot invert counts.
      const Eigen::Vector2d own_xy = PixelToNormalized(own, pixel);
      const Eigen::Vector2d back =
          ProjectToPixel(camera, Eigen::Vector3d(own_xy.x(), own_xy.y(), 1.0));
      const double discrepancy = std::max((projected - pixel).norm(), (back - pixel).norm());
      if (!(discrepancy <= worst)) {  // NaN counts as the worst
        worst = std::isfinite(discrepancy) ? discrepancy : INFINITY;
        worst_pixel = pixel;
      }
    }
  }
  if (worst <= kIntrinsicsAgreementPx) return std::nullopt;
  return "the camera's intrinsics (" + IntrinsicsSummary(camera) + ", " + Size(width, height) +
         " images) and this node's (" + IntrinsicsSummary(own) + ") " +
         (std::isinf(worst) ? std::string("disagree: one of them cannot invert the pixel")
                            : "differ by up to " + Number(worst) + " px, at pixel") +
         " (" + Number(worst_pixel.x()) + ", " + Number(worst_pixel.y()) + ")";
}

}  // namespace eyeloop::vision
