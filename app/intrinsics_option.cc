#include "app/intrinsics_option.h"

#include "app/option_parser.h"
#include "core/input_error.h"

#include <filesystem>
#include <sstream>
#include <system_error>

namespace eyeloop::app {
namespace {

// Four comma-separated values, not a file: a path with a comma that exists is a file.
bool IsInline(const std::string& text) {
  std::error_code ignored;
  return text.find(',') != std::string::npos && !std::filesystem::exists(text, ignored);
}

vision::CameraIntrinsics Read(const std::string& text, const vision::IntrinsicsSelection& selection,
                              std::ostringstream* source) {
  if (IsInline(text)) {
    const std::vector<double> values = ParseNumberList("intrinsics", text, 4);
    *source << "--intrinsics";
    return vision::MakeIntrinsicsWithoutDistortion(values[0], values[1], values[2], values[3]);
  }
  vision::IntrinsicsFormat format = vision::IntrinsicsFormat::kVispXml;
  const vision::CameraIntrinsics intrinsics = vision::LoadIntrinsicsFile(text, selection, &format);
  *source << text << " (" << vision::IntrinsicsFormatName(format);
  if (format == vision::IntrinsicsFormat::kVispXml)
    *source << ", camera '" << selection.camera_name << "'";
  if (intrinsics.image_width != 0) {
    *source << ", " << intrinsics.image_width << "x" << intrinsics.image_height;
  }
  *source << ")";
  return intrinsics;
}

}  // namespace

vision::CameraIntrinsics ParseIntrinsicsOption(const std::string& text,
                                               const vision::IntrinsicsSelection& selection,
                                               std::string* description) {
  std::ostringstream source;
  vision::CameraIntrinsics intrinsics;
  try {
    intrinsics = Read(text, selection, &source);
  } catch (const InputError& error) {
    const std::string message = error.what();
    if (message.rfind("--intrinsics", 0) == 0) throw;
    throw InputError("--intrinsics: " + message);
  }
  if (description != nullptr) {
    source << ": px " << intrinsics.px << ", py " << intrinsics.py << ", u0 " << intrinsics.u0
           << ", v0 " << intrinsics.v0 << ", "
           << vision::DistortionDescription(intrinsics.distortion);
    *description = source.str();
  }
  return intrinsics;
}

}  // namespace eyeloop::app
