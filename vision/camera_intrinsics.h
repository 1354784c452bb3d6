// Camera intrinsics: a pinhole camera with lens distortion, loaded from a ViSP camera XML file
// or given directly, with the projection and back-projection every image consumer uses.
#pragma once

#include "vision/lens_distortion.h"

#include <Eigen/Core>

#include <string>

namespace eyeloop::vision {

/// eyeloop's one camera model: a pinhole camera behind a lens with distortion, in pixels.
///
/// A point with coordinates c_p = (X, Y, Z) in the camera frame c (metres; x right, y down,
/// z along the optical axis, Z > 0 in front of the camera) has normalized coordinates
/// (x, y) = (X / Z, Y / Z). The lens maps them to (x', y') = Distort(distortion, (x, y))
/// (vision/lens_distortion.h: none, ViSP's kud, OpenCV's radial-tangential with its rational
/// and thin-prism terms, the equidistant fisheye), and the pixel is u = u0 + px x',
/// v = v0 + py y'. Pixels are undistorted by inverting the lens model exactly
/// (PixelToNormalized), so projection and back-projection agree and every reprojection error is
/// measured in the file's own model; ViSP's kdu is kept for round trips but never used.
///
/// Pixel (0, 0) is the centre of the top-left pixel (ViSP's and OpenCV's convention).
struct CameraIntrinsics {
  double px = 0.0;            ///< focal length over pixel width, pixels
  double py = 0.0;            ///< focal length over pixel height, pixels
  double u0 = 0.0;            ///< principal point column, pixels
  double v0 = 0.0;            ///< principal point row, pixels
  LensDistortion distortion;  ///< none by default
  /// The image size these intrinsics were calibrated for; 0 x 0 when unknown.
  unsigned image_width = 0;
  unsigned image_height = 0;
};

/// ViSP's model with distortion: radial distortion kud (undistorted -> distorted) and ViSP's
/// fitted inverse kdu (kept, not used).
LensDistortion VispDistortion(double kud, double kdu);

/// The range of focal lengths eyeloop accepts, pixels: beyond it ViSP's AprilTag pose estimate
/// (AprilTag 3.1's homography decomposition and orthogonal iteration, as bundled in ViSP 3.5)
/// aborts on an assertion (matd.cpp) instead of failing; it does at px = py = 1e6 on a 640x480
/// image, and at px / py = 1e5 with the principal point ten image sizes away. Lenses are far
/// inside: 1 px is a field of view of nearly 180 degrees over two pixels, 1e5 px a telephoto
/// lens of 0.4 degrees over 640 pixels.
constexpr double kMinFocalLengthPx = 1.0;
constexpr double kMaxFocalLengthPx = 1e5;
/// The largest px / py (and py / px): pixels are nearly square.
constexpr double kMaxFocalLengthRatio = 10.0;
/// The principal point must lie within this many image sizes of the image centre:
/// |u0 - width / 2| <= 10 width and |v0 - height / 2| <= 10 height. AprilTag's pose estimate
/// aborts with u0 or v0 at +-1e6 px on a 640x480 image and not within this bound.
constexpr double kMaxPrincipalPointOffsetImageSizes = 10.0;
/// Whatever the image size (and when it is not known), |u0| and |v0| are at most this, pixels:
/// beyond it a value is a wrong unit or a typing error.
constexpr double kMaxPrincipalPointPx = 1e6;

/// Which of the projection models of a ViSP camera XML to load.
enum class ProjectionModel {
  kPreferDistortion,   ///< perspectiveProjWithDistortion if the file has it, else without
  kWithDistortion,     ///< perspectiveProjWithDistortion only
  kWithoutDistortion,  ///< perspectiveProjWithoutDistortion only
};

/// Loads the intrinsics of camera `camera_name` from a ViSP camera XML file (the format of
/// vpXmlParserCamera). `image_width` x `image_height` selects among several calibrations of the
/// same camera; 0 x 0 accepts any size, but then ViSP's parser refuses a camera named more than
/// once with the requested model. The returned image size is the one stated in the file.
///
/// Not thread-safe: ViSP's parser prints to std::cout, so std::cout is redirected while it runs.
/// @throws InputError naming the file and the problem: the file cannot be read, is not a camera
///         XML, has no such camera (the message lists the names it has) or no such model, or
///         holds invalid values (px <= 0, ...).
CameraIntrinsics LoadCameraIntrinsicsXml(
    const std::string& path, const std::string& camera_name, unsigned image_width = 0,
    unsigned image_height = 0, ProjectionModel model = ProjectionModel::kPreferDistortion);

/// Intrinsics without distortion, for any image size.
/// @throws InputError as ValidateIntrinsics.
CameraIntrinsics MakeIntrinsicsWithoutDistortion(double px, double py, double u0, double v0);

/// Checks that the values are usable and returns `intrinsics`: all finite, px and py within
/// kMinFocalLengthPx..kMaxFocalLengthPx and within a factor kMaxFocalLengthRatio of each other,
/// |u0| and |v0| at most kMaxPrincipalPointPx, finite distortion coefficients, and, when the
/// intrinsics state their image size, the principal point within
/// kMaxPrincipalPointOffsetImageSizes of that image's centre and a lens model that inverts over
/// the whole image (a 17 x 17 grid of its pixels, border included, undistorts and projects back
/// to within 1e-6 px): a polynomial that folds over inside the image is not that lens.
/// @throws InputError saying which value is wrong; `where` prefixes the message.
const CameraIntrinsics& ValidateIntrinsics(const CameraIntrinsics& intrinsics,
                                           const std::string& where);

/// ValidateIntrinsics' checks of the values, then CheckImageSize, then the principal point and
/// (for intrinsics that state no image size; those that do had it checked when read) the lens
/// model's inverse against this image's size: what the target estimators
/// need before they call ViSP.
/// @throws InputError "<image_name>: ..." naming the value that is wrong, e.g.
///         "grey.png: camera intrinsic u0 = -1e+06 px is more than 10 image widths from the
///         centre of a 640x480 image".
void ValidateIntrinsicsForImage(const CameraIntrinsics& intrinsics, int image_width,
                                int image_height, const std::string& image_name);

/// The pixel (u, v) of point c_p (metres, camera frame c). NaN when Z <= 0 (behind the camera).
Eigen::Vector2d ProjectToPixel(const CameraIntrinsics& intrinsics, const Eigen::Vector3d& c_p);

/// The undistorted normalized coordinates (x, y) = (X / Z, Y / Z) of the rays through pixel
/// (u, v): the inverse of ProjectToPixel, inverting the lens model by Newton's method (to
/// 1e-14). NaN where the lens model cannot be inverted (vision::Undistort).
Eigen::Vector2d PixelToNormalized(const CameraIntrinsics& intrinsics, const Eigen::Vector2d& uv);

/// @throws InputError "<image_name>: image is WxH but the camera intrinsics are for WxH" when the
///         intrinsics state an image size and the image has another one.
void CheckImageSize(const CameraIntrinsics& intrinsics, int image_width, int image_height,
                    const std::string& image_name);

}  // namespace eyeloop::vision
