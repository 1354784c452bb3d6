// The AprilTag estimator (vision/apriltag_estimator.h) on small images: the guards in front of
// ViSP's AprilTag 3.1 must refuse, with InputError, every image and setting it would crash on.
// Input (fuzz/fuzz_image.h): the image, its setting byte choosing quad_decimate, quad_sigma and
// the intrinsics.
#include "vision/apriltag_estimator.h"

#include "core/input_error.h"
#include "fuzz/fuzz_image.h"

#include <map>
#include <memory>
#include <utility>

namespace {

using eyeloop::vision::AprilTagEstimator;
using eyeloop::vision::CameraIntrinsics;

// Building a detector takes ~0.1 s (AprilTag's decoding tables): one per setting, kept.
AprilTagEstimator& Estimator(float quad_decimate, float quad_sigma) {
  static std::map<std::pair<float, float>, std::unique_ptr<AprilTagEstimator>> estimators;
  std::unique_ptr<AprilTagEstimator>& estimator = estimators[{quad_decimate, quad_sigma}];
  if (!estimator) {
    eyeloop::vision::AprilTagOptions options;
    options.tag_size_m = 0.1;
    options.quad_decimate = quad_decimate;
    options.quad_sigma = quad_sigma;
    estimator = std::make_unique<AprilTagEstimator>(options);
  }
  return *estimator;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size <= eyeloop::fuzz::kImageHeaderBytes) return 0;
  constexpr float kDecimations[] = {1.0f, 1.5f, 2.0f, 3.0f, 4.0f, 240.0f};
  constexpr float kSigmas[] = {0.0f, 0.8f, 2.0f, 10.0f};
  const eyeloop::vision::GrayImage image = eyeloop::fuzz::FuzzImage(data, size);
  const std::uint8_t setting = eyeloop::fuzz::FuzzImageSetting(data);
  const float quad_decimate = kDecimations[setting % 6];
  const float quad_sigma = kSigmas[(setting / 6) % 4];
  // The principal point at the centre, or at the edge of what ValidateIntrinsicsForImage allows.
  const double offset = (setting / 24) % 2 == 0 ? 0.0 : 10.0;
  CameraIntrinsics intrinsics;
  intrinsics.px = intrinsics.py = 100.0;
  intrinsics.u0 = image.width * (0.5 + offset);
  intrinsics.v0 = image.height * (0.5 - offset);
  if ((setting / 48) % 2 == 1) {
    intrinsics.distortion = eyeloop::vision::VispDistortion(-0.2, 0.0);
  }
  try {
    (void)Estimator(quad_decimate, quad_sigma).Estimate(image, intrinsics);
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
