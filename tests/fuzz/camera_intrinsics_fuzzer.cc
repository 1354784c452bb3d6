// Camera intrinsics as eyeloop reads them: an intrinsics file of any format
// (vision/intrinsics_file.h: ViSP camera XML, OpenCV FileStorage YAML/XML, ROS camera_info;
// first byte even, the rest is the file, camera "Camera", the byte's bits choosing the ViSP model
// and whether the image size is asked for), or four raw doubles px, py, u0, v0 (first byte odd).
// Whatever loads must then project and back-project without crashing.
#include "vision/camera_intrinsics.h"
#include "vision/intrinsics_file.h"

#include "core/input_error.h"
#include "fuzz_file.h"

#include <cstring>

namespace {

using eyeloop::vision::CameraIntrinsics;

void Use(const CameraIntrinsics& intrinsics) {
  for (const double x : {-1.0, 0.0, 0.3}) {
    const Eigen::Vector2d uv =
        eyeloop::vision::ProjectToPixel(intrinsics, Eigen::Vector3d(x, 0.2, 1.0));
    (void)eyeloop::vision::PixelToNormalized(intrinsics, uv);
  }
  try {
    eyeloop::vision::ValidateIntrinsicsForImage(intrinsics, 640, 480, "fuzz");
  } catch (const eyeloop::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::uint8_t selector = data[0];
  try {
    if (selector & 1u) {
      double values[4];
      if (size < 1 + sizeof(values)) return 0;
      std::memcpy(values, data + 1, sizeof(values));
      Use(eyeloop::vision::MakeIntrinsicsWithoutDistortion(values[0], values[1], values[2],
                                                           values[3]));
    } else {
      const std::string path = eyeloop::fuzz::WriteScratchFile(data + 1, size - 1, ".yaml");
      eyeloop::vision::IntrinsicsSelection selection;
      selection.model = static_cast<eyeloop::vision::ProjectionModel>(((selector >> 1) & 3u) % 3);
      if ((selector >> 3) & 1u) {
        selection.image_width = 640;
        selection.image_height = 480;
      }
      Use(eyeloop::vision::LoadIntrinsicsFile(path, selection));
    }
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
