// The value of an --intrinsics PX,PY,U0,V0 option: a pinhole camera without distortion.
#pragma once

#include "vision/camera_intrinsics.h"

#include <string>

namespace eyeloop::app {

/// Intrinsics without distortion from "PX,PY,U0,V0" (pixels).
/// @throws InputError "--intrinsics: ..." when the text is not four numbers or they are invalid.
vision::CameraIntrinsics ParseIntrinsicsOption(const std::string& text);

}  // namespace eyeloop::app
