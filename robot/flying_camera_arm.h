// ViSP's free-flying camera (vpSimulatorCamera) as the arm `eyeloop robot --driver
// visp-camera-sim` drives (sim/arm.h): a body that takes any twist, without joints, kinematic
// chain or joint limits; only vpRobot's speed limits. It carries the rendered camera at the true
// eMc like an arm's flange does (an identity eMc makes it the camera itself).
//
// Frames: f ViSP's world frame (the simulator's w), e the flying body (ViSP's camera frame c of
// vpSimulatorCamera, the frame its CAMERA_FRAME twists are expressed in). Its "joints" are the
// body's pose fMe as six numbers: the translation (m) then the rotation vector theta*u (rad), as
// vpPoseVector has them; their velocities are those numbers' rates over the last step.
#pragma once

#include "robot/visp_arm.h"

#include <memory>

namespace eyeloop::robot {

/// The flying body at the pose `start` (t, theta*u: m, rad), at rest. Each Step(dt) applies the
/// last twist for dt seconds (ViSP integrates it on SE(3), vpExponentialMap), within the speed
/// limits of vpRobot (translation and rotation scaled down together, counted once per twist).
/// @throws InputError when `start` is not finite or its rotation angle exceeds pi.
std::unique_ptr<DriverArm> MakeFlyingCameraArm(const sim::Vector6d& start);

}  // namespace eyeloop::robot
