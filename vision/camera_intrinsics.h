// Camera intrinsics in ViSP's perspective model: loaded from a ViSP camera XML file or given
// directly, with the projection and back-projection the target estimators use.
#pragma once

#include <Eigen/Core>

#include <string>

namespace eyeloop::vision {

/// ViSP's perspective camera model (vpCameraParameters), all in pixels.
///
/// A point with coordinates c_p = (X, Y, Z) in the camera frame c (metres; x right, y down,
/// z along the optical axis, Z > 0 in front of the camera) has normalized coordinates
/// x = X / Z, y = Y / Z. Without distortion its pixel is u = u0 + px x, v = v0 + py y. With
/// distortion, ViSP's `kud` maps undistorted to distorted normalized coordinates:
/// x' = x (1 + kud r^2), y' = y (1 + kud r^2), r^2 = x^2 + y^2, then u = u0 + px x',
/// v = v0 + py y'. This is exactly OpenCV's model with k1 = kud and k2 = p1 = p2 = k3 = 0, which
/// is how the chessboard estimator hands it to cv::solvePnP.
///
/// ViSP's `kdu` (distorted to undistorted, fitted separately by ViSP's calibration) is only an
/// approximate inverse of `kud`; eyeloop keeps it for round trips but never uses it: pixels are
/// undistorted by inverting the `kud` model numerically (PixelToNormalized), so projection and
/// back-projection agree exactly and every reprojection error is measured in the kud model.
///
/// Pixel (0, 0) is the centre of the top-left pixel (ViSP's and OpenCV's convention).
struct CameraIntrinsics {
  double px = 0.0;              ///< focal length over pixel width, pixels
  double py = 0.0;              ///< focal length over pixel height, pixels
  double u0 = 0.0;              ///< principal point column, pixels
  double v0 = 0.0;              ///< principal point row, pixels
  bool has_distortion = false;  ///< false: ViSP's perspectiveProjWithoutDistortion
  double kud = 0.0;             ///< radial distortion, undistorted -> distorted (the model)
  double kdu = 0.0;             ///< ViSP's distorted -> undistorted fit (kept, not used)
  /// The image size these intrinsics were calibrated for; 0 x 0 when unknown.
  unsigned image_width = 0;
  unsigned image_height = 0;
};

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
/// @throws InputError unless all four values are finite and within ValidateIntrinsics' ranges.
CameraIntrinsics MakeIntrinsicsWithoutDistortion(double px, double py, double u0, double v0);

/// The range of the focal lengths px, py, pixels: below one pixel or above a million (a 0.06
/// degree field of view on a 1000-pixel image), a value is a wrong unit or a typing error.
inline constexpr double kMinFocalLengthPx = 1.0;
inline constexpr double kMaxFocalLengthPx = 1e6;
/// The largest |u0|, |v0|, pixels.
inline constexpr double kMaxPrincipalPointPx = 1e6;

/// Checks that the values are usable (all finite, px and py in [kMinFocalLengthPx,
/// kMaxFocalLengthPx], |u0| and |v0| at most kMaxPrincipalPointPx) and returns `intrinsics`.
/// @throws InputError saying which value is wrong; `where` prefixes the message.
const CameraIntrinsics& ValidateIntrinsics(const CameraIntrinsics& intrinsics,
                                           const std::string& where);

/// The pixel (u, v) of point c_p (metres, camera frame c). NaN when Z <= 0 (behind the camera).
Eigen::Vector2d ProjectToPixel(const CameraIntrinsics& intrinsics, const Eigen::Vector3d& c_p);

/// The undistorted normalized coordinates (x, y) = (X / Z, Y / Z) of the rays through pixel
/// (u, v): the inverse of ProjectToPixel, inverting the kud model by Newton's method (to 1e-14).
Eigen::Vector2d PixelToNormalized(const CameraIntrinsics& intrinsics, const Eigen::Vector2d& uv);

/// @throws InputError "<image_name>: image is WxH but the camera intrinsics are for WxH" when the
///         intrinsics state an image size and the image has another one.
void CheckImageSize(const CameraIntrinsics& intrinsics, int image_width, int image_height,
                    const std::string& image_name);

}  // namespace eyeloop::vision
