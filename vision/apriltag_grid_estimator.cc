#include "vision/apriltag_grid_estimator.h"

#include "core/input_error.h"
#include "vision/planar_target_pose.h"

#include <cmath>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

namespace eyeloop::vision {
namespace {

std::string GridName(const AprilTagGridOptions& options) {
  return std::to_string(options.cols) + "x" + std::to_string(options.rows) + " AprilTag grid";
}

AprilTagOptions DetectorOptions(const AprilTagGridOptions& options) {
  CheckAprilTagGridOptions(options);
  AprilTagOptions detector;
  detector.tag_size_m = options.tag_size_m;
  detector.quad_decimate = options.quad_decimate;
  detector.quad_sigma = options.quad_sigma;
  detector.refine_corners = options.refine_corners;
  return detector;
}

}  // namespace

void CheckAprilTagGridOptions(const AprilTagGridOptions& options) {
  if (options.cols < 1 || options.rows < 1 || options.cols * options.rows < 2) {
    throw InputError("an AprilTag grid needs at least 2 tags, got " + std::to_string(options.cols) +
                     "x" + std::to_string(options.rows));
  }
  if (!(options.tag_size_m >= kMinAprilTagSizeM && options.tag_size_m <= kMaxAprilTagSizeM) ||
      !std::isfinite(options.spacing_m) || !(options.spacing_m > options.tag_size_m)) {
    std::ostringstream message;
    message << "an AprilTag grid needs a tag size within " << kMinAprilTagSizeM << ".."
            << kMaxAprilTagSizeM << " m and a spacing larger than it, got tag size "
            << options.tag_size_m << " and spacing " << options.spacing_m;
    throw InputError(message.str());
  }
  const long long last = static_cast<long long>(options.first_id) +
                         static_cast<long long>(options.cols) * options.rows;
  if (options.first_id < 0 || last > kTag36h11Count) {
    throw InputError("a " + GridName(options) + " from tag " + std::to_string(options.first_id) +
                     " needs ids up to " + std::to_string(last - 1) + ", beyond 36h11's 0..586");
  }
  if (options.min_tags < 1) {
    throw InputError("an AprilTag grid pose needs at least 1 tag, got a minimum of " +
                     std::to_string(options.min_tags));
  }
}

AprilTagGridEstimator::AprilTagGridEstimator(const AprilTagGridOptions& options)
    : options_(options), detector_(DetectorOptions(options)) {}

TargetObservation AprilTagGridEstimator::Estimate(const GrayImage& image,
                                                  const CameraIntrinsics& intrinsics) {
  const std::vector<DetectedTag> tags = detector_.DetectTags(image, intrinsics);
  const int count = options_.cols * options_.rows;
  std::map<int, int> seen;  // grid index -> detection index, or -1 when seen twice
  for (size_t k = 0; k < tags.size(); ++k) {
    const int index = tags[k].id - options_.first_id;
    if (index < 0 || index >= count || tags[k].corners_px.size() != 4) continue;
    const auto [it, inserted] = seen.emplace(index, static_cast<int>(k));
    if (!inserted) it->second = -1;
  }
  const std::vector<Eigen::Vector3d> corners = AprilTagCorners(options_.tag_size_m);
  std::vector<Eigen::Vector3d> model_points_o;
  std::vector<Eigen::Vector2d> image_points_px;
  int used = 0;
  for (const auto& [index, detection] : seen) {
    if (detection < 0) continue;
    ++used;
    const Eigen::Vector3d centre((index % options_.cols) * options_.spacing_m,
                                 -(index / options_.cols) * options_.spacing_m, 0.0);
    for (size_t corner = 0; corner < 4; ++corner) {
      model_points_o.push_back(centre + corners[corner]);
      image_points_px.push_back(tags[static_cast<size_t>(detection)].corners_px[corner]);
    }
  }
  if (used < options_.min_tags) {
    return NotDetected(std::to_string(used) + " tags of the " + GridName(options_) + " (ids " +
                       std::to_string(options_.first_id) + ".." +
                       std::to_string(options_.first_id + count - 1) + ") found, fewer than " +
                       std::to_string(options_.min_tags));
  }
  OutlierRejection rejection;
  rejection.min_points = 4 * options_.min_tags;
  return EstimatePlanarTargetPose(intrinsics, std::move(model_points_o), std::move(image_points_px),
                                  "AprilTag grid", rejection);
}

}  // namespace eyeloop::vision
