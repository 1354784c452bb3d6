#include "vision/apriltag_bundle_estimator.h"

#include "core/input_error.h"
#include "vision/planar_target_pose.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <utility>

namespace eyeloop::vision {
namespace {

constexpr double kMaxBundleCentreM = 100.0;

AprilTagOptions DetectorOptions(const AprilTagBundleOptions& options) {
  CheckAprilTagBundleOptions(options);
  AprilTagOptions detector;
  detector.tag_size_m = options.tags.front().size_m;  // the detector's corners need no size
  detector.quad_decimate = options.quad_decimate;
  detector.quad_sigma = options.quad_sigma;
  detector.refine_corners = options.refine_corners;
  return detector;
}

// The tag's four corners in frame o (AprilTagCorners' order).
std::vector<Eigen::Vector3d> PlacedCorners(const AprilTagBundleTag& tag) {
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(tag.angle_rad, Eigen::Vector3d::UnitZ()).matrix();
  const Eigen::Vector3d centre(tag.centre_m.x(), tag.centre_m.y(), 0.0);
  std::vector<Eigen::Vector3d> corners = AprilTagCorners(tag.size_m);
  for (Eigen::Vector3d& corner : corners) corner = centre + turn * corner;
  return corners;
}

std::string TagName(const AprilTagBundleTag& tag) { return "tag " + std::to_string(tag.id); }

}  // namespace

void CheckAprilTagBundleOptions(const AprilTagBundleOptions& options) {
  const std::vector<AprilTagBundleTag>& tags = options.tags;
  if (tags.size() < 2) {
    throw InputError("an " + options.name + " needs at least 2 tags, got " +
                     std::to_string(tags.size()));
  }
  std::map<int, size_t> ids;
  for (size_t k = 0; k < tags.size(); ++k) {
    const AprilTagBundleTag& tag = tags[k];
    if (tag.id < 0 || tag.id >= kTag36h11Count) {
      throw InputError("an " + options.name + ": " + TagName(tag) + " is beyond 36h11's 0..586");
    }
    if (!ids.emplace(tag.id, k).second) {
      throw InputError("an " + options.name + ": " + TagName(tag) + " is given twice");
    }
    if (!(tag.size_m >= kMinAprilTagSizeM && tag.size_m <= kMaxAprilTagSizeM)) {
      std::ostringstream message;
      message << "an " << options.name << ": " << TagName(tag) << " has size " << tag.size_m
              << " m, not within " << kMinAprilTagSizeM << ".." << kMaxAprilTagSizeM << " m";
      throw InputError(message.str());
    }
    if (!tag.centre_m.allFinite() || !(tag.centre_m.cwiseAbs().maxCoeff() <= kMaxBundleCentreM) ||
        !std::isfinite(tag.angle_rad)) {
      throw InputError("an " + options.name + ": " + TagName(tag) +
                       " has a centre beyond 100 m or not finite, or an angle not finite");
    }
  }
  // Two tags whose centres are closer than the sum of the radii of their inscribed circles
  // overlap whatever their angles: refused (a plain mistake such as two tags at one place).
  // Turned tags may overlap at their corners beyond this without being refused.
  for (size_t a = 0; a < tags.size(); ++a) {
    for (size_t b = a + 1; b < tags.size(); ++b) {
      const double distance = (tags[a].centre_m - tags[b].centre_m).norm();
      if (distance < 0.5 * (tags[a].size_m + tags[b].size_m)) {
        throw InputError("an " + options.name + ": " + TagName(tags[a]) + " and " +
                         TagName(tags[b]) + " overlap (centres " + std::to_string(distance) +
                         " m apart)");
      }
    }
  }
  if (options.min_tags < 1 || options.min_tags > static_cast<int>(tags.size())) {
    throw InputError("an " + options.name + " pose needs between 1 and its " +
                     std::to_string(tags.size()) + " tags, got a minimum of " +
                     std::to_string(options.min_tags));
  }
}

AprilTagBundleEstimator::AprilTagBundleEstimator(const AprilTagBundleOptions& options)
    : options_(options), detector_(DetectorOptions(options)) {}

TargetObservation AprilTagBundleEstimator::Estimate(const GrayImage& image,
                                                    const CameraIntrinsics& intrinsics) {
  const std::vector<DetectedTag> tags = detector_.DetectTags(image, intrinsics);
  std::map<int, const AprilTagBundleTag*> bundle;
  for (const AprilTagBundleTag& tag : options_.tags) bundle.emplace(tag.id, &tag);
  std::map<int, int> seen;  // id -> detection index, or -1 when seen twice
  for (size_t k = 0; k < tags.size(); ++k) {
    if (!bundle.count(tags[k].id) || tags[k].corners_px.size() != 4) continue;
    const auto [it, inserted] = seen.emplace(tags[k].id, static_cast<int>(k));
    if (!inserted) it->second = -1;
  }
  std::vector<Eigen::Vector3d> model_points_o;
  std::vector<Eigen::Vector2d> image_points_px;
  int used = 0;
  for (const auto& [id, detection] : seen) {
    if (detection < 0) continue;
    ++used;
    const std::vector<Eigen::Vector3d> corners = PlacedCorners(*bundle.at(id));
    for (size_t corner = 0; corner < 4; ++corner) {
      model_points_o.push_back(corners[corner]);
      image_points_px.push_back(tags[static_cast<size_t>(detection)].corners_px[corner]);
    }
  }
  if (used < options_.min_tags) {
    return NotDetected(std::to_string(used) + " tags of the " + options_.name +
                       " found, fewer than " + std::to_string(options_.min_tags));
  }
  OutlierRejection rejection;
  rejection.min_points = 4 * options_.min_tags;
  return EstimatePlanarTargetPose(intrinsics, std::move(model_points_o), std::move(image_points_px),
                                  options_.name, rejection);
}

}  // namespace eyeloop::vision
