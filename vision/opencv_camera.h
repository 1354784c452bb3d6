// eyeloop's camera model (vision/camera_intrinsics.h) in OpenCV's terms, for the OpenCV
// functions that take a camera matrix and distortion coefficients (solvePnP, projectPoints,
// aruco's interpolateCornersCharuco). Internal to eyeloop::vision's .cc files: not installed.
#pragma once

#include "vision/camera_intrinsics.h"

#include <opencv2/core.hpp>

#include <optional>

namespace eyeloop::vision {

/// [px 0 u0; 0 py v0; 0 0 1].
cv::Matx33d OpenCvCameraMatrix(const CameraIntrinsics& intrinsics);

/// The lens's coefficients in OpenCV's pinhole distortion model (k1 k2 p1 p2 k3 k4 k5 k6 s1 s2
/// s3 s4): none as zeros, ViSP's kud as k1 (ViSP's kud model is OpenCV's with k1 = kud alone),
/// OpenCV's radial-tangential model as is. Empty for the equidistant fisheye model, which
/// OpenCV's pinhole functions do not have.
std::optional<cv::Mat> OpenCvDistortionCoefficients(const CameraIntrinsics& intrinsics);

}  // namespace eyeloop::vision
