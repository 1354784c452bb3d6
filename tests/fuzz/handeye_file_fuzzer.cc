// Any bytes as a servo's --eMc file, both forms LoadHandEye takes: eyeloop calibrate's JSON and
// a ViSP vpPoseVector YAML. The reader returns or throws InputError, nothing else.
#include "app/handeye_file.h"

#include "core/input_error.h"
#include "fuzz/fuzz_input_file.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (const char* name : {"eMc.json", "eMc.yaml"}) {
    const std::string path = eyeloop::fuzz::WriteInputFile(data, size, name);
    try {
      (void)eyeloop::app::LoadHandEye(path);
    } catch (const eyeloop::InputError&) {
    }
  }
  return 0;
}
