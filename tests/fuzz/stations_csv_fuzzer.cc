// Any bytes as the interchange CSV (ReadStationsCsv) and as the
// robot-pose CSV (ReadRobotPosesCsv): the reader returns or throws InputError, nothing else (no crash, no
// other exception, no sanitizer report).
#include "io/stations_csv.h"

#include "core/input_error.h"
#include "fuzz/fuzz_input_file.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = eyeloop::fuzz::WriteInputFile(data, size, "stations.csv");
  try {
    (void)eyeloop::io::ReadStationsCsv(path);
  } catch (const eyeloop::InputError&) {
  }
  try {
    (void)eyeloop::io::ReadRobotPosesCsv(path);
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
