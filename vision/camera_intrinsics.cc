#include "vision/camera_intrinsics.h"

#include "core/file_io.h"
#include "core/input_error.h"
#include "core/stdout_capture.h"
#include "core/text.h"
#include "vision/camera_xml_scan.h"

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpXmlParserCamera.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

namespace eyeloop::vision {
namespace {

// vpXmlParserCamera::parse prints "Found camera with name: ..." on standard output. A library
// must not print, so the parse runs inside a StandardOutputCapture; the names it printed are
// reused in the error message when the camera is not found.

std::vector<std::string> CameraNamesPrinted(const std::string& text) {
  const std::string marker = "Found camera with name: \"";
  std::vector<std::string> names;
  for (size_t at = text.find(marker); at != std::string::npos; at = text.find(marker, at)) {
    at += marker.size();
    const size_t end = text.find('"', at);
    if (end == std::string::npos) break;
    names.push_back(text.substr(at, end - at));
  }
  return names;
}

struct ParseResult {
  bool ok = false;
  vpCameraParameters camera;
  unsigned width = 0;
  unsigned height = 0;
  std::vector<std::string> names_in_file;
};

ParseResult Parse(const std::string& path, const std::string& camera_name, unsigned width,
                  unsigned height, vpCameraParameters::vpCameraParametersProjType model) {
  ParseResult result;
  vpXmlParserCamera parser;
  try {
    const StandardOutputCapture capture;
    result.ok = parser.parse(result.camera, path, camera_name, model, width, height) ==
                vpXmlParserCamera::SEQUENCE_OK;
    result.names_in_file = CameraNamesPrinted(capture.Text());
  } catch (const vpException& error) {
    throw InputError(path + ": not a readable ViSP camera XML file (" + error.getMessage() + ")");
  }
  result.width = parser.getWidth();
  result.height = parser.getHeight();
  return result;
}

// "; camera 'Camera' has a model of type 'perspectiveProjWithDistorsion', expected
// 'perspectiveProjWithoutDistortion'" when the camera named is in the file but none of its
// models has a type asked for; empty otherwise.
std::string ModelTypeHint(const std::vector<CameraXmlEntry>& cameras, const std::string& name,
                          ProjectionModel model) {
  std::vector<std::string> wanted;
  if (model != ProjectionModel::kWithoutDistortion) wanted.push_back("perspectiveProjWithDistortion");
  if (model != ProjectionModel::kWithDistortion) wanted.push_back("perspectiveProjWithoutDistortion");
  std::vector<std::string> found;
  for (const CameraXmlEntry& camera : cameras) {
    if (camera.name != name) continue;
    for (const std::string& type : camera.model_types) {
      if (std::find(wanted.begin(), wanted.end(), type) != wanted.end()) return "";
      found.push_back(Quote(type));
    }
  }
  if (found.empty()) return "";
  std::string hint = "; camera '" + name + "' has " +
                     (found.size() == 1 ? "a model of type " : "models of types ");
  for (size_t k = 0; k < found.size(); ++k) hint += (k == 0 ? "" : ", ") + found[k];
  hint += ", expected '" + wanted[0] + "'";
  if (wanted.size() > 1) hint += " or '" + wanted[1] + "'";
  return hint;
}

void RequireFinite(double value, const char* name, const std::string& where) {
  if (!std::isfinite(value)) {
    throw InputError(where + ": camera intrinsic " + name + " is not finite");
  }
}

void RequirePrincipalPointNear(double value, double centre, unsigned size, const char* name,
                                const char* dimension, unsigned width, unsigned height,
                                const std::string& where) {
  if (!(std::abs(value - centre) <= kMaxPrincipalPointOffsetImageSizes * size)) {
    std::ostringstream message;
    message << where << ": camera intrinsic " << name << " = " << value << " px is more than "
            << kMaxPrincipalPointOffsetImageSizes << " image " << dimension
            << " from the centre of a " << width << "x" << height << " image";
    throw InputError(message.str());
  }
}

void RequirePrincipalPointInRange(const CameraIntrinsics& intrinsics, unsigned width,
                                  unsigned height, const std::string& where) {
  RequirePrincipalPointNear(intrinsics.u0, width / 2.0, width, "u0", "widths", width, height,
                            where);
  RequirePrincipalPointNear(intrinsics.v0, height / 2.0, height, "v0", "heights", width, height,
                            where);
}

// A lens model fitted inside an image may fold over outside it; one that folds inside the
// image (or has no inverse there) cannot be the lens: every pixel of a grid over the image,
// its border included, must undistort, and back to the same pixel.
void RequireInvertibleOverImage(const CameraIntrinsics& intrinsics, unsigned width, unsigned height,
                                const std::string& where) {
  if (!Distorts(intrinsics.distortion)) return;
  constexpr int kSteps = 16;
  for (int i = 0; i <= kSteps; ++i) {
    for (int j = 0; j <= kSteps; ++j) {
      const Eigen::Vector2d pixel((width - 1.0) * i / kSteps, (height - 1.0) * j / kSteps);
      const Eigen::Vector2d xy = PixelToNormalized(intrinsics, pixel);
      const Eigen::Vector2d back = ProjectToPixel(intrinsics, {xy.x(), xy.y(), 1.0});
      if (!xy.allFinite() || !((back - pixel).norm() <= 1e-6)) {
        std::ostringstream message;
        message << where << ": the " << DistortionModelName(intrinsics.distortion.model)
                << " distortion has no inverse at pixel (" << pixel.x() << ", " << pixel.y()
                << ") of the " << width << "x" << height
                << " image (the model folds over there): these coefficients do not describe "
                   "a lens over this image";
        throw InputError(message.str());
      }
    }
  }
}

}  // namespace

LensDistortion VispDistortion(double kud, double kdu) {
  LensDistortion distortion;
  distortion.model = DistortionModel::kVisp;
  distortion.coefficients[0] = kud;
  distortion.kdu = kdu;
  return distortion;
}

namespace {

// Every check of ValidateIntrinsics but the lens's inverse over the image (the costly one).
void ValidateValues(const CameraIntrinsics& intrinsics, const std::string& where) {
  RequireFinite(intrinsics.px, "px", where);
  RequireFinite(intrinsics.py, "py", where);
  RequireFinite(intrinsics.u0, "u0", where);
  RequireFinite(intrinsics.v0, "v0", where);
  const int coefficient_count = DistortionCoefficientCount(intrinsics.distortion.model);
  for (int k = 0; k < coefficient_count; ++k) {
    if (!std::isfinite(intrinsics.distortion.coefficients[k])) {
      throw InputError(where + ": distortion coefficient " + std::to_string(k + 1) + " of " +
                       DistortionModelName(intrinsics.distortion.model) + " is not finite");
    }
  }
  RequireFinite(intrinsics.distortion.kdu, "kdu", where);
  if (!(intrinsics.px > 0.0) || !(intrinsics.py > 0.0)) {
    std::ostringstream message;
    message << where << ": camera intrinsics need px > 0 and py > 0, got px = " << intrinsics.px
            << ", py = " << intrinsics.py;
    throw InputError(message.str());
  }
  for (const auto& [name, value] : {std::pair<const char*, double>{"px", intrinsics.px},
                                    std::pair<const char*, double>{"py", intrinsics.py}}) {
    if (value < kMinFocalLengthPx || value > kMaxFocalLengthPx) {
      std::ostringstream message;
      message << where << ": camera intrinsic " << name << " = " << value << " px is outside "
              << kMinFocalLengthPx << ".." << kMaxFocalLengthPx << " px";
      throw InputError(message.str());
    }
  }
  const double ratio = intrinsics.px / intrinsics.py;
  if (ratio > kMaxFocalLengthRatio || ratio < 1.0 / kMaxFocalLengthRatio) {
    std::ostringstream message;
    message << where << ": camera intrinsics px = " << intrinsics.px << " and py = "
            << intrinsics.py << " differ by more than a factor " << kMaxFocalLengthRatio;
    throw InputError(message.str());
  }
  if (intrinsics.image_width != 0 || intrinsics.image_height != 0) {
    RequirePrincipalPointInRange(intrinsics, intrinsics.image_width, intrinsics.image_height,
                                 where);
  }
  for (const auto& [name, value] : {std::pair<const char*, double>{"u0", intrinsics.u0},
                                    std::pair<const char*, double>{"v0", intrinsics.v0}}) {
    if (std::abs(value) > kMaxPrincipalPointPx) {
      std::ostringstream message;
      message << where << ": camera intrinsic " << name << " = " << value << " px is beyond +-"
              << kMaxPrincipalPointPx << " px";
      throw InputError(message.str());
    }
  }
}

}  // namespace

const CameraIntrinsics& ValidateIntrinsics(const CameraIntrinsics& intrinsics,
                                           const std::string& where) {
  ValidateValues(intrinsics, where);
  if (intrinsics.image_width != 0 || intrinsics.image_height != 0) {
    RequireInvertibleOverImage(intrinsics, intrinsics.image_width, intrinsics.image_height, where);
  }
  return intrinsics;
}

void ValidateIntrinsicsForImage(const CameraIntrinsics& intrinsics, int image_width,
                                int image_height, const std::string& image_name) {
  ValidateValues(intrinsics, image_name);
  CheckImageSize(intrinsics, image_width, image_height, image_name);
  RequirePrincipalPointInRange(intrinsics, static_cast<unsigned>(image_width),
                               static_cast<unsigned>(image_height), image_name);
  // Per image, the lens's inverse over the image is checked only for intrinsics that state no
  // size: the ones that state it were checked over it when read (every reader ends in
  // ValidateIntrinsics), and this runs for every image of a servo.
  if (intrinsics.image_width == 0 && intrinsics.image_height == 0) {
    RequireInvertibleOverImage(intrinsics, static_cast<unsigned>(image_width),
                               static_cast<unsigned>(image_height), image_name);
  }
}

CameraIntrinsics LoadCameraIntrinsicsXml(const std::string& path, const std::string& camera_name,
                                         unsigned image_width, unsigned image_height,
                                         ProjectionModel model) {
  if (!std::ifstream(path).good()) {
    throw InputError(path + ": cannot open the camera XML file");
  }
  std::error_code ignored;
  if (std::filesystem::is_directory(path, ignored)) {
    throw InputError(path + ": cannot open the camera XML file: it is a folder");
  }
  const std::vector<CameraXmlEntry> cameras_in_file = ScanCameraXml(ReadFileText(path), path);
  // ViSP's parser throws "Camera parameter px = 0" on a tiny focal length: name the line.
  for (const CameraXmlEntry& camera : cameras_in_file) {
    if (camera.name != camera_name) continue;
    for (const CameraXmlEntry::FocalLength& focal : camera.focal_lengths) {
      if (focal.value > 0.0 &&
          !(focal.value >= kMinFocalLengthPx && focal.value <= kMaxFocalLengthPx)) {
        std::ostringstream message;
        message << path << ":" << focal.line << ": <" << focal.element << ">: " << focal.value
                << " pixels is outside [" << kMinFocalLengthPx << ", " << kMaxFocalLengthPx
                << "]";
        throw InputError(message.str());
      }
    }
  }
  if (camera_name.empty()) {
    throw InputError(path + ": no camera name given (ViSP's parser needs one)");
  }
  std::vector<vpCameraParameters::vpCameraParametersProjType> attempts;
  if (model != ProjectionModel::kWithoutDistortion) {
    attempts.push_back(vpCameraParameters::perspectiveProjWithDistortion);
  }
  if (model != ProjectionModel::kWithDistortion) {
    attempts.push_back(vpCameraParameters::perspectiveProjWithoutDistortion);
  }
  ParseResult parsed;
  try {
    for (const auto attempt : attempts) {
      parsed = Parse(path, camera_name, image_width, image_height, attempt);
      if (parsed.ok) break;
    }
  } catch (const InputError& error) {
    // ViSP's parser may throw on a type it does not know: say which type the file has.
    throw InputError(error.what() + ModelTypeHint(cameras_in_file, camera_name, model));
  }
  if (!parsed.ok) {
    std::ostringstream message;
    message << path << ": no camera named '" << camera_name << "'";
    if (image_width != 0 || image_height != 0) {
      message << " for images of " << image_width << "x" << image_height;
    }
    message << " with a "
            << (model == ProjectionModel::kWithDistortion      ? "perspectiveProjWithDistortion"
                : model == ProjectionModel::kWithoutDistortion ? "perspectiveProjWithoutDistortion"
                                                               : "perspective")
            << " model";
    const long same_name =
        std::count(parsed.names_in_file.begin(), parsed.names_in_file.end(), camera_name);
    if (parsed.names_in_file.empty()) {
      message << " (found no camera in the file)";
    } else if (same_name > 1 && image_width == 0 && image_height == 0) {
      message << " (the file has " << same_name << " cameras named '" << camera_name
              << "': choose one by its image size)";
    } else {
      message << " (cameras in the file:";
      for (const std::string& name : parsed.names_in_file) message << " '" << name << "'";
      message << ")";
    }
    message << ModelTypeHint(cameras_in_file, camera_name, model);
    throw InputError(message.str());
  }
  CameraIntrinsics intrinsics;
  intrinsics.px = parsed.camera.get_px();
  intrinsics.py = parsed.camera.get_py();
  intrinsics.u0 = parsed.camera.get_u0();
  intrinsics.v0 = parsed.camera.get_v0();
  if (parsed.camera.get_projModel() == vpCameraParameters::perspectiveProjWithDistortion) {
    intrinsics.distortion = VispDistortion(parsed.camera.get_kud(), parsed.camera.get_kdu());
  }
  intrinsics.image_width = parsed.width;
  intrinsics.image_height = parsed.height;
  return ValidateIntrinsics(intrinsics, path + ": camera '" + camera_name + "'");
}

CameraIntrinsics MakeIntrinsicsWithoutDistortion(double px, double py, double u0, double v0) {
  CameraIntrinsics intrinsics;
  intrinsics.px = px;
  intrinsics.py = py;
  intrinsics.u0 = u0;
  intrinsics.v0 = v0;
  return ValidateIntrinsics(intrinsics, "intrinsics");
}

Eigen::Vector2d ProjectToPixel(const CameraIntrinsics& intrinsics, const Eigen::Vector3d& c_p) {
  if (!(c_p.z() > 0.0)) {
    return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  const Eigen::Vector2d distorted = Distort(intrinsics.distortion, c_p.head<2>() / c_p.z());
  return {intrinsics.u0 + intrinsics.px * distorted.x(),
          intrinsics.v0 + intrinsics.py * distorted.y()};
}

Eigen::Vector2d PixelToNormalized(const CameraIntrinsics& intrinsics, const Eigen::Vector2d& uv) {
  return Undistort(intrinsics.distortion, {(uv.x() - intrinsics.u0) / intrinsics.px,
                                           (uv.y() - intrinsics.v0) / intrinsics.py});
}

void CheckImageSize(const CameraIntrinsics& intrinsics, int image_width, int image_height,
                    const std::string& image_name) {
  if (intrinsics.image_width == 0 && intrinsics.image_height == 0) return;
  if (static_cast<unsigned>(image_width) != intrinsics.image_width ||
      static_cast<unsigned>(image_height) != intrinsics.image_height) {
    std::ostringstream message;
    message << image_name << ": image is " << image_width << "x" << image_height
            << " but the camera intrinsics are for " << intrinsics.image_width << "x"
            << intrinsics.image_height;
    throw InputError(message.str());
  }
}

}  // namespace eyeloop::vision
