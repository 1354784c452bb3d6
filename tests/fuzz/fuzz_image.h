// The image fuzzers' input layout: width - 1 and height - 1 in the first two bytes (so 1..64 px),
// a setting byte, then the pixels, repeated when short, so that a few bytes make an image.
#pragma once

#include "vision/gray_image.h"

#include <cstddef>
#include <cstdint>

namespace eyeloop::fuzz {

constexpr size_t kImageHeaderBytes = 3;

/// The image `data` describes. Precondition: size > kImageHeaderBytes.
inline vision::GrayImage FuzzImage(const std::uint8_t* data, size_t size) {
  vision::GrayImage image;
  image.width = 1 + data[0] % 64;
  image.height = 1 + data[1] % 64;
  image.name = "fuzz";
  const std::uint8_t* pixels = data + kImageHeaderBytes;
  const size_t pixel_bytes = size - kImageHeaderBytes;
  image.pixels.resize(static_cast<size_t>(image.width) * static_cast<size_t>(image.height));
  for (size_t k = 0; k < image.pixels.size(); ++k) image.pixels[k] = pixels[k % pixel_bytes];
  return image;
}

/// The setting byte.
inline std::uint8_t FuzzImageSetting(const std::uint8_t* data) { return data[2]; }

}  // namespace eyeloop::fuzz
