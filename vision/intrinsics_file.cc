#include "vision/intrinsics_file.h"

#include "core/file_io.h"
#include "core/input_error.h"
#include "core/text.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <vector>

namespace eyeloop::vision {
namespace {

// The largest intrinsics file read, bytes: a camera XML with a few calibrations is a few kB.
constexpr std::size_t kMaxIntrinsicsFileBytes = std::size_t{1} << 20;

// OpenCV's coefficient counts: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tau_x tau_y]]]].
constexpr int kTiltedSensorCount = 14;

// OpenCV 4.6's FileStorage parser crashes (a null dereference) on some files with NUL or
// invalid UTF-8 bytes (found by camera_intrinsics_fuzzer). Intrinsics files are text: every line
// must be printable ASCII or well-formed UTF-8 (tabs and a carriage return allowed) before OpenCV
// sees it.
void RequireText(std::string_view text, const std::string& path) {
  int line_number = 0;
  for (std::string_view line : Split(text, '\n')) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::string visible(line);
    std::replace(visible.begin(), visible.end(), '\t', ' ');
    if (Printable(visible) != visible) {
      throw InputError(FileAndLine(path, line_number) +
                       ": not text (a NUL, control or invalid UTF-8 byte): " + Quote(line));
    }
  }
}

// OpenCV 4.6's YAML parser loops forever on a malformed %YAML directive ("%YAML:1.!o..."), and
// on a mapping key that is empty (a line whose first character but blanks is ':'; with other
// text around it the same key made it throw std::length_error), all found by
// camera_intrinsics_fuzzer: both are refused, naming the line, before OpenCV reads the file.
// So is a first key that is indented: after a %YAML directive, an indented top-level map and a
// later line less indented with "---" in it ("x---") make it loop forever too (the fuzzer's
// third hang); no tool writes a camera file's top-level keys anywhere but at the line's start.
// And so is a line that starts with '-' but is not the document marker "---" alone ("----t"
// then "-" loops: the fourth): a camera file's top level is a map, never a sequence. A camera
// file is one document: a second one ("..." then "---", or "---" after a key) is refused, as
// every rule above would otherwise apply to the first document only (a review's finding: an
// indented key in a second document loops again).
void RequireYamlKeys(std::string_view text, const std::string& path) {
  int line_number = 0;
  bool first_key_seen = false;
  for (std::string_view line : Split(text, '\n')) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!line.empty() && line[0] == '-' &&
        line.substr(0, line.find_last_not_of(" \t") + 1) != "---") {
      throw InputError(FileAndLine(path, line_number) +
                       ": a line starting with '-' that is not the document marker '---' (a "
                       "camera file's top level is a map): " +
                       Quote(line));
    }
    const size_t content = line.find_first_not_of(" \t");
    // One document: a document marker only before the first key, alone at the line's start,
    // and no document end ("...") with another document after it.
    if (content != std::string_view::npos &&
        (line.substr(content, 3) == "---" || line.substr(content, 3) == "...")) {
      const std::string_view marker = line.substr(0, line.find_last_not_of(" \t") + 1);
      if (marker != "---" || first_key_seen) {
        throw InputError(FileAndLine(path, line_number) +
                         ": a second YAML document, or a document marker that is not '---' "
                         "alone before the first key (a camera file is one document): " +
                         Quote(line));
      }
      continue;
    }
    if (!first_key_seen && content != std::string_view::npos && line[content] != '#' &&
        line[content] != '%') {
      first_key_seen = true;
      if (content > 0) {
        throw InputError(FileAndLine(path, line_number) +
                         ": the first key is indented (a camera file's top-level keys start "
                         "their line): " +
                         Quote(line));
      }
    }
    if (line.substr(0, 5) == "%YAML") {
      const std::string_view version = line.substr(std::min<size_t>(6, line.size()));
      const bool well_formed = line.size() > 6 && (line[5] == ':' || line[5] == ' ') &&
                               version.find_first_not_of("0123456789.") == std::string_view::npos &&
                               std::count(version.begin(), version.end(), '.') == 1 &&
                               version.front() != '.' && version.back() != '.';
      if (!well_formed) {
        throw InputError(FileAndLine(path, line_number) +
                         ": not a %YAML directive (e.g. %YAML:1.0): " + Quote(line));
      }
      continue;
    }
    const size_t first = line.find_first_not_of(" \t");
    if (first != std::string_view::npos && line[first] == ':') {
      throw InputError(FileAndLine(path, line_number) + ": a YAML key is empty: " + Quote(line));
    }
  }
}

