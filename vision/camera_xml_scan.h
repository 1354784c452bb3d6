// A ViSP camera XML file read without ViSP's parser, for what that parser does not say: its
// numbers are read loosely ("<px>5abc</px>" is 5), and when a camera's model has another type
// than the one asked for it reports only that no camera matched.
#pragma once

#include <string>
#include <vector>

namespace eyeloop::vision {

/// One <camera> element of a ViSP camera XML file.
struct CameraXmlEntry {
  std::string name;                      ///< its <name>
  std::vector<std::string> model_types;  ///< the <type> of each of its <model> elements
  int line = 0;                          ///< the line of its <camera> tag (1-based)
  /// Each <px> and <py> of its models: the element's name, its value (pixels) and its line.
  struct FocalLength {
    std::string element;
    double value = 0.0;
    int line = 0;
  };
  std::vector<FocalLength> focal_lengths;
};

/// The cameras of the camera XML text `text`, after checking that every numeric element (px,
/// py, u0, v0, kud, kdu, image_width, image_height, subsampling_width, subsampling_height) holds
/// one number and nothing else (white space around it allowed; the sizes a non-negative
/// integer). XML comments are skipped.
/// @param path  the file, the prefix of every message.
/// @throws InputError "<path>:<line>: <px>: '5abc' is not a number" (or "... is not a
///         non-negative integer").
std::vector<CameraXmlEntry> ScanCameraXml(const std::string& text, const std::string& path);

}  // namespace eyeloop::vision
