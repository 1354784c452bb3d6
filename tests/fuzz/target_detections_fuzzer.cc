// Any bytes as a pose folder's detections file (ReadTargetDetections): the reader returns or
// throws InputError, nothing else (no crash, no other exception, no sanitizer report).
#include "io/target_detections.h"

#include "core/input_error.h"
#include "fuzz/fuzz_input_file.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = eyeloop::fuzz::WriteInputFile(data, size, "pose_cPo_detections.csv");
  try {
    (void)eyeloop::io::ReadTargetDetections(path);
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
