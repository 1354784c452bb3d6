// Whether two camera models describe the same camera: a consumer's own intrinsics (the servo's
// --intrinsics, calibrate's) against those a camera node states for its images
// (messages/camera_info_t.lcm). Two files of one calibration (a ViSP XML and its OpenCV YAML,
// say) print their numbers to different digits, so the models are compared by what they do,
// pixels, rather than by their numbers.
#pragma once

#include "vision/camera_intrinsics.h"

#include <optional>
#include <string>

namespace eyeloop::vision {

/// Two models agree when, over a 9 x 9 grid of the image's pixels (border included), the ray
/// through a pixel in one model projects in the other within this many pixels. A model error
/// of 0.05 px biases a tag pose far less than its detection noise (about 0.1 px).
inline constexpr double kIntrinsicsAgreementPx = 0.05;

/// Why `own` (this node's model) does not describe the images `camera` states intrinsics for
/// (their size in camera.image_width x image_height, which must be stated); none when it does.
/// The reason names the image size, or the largest pixel discrepancy and where it is, and both
/// models, e.g. "the camera's images are 1280x720 but this node's intrinsics are for 640x480",
/// "the camera's intrinsics (px 610, py 610, u0 320, v0 240, no distortion) and this node's
/// (px 600, ...) differ by up to 6.67 px, at pixel (0, 0)". When `own` states no image size, any
/// size agrees. A pixel that either lens model cannot invert is a disagreement.
std::optional<std::string> IntrinsicsDisagreement(const CameraIntrinsics& own,
                                                  const CameraIntrinsics& camera);

/// "px 600, py 600, u0 320, v0 240, no distortion": a model in one line.
std::string IntrinsicsSummary(const CameraIntrinsics& intrinsics);

}  // namespace eyeloop::vision