std::string_view FirstContent(std::string_view text) {
  text = WithoutByteOrderMark(text);
  const size_t start = text.find_first_not_of(" \t\r\n");
  return start == std::string_view::npos ? std::string_view{} : text.substr(start);
}

// A numeric matrix of a FileStorage node: OpenCV's !!opencv-matrix or ROS's {rows, cols, data}
// (both a map of rows, cols and a data sequence).
struct MatrixField {
  int rows = 0;
  int cols = 0;
  std::vector<double> data;
};

class FieldReader {
 public:
  FieldReader(const cv::FileNode& root, std::string path) : root_(root), path_(std::move(path)) {}

  bool Has(const char* name) const { return !root_[name].empty() && !root_[name].isNone(); }

  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(path_ + ": " + problem);
  }

  MatrixField Matrix(const char* name) const {
    const cv::FileNode node = root_[name];
    if (node.empty() || node.isNone()) Fail(std::string("no field '") + name + "'");
    MatrixField matrix;
    const cv::FileNode data = node.isMap() ? node["data"] : node;
    if (!data.isSeq()) {
      Fail(std::string("field '") + name + "' is not a matrix (rows, cols and a data sequence)");
    }
    for (const cv::FileNode& element : data) {
      if (!element.isReal() && !element.isInt()) {
        Fail(std::string("field '") + name + "' has an element that is not a number");
      }
      matrix.data.push_back(static_cast<double>(element));
    }
    if (node.isMap()) {
      matrix.rows = Integer(node, "rows", name);
      matrix.cols = Integer(node, "cols", name);
      if (static_cast<long long>(matrix.rows) * matrix.cols !=
          static_cast<long long>(matrix.data.size())) {
        std::ostringstream message;
        message << "field '" << name << "' says " << matrix.rows << "x" << matrix.cols
                << " but has " << matrix.data.size() << " values";
        Fail(message.str());
      }
    } else {
      matrix.rows = 1;
      matrix.cols = static_cast<int>(matrix.data.size());
    }
    for (const double value : matrix.data) {
      if (!std::isfinite(value)) Fail(std::string("field '") + name + "' has a value not finite");
    }
    return matrix;
  }

  unsigned ImageSide(const char* name) const {
    const int value = Integer(root_, name, nullptr);
    if (value < 1 || value > 1 << 16) {
      Fail(std::string("field '") + name + "' = " + std::to_string(value) +
           " is not an image size in pixels (1..65536)");
    }
    return static_cast<unsigned>(value);
  }

  std::string Text(const char* name) const {
    const cv::FileNode node = root_[name];
    if (!node.isString()) Fail(std::string("field '") + name + "' is not a string");
    return node.string();
  }

  int Integer(const cv::FileNode& parent, const char* name, const char* within) const {
    const cv::FileNode node = parent[name];
    const std::string field =
        within == nullptr ? std::string(name) : std::string(within) + "." + name;
    if (!node.isInt()) Fail("field '" + field + "' is missing or not an integer");
    return static_cast<int>(node);
  }

 private:
  cv::FileNode root_;
  std::string path_;
};

