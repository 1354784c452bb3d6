// core/json_file.h: ParseJsonText on any bytes either returns a document or throws InputError;
// the document prints (dump), as the readers' messages do, without overflowing the stack.
#include "core/input_error.h"
#include "core/json_file.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json json = eyeloop::ParseJsonText(text, "fuzz.json");
    (void)eyeloop::JsonExcerpt(json);
    (void)eyeloop::JsonFileText(json);
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
