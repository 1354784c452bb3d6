// camera_info_t (messages/camera_info_t.lcm) to and from eyeloop's camera model
// (vision/camera_intrinsics.h): what a camera node says about its images' intrinsics.
#pragma once

#include "vision/camera_intrinsics.h"

#include <eyeloop_msgs/camera_info_t.hpp>

#include <cstdint>
#include <string>

namespace eyeloop::messages {

/// The camera_info_t of `session_id`'s images of width x height pixels through `intrinsics`
/// (whose own image size, when stated, is not used: the images' is), stamped `utime`. ViSP's
/// kdu, which eyeloop never uses, is not carried.
eyeloop_msgs::camera_info_t CameraInfoMessage(const vision::CameraIntrinsics& intrinsics, int width,
                                              int height, const std::string& session_id,
                                              std::int64_t utime);

/// The intrinsics a camera_info_t states, with its image size.
/// @throws InputError naming the field: the distortion model is not a DISTORTION_*, the size is
///         outside [kMinImageSide, kMaxImageSide] (messages/validated_decode.h), or the values
///         fail vision::ValidateIntrinsics for that size.
vision::CameraIntrinsics IntrinsicsOfCameraInfo(const eyeloop_msgs::camera_info_t& message);

}  // namespace eyeloop::messages
