// Any bytes as a ViSP camera XML file for ScanCameraXml, the strict look at its numbers and
// model types before ViSP's parser: it returns or throws InputError, nothing else.
#include "vision/camera_xml_scan.h"

#include "core/input_error.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)eyeloop::vision::ScanCameraXml(text, "camera.xml");
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
