#include "vision/apriltag_grid_estimator.h"

#include "core/input_error.h"

#include <cmath>
#include <sstream>
#include <vector>

namespace eyeloop::vision {
namespace {

std::string GridName(const AprilTagGridOptions& options) {
  return std::to_string(options.cols) + "x" + std::to_string(options.rows) + " AprilTag grid";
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

AprilTagBundleOptions BundleOfGrid(const AprilTagGridOptions& options) {
  CheckAprilTagGridOptions(options);
  AprilTagBundleOptions bundle;
  const int count = options.cols * options.rows;
  bundle.name = GridName(options) + " (ids " + std::to_string(options.first_id) + ".." +
                std::to_string(options.first_id + count - 1) + ")";
  for (int index = 0; index < count; ++index) {
    AprilTagBundleTag tag;
    tag.id = options.first_id + index;
    tag.size_m = options.tag_size_m;
    tag.centre_m = Eigen::Vector2d((index % options.cols) * options.spacing_m,
                                   -(index / options.cols) * options.spacing_m);
    bundle.tags.push_back(tag);
  }
  bundle.min_tags = options.min_tags;
  bundle.quad_decimate = options.quad_decimate;
  bundle.quad_sigma = options.quad_sigma;
  bundle.refine_corners = options.refine_corners;
  return bundle;
}

AprilTagGridEstimator::AprilTagGridEstimator(const AprilTagGridOptions& options)
    : bundle_(BundleOfGrid(options)) {}

TargetObservation AprilTagGridEstimator::Estimate(const GrayImage& image,
                                                  const CameraIntrinsics& intrinsics) {
  return bundle_.Estimate(image, intrinsics);
}

}  // namespace eyeloop::vision
