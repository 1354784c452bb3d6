// camera_image_t (messages/camera_image_t.lcm) to the grey image the tag estimator takes.
#pragma once

#include "vision/gray_image.h"

#include <eyeloop_msgs/camera_image_t.hpp>

namespace eyeloop::messages {

/// The image of a GRAY8 camera_image_t, rows packed (width bytes each), named "image <seq>".
/// @throws InputError when the message is not GRAY8, its size is not positive, its row_stride is
///         below its width, or it does not hold row_stride x height bytes.
vision::GrayImage DecodeCameraImage(const eyeloop_msgs::camera_image_t& message);

}  // namespace eyeloop::messages
