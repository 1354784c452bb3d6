// The value of --intrinsics FILE|PX,PY,U0,V0: a camera intrinsics file of any format eyeloop
// reads (vision/intrinsics_file.h), or a pinhole camera without distortion given inline.
#pragma once

#include "vision/camera_intrinsics.h"
#include "vision/intrinsics_file.h"

#include <string>

namespace eyeloop::app {

/// The intrinsics `text` gives: four comma-separated numbers PX,PY,U0,V0 (pixels, no
/// distortion, any image size), or the path of a file, its format detected from its content
/// (ViSP camera XML, OpenCV FileStorage YAML/XML, ROS camera_info YAML). `selection` applies to
/// a file only (the camera's name in a ViSP XML, the images' size, the ViSP projection model).
/// `*description`, when given, is set to how a command's progress states what was read, e.g.
/// "camera.yaml (OpenCV FileStorage, 640x480): px 600, py 600, u0 320, v0 240,
/// radial-tangential distortion k1 -0.3" or "--intrinsics: px 600, ..., no distortion".
/// @throws InputError "--intrinsics: ..." when the text is neither, or the file or the values
///         are invalid (naming the file and the field).
vision::CameraIntrinsics ParseIntrinsicsOption(const std::string& text,
                                               const vision::IntrinsicsSelection& selection = {},
                                               std::string* description = nullptr);

}  // namespace eyeloop::app
