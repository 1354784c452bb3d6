// camera_info_t (messages/camera_info_t.lcm) to and from eyeloop's camera model
// (vision/camera_intrinsics.h): what a camera node says about its images' intrinsics.
#pragma once

#include "messages/validated_decode.h"
#include "vision/camera_intrinsics.h"

#include <eyeloop_msgs/camera_info_t.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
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

/// What a camera session stated of its images, judged against a consumer's own model (the
/// servo's, calibrate --lcm-log's).
struct CameraStatement {
  std::string session_id;
  int width = 0;  ///< the images' size it stated, pixels
  int height = 0;
  /// Why the consumer must not use that camera's images: its intrinsics disagree with the
  /// consumer's (vision/intrinsics_agreement.h) or are not valid; none when they agree.
  std::optional<std::string> disagreement;

  /// Why an image of width x height from that camera must not be used: `disagreement`, or a
  /// size other than the one stated; none when it may.
  std::optional<std::string> ForImage(int width, int height) const;
};

/// The statement in the `size` received bytes, against `own`. A camera_info_t that fails
/// validation (DecodeValid) sets `*rejection`, for the caller to count; when it is still a
/// well-formed statement of a session, of this version, it is returned too, its disagreement
/// saying its intrinsics are not valid (that camera's images cannot be trusted either). None
/// when the bytes state nothing.
std::optional<CameraStatement> JudgeCameraInfo(const void* data, std::size_t size,
                                               const vision::CameraIntrinsics& own,
                                               std::optional<Rejection>* rejection);

}  // namespace eyeloop::messages
