#include "app/intrinsics_option.h"

#include "app/option_parser.h"
#include "core/input_error.h"

namespace eyeloop::app {

vision::CameraIntrinsics ParseIntrinsicsOption(const std::string& text) {
  const std::vector<double> values = ParseNumberList("intrinsics", text, 4);
  try {
    return vision::MakeIntrinsicsWithoutDistortion(values[0], values[1], values[2], values[3]);
  } catch (const InputError& error) {
    throw InputError(std::string("--intrinsics: ") + error.what());
  }
}

}  // namespace eyeloop::app
