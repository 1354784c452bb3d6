#include "messages/image_message.h"

#include "core/input_error.h"

#include <algorithm>
#include <cstdint>
#include <string>

namespace eyeloop::messages {

vision::GrayImage DecodeCameraImage(const eyeloop_msgs::camera_image_t& message) {
  if (message.pixel_format != eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8 ||
      message.width <= 0 || message.height <= 0 || message.row_stride < message.width ||
      static_cast<std::int64_t>(message.data.size()) !=
          static_cast<std::int64_t>(message.row_stride) * message.height) {
    throw InputError("image " + std::to_string(message.seq) +
                     ": not a GRAY8 image of row_stride x height bytes");
  }
  vision::GrayImage image;
  image.width = message.width;
  image.height = message.height;
  image.name = "image " + std::to_string(message.seq);
  if (message.row_stride == message.width) {
    image.pixels.assign(message.data.begin(), message.data.end());  // one copy, no fill
  } else {
    image.pixels.resize(static_cast<size_t>(message.width) * message.height);
    for (int row = 0; row < message.height; ++row) {
      std::copy_n(message.data.begin() + static_cast<std::ptrdiff_t>(row) * message.row_stride,
                  message.width,
                  image.pixels.begin() + static_cast<std::ptrdiff_t>(row) * message.width);
    }
  }
  return image;
}

}  // namespace eyeloop::messages
