// Any text as the value of --intrinsics PX,PY,U0,V0 and of the strict option parsers under it
// (ParseNumberList, ParseInteger): each returns in range or throws InputError, nothing else.
// Only texts with a comma go to --intrinsics: without one the text is a path, and files are
// camera_intrinsics_fuzzer's.
#include "app/intrinsics_option.h"
#include "app/option_parser.h"

#include "core/input_error.h"
#include "core/internal_error.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    if (text.find(',') != std::string::npos) {
      const eyeloop::vision::CameraIntrinsics intrinsics =
          eyeloop::app::ParseIntrinsicsOption(text);
      EYELOOP_DEMAND(intrinsics.px >= 1.0 && intrinsics.py >= 1.0 && std::isfinite(intrinsics.u0) &&
                     std::isfinite(intrinsics.v0));
    }
  } catch (const eyeloop::InputError&) {
  }
  try {
    const long long value = eyeloop::app::ParseInteger("n", text, -5, 586);
    EYELOOP_DEMAND(value >= -5 && value <= 586);
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
