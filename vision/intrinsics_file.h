// Camera intrinsics from any of the files calibration tools write, the format detected from the
// file's content: ViSP's camera XML, OpenCV's FileStorage (YAML or XML: cv::calibrateCamera's
// and cv::fisheye::calibrate's camera_matrix and distortion_coefficients), and ROS's
// camera_info YAML (plumb_bob, rational_polynomial, equidistant).
#pragma once

#include "vision/camera_intrinsics.h"

#include <string>

namespace eyeloop::vision {

/// The intrinsics file formats eyeloop reads.
enum class IntrinsicsFormat {
  kVispXml,        ///< vpXmlParserCamera's <root><camera> file
  kOpenCvStorage,  ///< cv::FileStorage YAML or XML with camera_matrix, distortion_coefficients
  kRosCameraInfo,  ///< camera_calibration_parsers' YAML: camera_matrix: {rows, cols, data}
};

/// "ViSP camera XML", "OpenCV FileStorage", "ROS camera_info YAML".
std::string IntrinsicsFormatName(IntrinsicsFormat format);

/// The format of a file with content `text`, from its content alone: an XML document whose
/// root is <opencv_storage> is OpenCV's, any other XML ViSP's; a YAML document with the
/// "%YAML:1.0" directive or an !!opencv-matrix is OpenCV's, one with a camera_matrix map of
/// rows, cols and data is ROS's.
/// @throws InputError "<path>: not a camera intrinsics file (...)" naming what it looked for.
IntrinsicsFormat DetectIntrinsicsFormat(const std::string& text, const std::string& path);

/// What to take from a file that may hold several calibrations.
struct IntrinsicsSelection {
  std::string camera_name = "Camera";  ///< ViSP XML only: the camera's <name>
  /// The images' size, 0 x 0 when not known. ViSP XML: selects among calibrations of several
  /// sizes; the other formats: must match the size the file states, when it states one.
  unsigned image_width = 0;
  unsigned image_height = 0;
  /// ViSP XML only: which of its projection models to take.
  ProjectionModel model = ProjectionModel::kPreferDistortion;
};

/// The intrinsics in the file at `path`, whatever its format (DetectIntrinsicsFormat), with
/// its full distortion model, validated (ValidateIntrinsics).
///
/// OpenCV FileStorage: camera_matrix (3x3, no skew), distortion_coefficients (4, 5, 8, 12 or 14
/// values, OpenCV's order; the 14-value tilt terms must be 0), image_width and image_height
/// when present; the lens is equidistant (4 values) when the file says so with
/// `distortion_model: equidistant` (or fisheye) or a non-zero `fisheye_model`.
/// ROS camera_info: image_width, image_height, camera_matrix, distortion_model and
/// distortion_coefficients (D); the rectification and projection matrices are not used.
/// `*format`, when given, is set to the format read.
/// @throws InputError "<path>: ..." naming the field that is missing or wrong, and the line
///         where the format gives one.
CameraIntrinsics LoadIntrinsicsFile(const std::string& path,
                                    const IntrinsicsSelection& selection = {},
                                    IntrinsicsFormat* format = nullptr);

}  // namespace eyeloop::vision
