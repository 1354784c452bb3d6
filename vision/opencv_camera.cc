#include "vision/opencv_camera.h"

namespace eyeloop::vision {

cv::Matx33d OpenCvCameraMatrix(const CameraIntrinsics& intrinsics) {
  return {intrinsics.px, 0.0, intrinsics.u0, 0.0, intrinsics.py, intrinsics.v0, 0.0, 0.0, 1.0};
}

std::optional<cv::Mat> OpenCvDistortionCoefficients(const CameraIntrinsics& intrinsics) {
  const LensDistortion& lens = intrinsics.distortion;
  switch (lens.model) {
    case DistortionModel::kNone:
      return cv::Mat(cv::Mat::zeros(1, 5, CV_64F));
    case DistortionModel::kVisp: {
      cv::Mat coefficients = cv::Mat::zeros(1, 5, CV_64F);
      coefficients.at<double>(0, 0) = lens.coefficients[0];
      return coefficients;
    }
    case DistortionModel::kRadialTangential:
      return cv::Mat(1, 12, CV_64F, const_cast<double*>(lens.coefficients.data())).clone();
    case DistortionModel::kEquidistant:
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace eyeloop::vision
