// The hand-eye transform eMc as `eyeloop servo --eMc` reads it (app/handeye_file.h): calibrate's
// JSON (first byte even) or a vpPoseVector YAML (first byte odd); the rest is the file.
#include "app/handeye_file.h"

#include "core/input_error.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string path =
      eyeloop::fuzz::WriteScratchFile(data + 1, size - 1, (data[0] & 1u) ? ".yaml" : ".json");
  try {
    const Eigen::Isometry3d eMc = eyeloop::app::LoadHandEye(path);
    (void)eMc.inverse();
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
