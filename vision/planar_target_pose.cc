#include "vision/planar_target_pose.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <utility>

namespace eyeloop::vision {
namespace {

// OpenCV's distortion coefficients for cv::solvePnP. ViSP's kud and OpenCV's radial-tangential
// model are OpenCV's own, so solvePnP minimizes the reprojection error in the distorted image.
// OpenCV's solvePnP has no fisheye model: an equidistant lens's points are undistorted in
// place (to the pixels a pinhole camera with the same px, py, u0, v0 would see) and solved
// without distortion.
cv::Mat OpenCvDistortion(const CameraIntrinsics& intrinsics,
                         std::vector<cv::Point2d>* image_points) {
  const LensDistortion& lens = intrinsics.distortion;
  if (lens.model == DistortionModel::kVisp) {
    cv::Mat coefficients = cv::Mat::zeros(1, 5, CV_64F);
    coefficients.at<double>(0, 0) = lens.coefficients[0];
    return coefficients;
  }
  if (lens.model == DistortionModel::kRadialTangential) {
    return cv::Mat(1, 12, CV_64F, const_cast<double*>(lens.coefficients.data())).clone();
  }
  if (lens.model == DistortionModel::kEquidistant) {
    for (cv::Point2d& point : *image_points) {
      const Eigen::Vector2d xy = PixelToNormalized(intrinsics, {point.x, point.y});
      point = {intrinsics.u0 + intrinsics.px * xy.x(), intrinsics.v0 + intrinsics.py * xy.y()};
    }
  }
  return cv::Mat::zeros(1, 5, CV_64F);
}

}  // namespace

TargetObservation EstimatePlanarTargetPose(const CameraIntrinsics& intrinsics,
                                           std::vector<Eigen::Vector3d> model_points_o,
                                           std::vector<Eigen::Vector2d> image_points_px,
                                           const std::string& target) {
  TargetObservation observation;
  observation.model_points_o = std::move(model_points_o);
  observation.image_points_px = std::move(image_points_px);
  std::vector<cv::Point3d> object_points;
  std::vector<cv::Point2d> image_points;
  for (size_t k = 0; k < observation.model_points_o.size(); ++k) {
    const Eigen::Vector3d& o_p = observation.model_points_o[k];
    object_points.emplace_back(o_p.x(), o_p.y(), o_p.z());
    image_points.emplace_back(observation.image_points_px[k].x(),
                              observation.image_points_px[k].y());
  }

  const cv::Matx33d camera_matrix(intrinsics.px, 0.0, intrinsics.u0, 0.0, intrinsics.py,
                                  intrinsics.v0, 0.0, 0.0, 1.0);
  const cv::Mat distortion = OpenCvDistortion(intrinsics, &image_points);
  cv::Mat rvec;
  cv::Mat tvec;
  bool solved = false;
  try {
    solved = cv::solvePnP(object_points, image_points, camera_matrix, distortion, rvec, tvec, false,
                          cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception& error) {
    return NotDetected("OpenCV could not estimate the " + target + " pose: " + error.msg);
  }
  if (!solved) return NotDetected("OpenCV could not estimate the " + target + " pose");
  cv::Matx33d cRo;
  cv::Rodrigues(rvec, cRo);
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column) {
      observation.cMo.matrix()(row, column) = cRo(row, column);
    }
    observation.cMo.matrix()(row, 3) = tvec.at<double>(row);
  }
  double sum_squared = 0.0;
  for (size_t k = 0; k < observation.model_points_o.size(); ++k) {
    const Eigen::Vector3d c_p = observation.cMo * observation.model_points_o[k];
    if (!(c_p.z() > 0.0)) {
      return NotDetected("the " + target + " pose puts points behind the camera");
    }
    sum_squared += (ProjectToPixel(intrinsics, c_p) - observation.image_points_px[k]).squaredNorm();
  }
  observation.reprojection_rms_px =
      std::sqrt(sum_squared / static_cast<double>(observation.model_points_o.size()));
  if (!std::isfinite(observation.reprojection_rms_px) || !observation.cMo.matrix().allFinite()) {
    return NotDetected("OpenCV returned a " + target + " pose that is not finite");
  }
  observation.detected = true;
  return observation;
}

}  // namespace eyeloop::vision
