// An 8-bit grey image as the target estimators take it, and reading one from a file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace eyeloop::vision {

/// An 8-bit grey image, row-major, row 0 at the top: pixel (u, v) (column u, row v) is
/// `pixels[v * width + u]`.
struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
  /// Where the image came from (its file name), to name it in messages.
  std::string name;
};

/// Reads an image file in any format OpenCV's imread knows (PNG, JPEG, PGM, TIFF, ...),
/// converting colour or 16-bit images to 8-bit grey.
/// @throws InputError "<path>: ..." when the file cannot be opened or is not a readable image.
GrayImage ReadGrayImage(const std::string& path);

/// Writes `image` to `path` in the format its extension names (.png, .pgm, ...), with OpenCV's
/// imwrite.
/// @throws InputError "<path>: ..." when the image is malformed or cannot be written.
void WriteGrayImage(const std::string& path, const GrayImage& image);

/// @throws InputError naming `image.name` unless width, height > 0 and the pixel count matches.
void ValidateGrayImage(const GrayImage& image);

}  // namespace eyeloop::vision
