#include "vision/aruco_grid_estimator.h"

#include "core/input_error.h"
#include "vision/aruco_dictionary.h"
#include "vision/planar_target_pose.h"

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

namespace eyeloop::vision {
namespace {

std::string BoardName(const ArucoGridOptions& options) {
  return std::to_string(options.markers_x) + "x" + std::to_string(options.markers_y) +
         " ArUco grid";
}

const ArucoDictionary& CheckedDictionary(const ArucoGridOptions& options) {
  if (options.markers_x < 1 || options.markers_y < 1 || options.markers_x * options.markers_y < 2) {
    throw InputError("an ArUco grid board needs at least 2 markers, got " +
                     std::to_string(options.markers_x) + "x" + std::to_string(options.markers_y));
  }
  if (!std::isfinite(options.marker_m) || !(options.marker_m > 0.0) ||
      !std::isfinite(options.separation_m) || !(options.separation_m > 0.0)) {
    std::ostringstream message;
    message << "an ArUco grid board needs a marker size and a separation > 0 (metres), got "
            << options.marker_m << " and " << options.separation_m;
    throw InputError(message.str());
  }
  if (options.min_markers < 1) {
    throw InputError("an ArUco grid pose needs at least 1 marker, got a minimum of " +
                     std::to_string(options.min_markers));
  }
  const ArucoDictionary& dictionary = FindArucoDictionary(options.dictionary);
  const long long last = static_cast<long long>(options.first_marker) +
                         static_cast<long long>(options.markers_x) * options.markers_y;
  if (options.first_marker < 0 || last > dictionary.markers) {
    throw InputError(
        "a " + BoardName(options) + " from marker " + std::to_string(options.first_marker) +
        " needs ids up to " + std::to_string(last - 1) + ", beyond the " +
        std::to_string(dictionary.markers) + " of ArUco dictionary " + dictionary.name);
  }
  return dictionary;
}

}  // namespace

void CheckArucoGridOptions(const ArucoGridOptions& options) { CheckedDictionary(options); }

TargetObservation EstimateArucoGridPose(const GrayImage& image, const CameraIntrinsics& intrinsics,
                                        const ArucoGridOptions& options) {
  ValidateGrayImage(image);
  ValidateIntrinsicsForImage(intrinsics, image.width, image.height, image.name);
  const ArucoDictionary& dictionary = CheckedDictionary(options);

  const cv::Mat gray(image.height, image.width, CV_8UC1,
                     const_cast<std::uint8_t*>(image.pixels.data()));
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  // OpenCV throws on images it cannot process (smaller than its windows).
  try {
    const cv::Ptr<cv::aruco::DetectorParameters> parameters =
        cv::aruco::DetectorParameters::create();
    // Of OpenCV 4.6's refinements, CORNER_REFINE_SUBPIX is the most accurate on the tests'
    // boards: corners 0.22 px RMS from the truth, against 0.67 px without refinement, 0.61 px by
    // contour and 0.84 px by AprilTag's method (moved by +0.5 px as well).
    parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    cv::aruco::detectMarkers(gray, cv::aruco::getPredefinedDictionary(dictionary.opencv_id),
                             marker_corners, marker_ids, parameters);
  } catch (const cv::Exception& error) {
    return NotDetected("OpenCV could not look for the ArUco grid's markers: " + error.msg);
  }
  // The board's markers by id; an id seen twice is ambiguous and left out.
  const int count = options.markers_x * options.markers_y;
  std::map<int, int> seen;  // board index -> detection index, or -1 when seen twice
  for (size_t k = 0; k < marker_ids.size(); ++k) {
    const int index = marker_ids[k] - options.first_marker;
    if (index < 0 || index >= count) continue;
    const auto [it, inserted] = seen.emplace(index, static_cast<int>(k));
    if (!inserted) it->second = -1;
  }
  std::vector<Eigen::Vector3d> model_points_o;
  std::vector<Eigen::Vector2d> image_points_px;
  int markers = 0;
  const double pitch = options.marker_m + options.separation_m;
  const double offsets[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};  // as GridBoard's objPoints
  for (const auto& [index, detection] : seen) {
    if (detection < 0) continue;
    ++markers;
    const double x = (index % options.markers_x) * pitch;
    const double y = (index / options.markers_x) * pitch;
    for (int corner = 0; corner < 4; ++corner) {
      model_points_o.emplace_back(x + offsets[corner][0] * options.marker_m,
                                  y + offsets[corner][1] * options.marker_m, 0.0);
      const cv::Point2f& p =
          marker_corners[static_cast<size_t>(detection)][static_cast<size_t>(corner)];
      image_points_px.emplace_back(p.x, p.y);
    }
  }
  if (markers < options.min_markers) {
    return NotDetected(std::to_string(markers) + " markers of the " + BoardName(options) +
                       " (ArUco " + dictionary.name + ") found, fewer than " +
                       std::to_string(options.min_markers));
  }
  OutlierRejection rejection;
  rejection.min_points = 4 * options.min_markers;
  return EstimatePlanarTargetPose(intrinsics, std::move(model_points_o), std::move(image_points_px),
                                  "ArUco grid", rejection);
}

}  // namespace eyeloop::vision