// The camera matrix [px 0 u0; 0 py v0; 0 0 1]; eyeloop's model has no skew.
void ReadCameraMatrix(const FieldReader& fields, CameraIntrinsics* intrinsics) {
  const MatrixField k = fields.Matrix("camera_matrix");
  if (k.rows != 3 || k.cols != 3 || k.data.size() != 9) {
    fields.Fail("field 'camera_matrix' is " + std::to_string(k.rows) + "x" +
                std::to_string(k.cols) + ", expected 3x3");
  }
  if (k.data[1] != 0.0) {
    fields.Fail("camera_matrix has a skew term of " + ShortNumber(k.data[1]) +
                " (eyeloop's camera model has square pixel axes)");
  }
  if (k.data[3] != 0.0 || k.data[6] != 0.0 || k.data[7] != 0.0 || k.data[8] != 1.0) {
    fields.Fail("camera_matrix is not of the form [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  intrinsics->px = k.data[0];
  intrinsics->u0 = k.data[2];
  intrinsics->py = k.data[4];
  intrinsics->v0 = k.data[5];
}

void SetCoefficients(const std::vector<double>& values, DistortionModel model,
                     CameraIntrinsics* intrinsics) {
  intrinsics->distortion.model = model;
  for (size_t k = 0; k < values.size() && k < intrinsics->distortion.coefficients.size(); ++k) {
    intrinsics->distortion.coefficients[k] = values[k];
  }
}

// An OpenCV-ordered coefficient vector of 4, 5, 8, 12 or 14 values (the 14-value tilt terms
// must be 0), or an equidistant lens's 4.
void ReadCoefficients(const FieldReader& fields, const char* name, bool equidistant,
                      CameraIntrinsics* intrinsics) {
  const MatrixField d = fields.Matrix(name);
  if (d.rows != 1 && d.cols != 1 && !d.data.empty()) {
    fields.Fail(std::string("field '") + name + "' is " + std::to_string(d.rows) + "x" +
                std::to_string(d.cols) + ", expected one row or one column");
  }
  const size_t count = d.data.size();
  if (equidistant) {
    if (count != 4) {
      fields.Fail(std::string("field '") + name + "' has " + std::to_string(count) +
                  " values; the equidistant (fisheye) model has 4 (k1 k2 k3 k4)");
    }
    SetCoefficients(d.data, DistortionModel::kEquidistant, intrinsics);
    return;
  }
  if (count == 0) return;
  if (count != 4 && count != 5 && count != 8 && count != 12 && count != kTiltedSensorCount) {
    fields.Fail(std::string("field '") + name + "' has " + std::to_string(count) +
                " values; OpenCV's model has 4, 5, 8, 12 or 14 (k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 "
                "s2 s3 s4 [tau_x tau_y]]]])");
  }
  if (count == kTiltedSensorCount && (d.data[12] != 0.0 || d.data[13] != 0.0)) {
    fields.Fail(std::string("field '") + name +
                "' has tilted-sensor terms tau_x, tau_y that are not 0 (not supported)");
  }
  SetCoefficients(d.data, DistortionModel::kRadialTangential, intrinsics);
}

void ReadImageSize(const FieldReader& fields, bool required, CameraIntrinsics* intrinsics) {
  if (!required && !fields.Has("image_width") && !fields.Has("image_height")) return;
  intrinsics->image_width = fields.ImageSide("image_width");
  intrinsics->image_height = fields.ImageSide("image_height");
}

// Parses `text` with OpenCV's FileStorage and runs `read` on its root; every exception OpenCV's
// parser lets escape becomes an InputError naming the file.
template <typename Read>
CameraIntrinsics ReadStorage(const std::string& text, const std::string& path, Read read) {
  RequireText(WithoutByteOrderMark(text), path);
  try {
    const std::string_view content = FirstContent(text);
    const int format = !content.empty() && content.front() == '<' ? cv::FileStorage::FORMAT_XML
                                                                  : cv::FileStorage::FORMAT_YAML;
    // OpenCV reads YAML from memory only after a %YAML directive, which ROS's files lack.
    std::string document(WithoutByteOrderMark(text));
    if (format == cv::FileStorage::FORMAT_YAML && content.substr(0, 5) != "%YAML") {
      document = "%YAML:1.0\n" + document;
    }
    if (format == cv::FileStorage::FORMAT_YAML) RequireYamlKeys(WithoutByteOrderMark(text), path);
    const cv::FileStorage storage(document,
                                  cv::FileStorage::READ | cv::FileStorage::MEMORY | format);
    if (!storage.isOpened()) throw InputError(path + ": cannot parse the file");
    CameraIntrinsics intrinsics;
    read(storage.root(), FieldReader(storage.root(), path), &intrinsics);
    return intrinsics;
  } catch (const cv::Exception& error) {
    throw InputError(path + ": cannot parse the file (OpenCV: " + error.msg + ")");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& error) {
    // OpenCV 4.6's parser lets std::length_error escape on some malformed keys (found by
    // camera_intrinsics_fuzzer): that too is a file it cannot parse.
    throw InputError(path + ": cannot parse the file (OpenCV's parser: " + error.what() + ")");
  }
}

void ReadOpenCvStorage(const cv::FileNode& root, const FieldReader& fields,
                       CameraIntrinsics* intrinsics) {
  ReadCameraMatrix(fields, intrinsics);
  bool equidistant = false;
  if (fields.Has("distortion_model")) {
    const std::string model = fields.Text("distortion_model");
    equidistant = model == "equidistant" || model == "fisheye";
    if (!equidistant && model != "plumb_bob" && model != "rational_polynomial" &&
        model != "radial_tangential") {
      fields.Fail("distortion_model " + Quote(model) +
                  " is not one eyeloop knows (plumb_bob, rational_polynomial, equidistant)");
    }
  }
  if (fields.Has("fisheye_model")) {
    equidistant = equidistant || fields.Integer(root, "fisheye_model", nullptr) != 0;
  }
  if (fields.Has("distortion_coefficients")) {
    ReadCoefficients(fields, "distortion_coefficients", equidistant, intrinsics);
  } else if (equidistant) {
    fields.Fail("no field 'distortion_coefficients' for the equidistant model");
  }
  ReadImageSize(fields, false, intrinsics);
}

void ReadRosCameraInfo(const cv::FileNode& /*root*/, const FieldReader& fields,
                       CameraIntrinsics* intrinsics) {
  ReadCameraMatrix(fields, intrinsics);
  ReadImageSize(fields, true, intrinsics);
  const std::string model =
      fields.Has("distortion_model") ? fields.Text("distortion_model") : "plumb_bob";
  if (model != "plumb_bob" && model != "rational_polynomial" && model != "equidistant") {
    fields.Fail("distortion_model " + Quote(model) +
                " is not one eyeloop knows (plumb_bob, rational_polynomial, equidistant)");
  }
  if (fields.Has("distortion_coefficients")) {
    const size_t count = fields.Matrix("distortion_coefficients").data.size();
    if (model == "plumb_bob" && count != 5 && count != 0) {
      fields.Fail("a plumb_bob model has 5 distortion coefficients (k1 k2 p1 p2 k3), got " +
                  std::to_string(count));
    }
    if (model == "rational_polynomial" && count != 8) {
      fields.Fail(
          "a rational_polynomial model has 8 distortion coefficients (k1 k2 p1 p2 "
          "k3 k4 k5 k6), got " +
          std::to_string(count));
    }
    ReadCoefficients(fields, "distortion_coefficients", model == "equidistant", intrinsics);
  } else if (model != "plumb_bob") {
    fields.Fail("no field 'distortion_coefficients' for the " + model + " model");
  }
}

void RequireSelectedSize(const CameraIntrinsics& intrinsics, const IntrinsicsSelection& selection,
                         const std::string& path) {
  if (selection.image_width == 0 && selection.image_height == 0) return;
  if (intrinsics.image_width == 0 && intrinsics.image_height == 0) return;
  if (intrinsics.image_width != selection.image_width ||
      intrinsics.image_height != selection.image_height) {
    std::ostringstream message;
    message << path << ": the intrinsics are for " << intrinsics.image_width << "x"
            << intrinsics.image_height << " images, not " << selection.image_width << "x"
            << selection.image_height;
    throw InputError(message.str());
  }
}

}  // namespace

std::string IntrinsicsFormatName(IntrinsicsFormat format) {
  switch (format) {
    case IntrinsicsFormat::kVispXml:
      return "ViSP camera XML";
    case IntrinsicsFormat::kOpenCvStorage:
      return "OpenCV FileStorage";
    case IntrinsicsFormat::kRosCameraInfo:
      return "ROS camera_info YAML";
  }
  return "unknown";
}

IntrinsicsFormat DetectIntrinsicsFormat(const std::string& text, const std::string& path) {
  const std::string_view content = FirstContent(text);
  if (!content.empty() && content.front() == '<') {
    return content.find("<opencv_storage") != std::string_view::npos
               ? IntrinsicsFormat::kOpenCvStorage
               : IntrinsicsFormat::kVispXml;
  }
  if (content.substr(0, 5) == "%YAML" ||
      content.find("!!opencv-matrix") != std::string_view::npos) {
    return IntrinsicsFormat::kOpenCvStorage;
  }
  if (content.find("camera_matrix") != std::string_view::npos &&
      content.find("data") != std::string_view::npos) {
    return IntrinsicsFormat::kRosCameraInfo;
  }
  throw InputError(path +
                   ": not a camera intrinsics file (expected a ViSP camera XML, an OpenCV "
                   "FileStorage YAML or XML with camera_matrix, or a ROS camera_info YAML)");
}

CameraIntrinsics LoadIntrinsicsFile(const std::string& path, const IntrinsicsSelection& selection,
                                    IntrinsicsFormat* format_read) {
  const std::string text = ReadFileText(path, kMaxIntrinsicsFileBytes);
  const IntrinsicsFormat format = DetectIntrinsicsFormat(text, path);
  if (format_read != nullptr) *format_read = format;
  if (format == IntrinsicsFormat::kVispXml) {
    return LoadCameraIntrinsicsXml(path, selection.camera_name, selection.image_width,
                                   selection.image_height, selection.model);
  }
  const CameraIntrinsics intrinsics = format == IntrinsicsFormat::kOpenCvStorage
                                          ? ReadStorage(text, path, ReadOpenCvStorage)
                                          : ReadStorage(text, path, ReadRosCameraInfo);
  RequireSelectedSize(intrinsics, selection, path);
  return ValidateIntrinsics(intrinsics, path + " (" + IntrinsicsFormatName(format) + ")");
}

}  // namespace eyeloop::vision
