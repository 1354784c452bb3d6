// The simulator's camera and tag as the commands' defaults (--sim-camera, and servo's and
// simrobot's intrinsics when none are given). Apart from app/option_groups.h, whose options
// every command takes, because these link the simulator (and through it ViSP's vision stack),
// which the light `eyeloop` executable must not load (docs/benchmarks/startup.md).
#pragma once

#include "vision/apriltag_estimator.h"
#include "vision/camera_intrinsics.h"

namespace eyeloop::app {

/// The simulator's camera (sim/target_camera.h): 640x480, px = py = 600, principal point
/// (320, 240), without distortion, image size set.
vision::CameraIntrinsics SimulatorCameraIntrinsics();
/// The simulator's tag (sim/target_camera.h): 36h11 id 0, 0.08 m.
vision::AprilTagOptions SimulatorTag();

}  // namespace eyeloop::app
