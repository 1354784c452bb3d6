#include "app/simulator_defaults.h"

#include "sim/target_camera.h"

namespace eyeloop::app {

vision::CameraIntrinsics SimulatorCameraIntrinsics() {
  const sim::TargetCameraOptions simulator;
  vision::CameraIntrinsics intrinsics = vision::MakeIntrinsicsWithoutDistortion(
      simulator.px, simulator.py, simulator.u0, simulator.v0);
  intrinsics.image_width = static_cast<unsigned>(simulator.width);
  intrinsics.image_height = static_cast<unsigned>(simulator.height);
  return intrinsics;
}

vision::AprilTagOptions SimulatorTag() {
  const sim::TargetCameraOptions simulator;
  vision::AprilTagOptions tag;
  tag.tag_size_m = simulator.tag_size_m;
  tag.tag_id = simulator.tag_id;
  return tag;
}

}  // namespace eyeloop::app
