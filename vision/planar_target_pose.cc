#include "vision/planar_target_pose.h"

#include "vision/opencv_camera.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

namespace eyeloop::vision {
namespace {

// OpenCV's distortion coefficients for cv::solvePnP, which then minimizes the reprojection error
// in the distorted image. OpenCV's solvePnP has no fisheye model: an equidistant lens's points
// are undistorted in place (to the pixels a pinhole camera with the same px, py, u0, v0 would
// see) and solved without distortion.
cv::Mat SolvePnpDistortion(const CameraIntrinsics& intrinsics,
                           std::vector<cv::Point2d>* image_points) {
  if (std::optional<cv::Mat> coefficients = OpenCvDistortionCoefficients(intrinsics)) {
    return *coefficients;
  }
  for (cv::Point2d& point : *image_points) {
    const Eigen::Vector2d xy = PixelToNormalized(intrinsics, {point.x, point.y});
    point = {intrinsics.u0 + intrinsics.px * xy.x(), intrinsics.v0 + intrinsics.py * xy.y()};
  }
  return cv::Mat::zeros(1, 5, CV_64F);
}

}  // namespace

std::vector<Eigen::Vector2d> RightHandedGridOrder(int cols, int rows,
                                                  std::vector<Eigen::Vector2d> points) {
  const Eigen::Vector2d along_x = points[1] - points[0];
  const Eigen::Vector2d along_y = points[static_cast<size_t>(cols)] - points[0];
  if (along_x.x() * along_y.y() - along_x.y() * along_y.x() >= 0.0) return points;
  std::vector<Eigen::Vector2d> flipped(points.size());
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      flipped[static_cast<size_t>(j * cols + i)] =
          points[static_cast<size_t>((rows - 1 - j) * cols + i)];
    }
  }
  return flipped;
}

TargetObservation EstimatePlanarTargetPose(const CameraIntrinsics& intrinsics,
                                           std::vector<Eigen::Vector3d> model_points_o,
                                           std::vector<Eigen::Vector2d> image_points_px,
                                           const std::string& target) {
  if (model_points_o.size() != image_points_px.size() || model_points_o.size() < 4) {
    return NotDetected("a " + target + " pose needs 4 points or more, got " +
                       std::to_string(image_points_px.size()));
  }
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

  const cv::Matx33d camera_matrix = OpenCvCameraMatrix(intrinsics);
  const cv::Mat distortion = SolvePnpDistortion(intrinsics, &image_points);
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

TargetObservation EstimatePlanarTargetPose(const CameraIntrinsics& intrinsics,
                                           std::vector<Eigen::Vector3d> model_points_o,
                                           std::vector<Eigen::Vector2d> image_points_px,
                                           const std::string& target,
                                           const OutlierRejection& rejection) {
  TargetObservation first = EstimatePlanarTargetPose(intrinsics, std::move(model_points_o),
                                                     std::move(image_points_px), target);
  if (!first.detected) return first;
  std::vector<double> errors;
  for (size_t k = 0; k < first.model_points_o.size(); ++k) {
    errors.push_back(
        (ProjectToPixel(intrinsics, first.cMo * first.model_points_o[k]) - first.image_points_px[k])
            .norm());
  }
  std::vector<double> sorted = errors;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                   sorted.end());
  const double threshold =
      std::max(rejection.min_outlier_px, kOutlierMedianFactor * sorted[sorted.size() / 2]);
  std::vector<Eigen::Vector3d> kept_model;
  std::vector<Eigen::Vector2d> kept_image;
  for (size_t k = 0; k < errors.size(); ++k) {
    if (errors[k] <= threshold) {
      kept_model.push_back(first.model_points_o[k]);
      kept_image.push_back(first.image_points_px[k]);
    }
  }
  const int rejected = static_cast<int>(errors.size() - kept_model.size());
  if (rejected == 0) return first;
  if (static_cast<int>(kept_model.size()) < std::max(4, rejection.min_points)) {
    return NotDetected("only " + std::to_string(kept_model.size()) + " of the " +
                       std::to_string(errors.size()) + " " + target +
                       " points fit one pose (the others are off by more than " +
                       std::to_string(threshold) + " px)");
  }
  TargetObservation second =
      EstimatePlanarTargetPose(intrinsics, std::move(kept_model), std::move(kept_image), target);
  second.rejected_points = rejected;
  return second;
}

}  // namespace eyeloop::vision
