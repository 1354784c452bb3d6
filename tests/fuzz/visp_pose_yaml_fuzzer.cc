// Any bytes as a ViSP vpPoseVector YAML file (ReadVispPose, which then
// calls ViSP's own loadYAML): the reader returns or throws InputError, nothing else (no crash, no
// other exception, no sanitizer report).
#include "io/visp_pose_yaml.h"

#include "core/input_error.h"
#include "fuzz/fuzz_input_file.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = eyeloop::fuzz::WriteInputFile(data, size, "pose_fPe_1.yaml");
  try {
    (void)eyeloop::io::ReadVispPose(path);
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
