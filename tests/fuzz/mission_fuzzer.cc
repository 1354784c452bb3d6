// Any bytes as a mission JSON file of goals (LoadMission): the reader returns or throws InputError, nothing else (no crash, no
// other exception, no sanitizer report).
#include "servo/mission.h"

#include "core/input_error.h"
#include "fuzz/fuzz_input_file.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = eyeloop::fuzz::WriteInputFile(data, size, "mission.json");
  try {
    (void)eyeloop::servo::LoadMission(path);
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
