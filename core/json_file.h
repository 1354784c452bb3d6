// Reading and writing JSON files, the one way every eyeloop reader and writer does it: the whole
// document and nothing after it, nesting bounded (so no reader, printer or destructor can
// overflow the stack), messages that name the file and the position, and text written as valid
// UTF-8 whatever the strings hold.
#pragma once

#include "core/input_error.h"

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace eyeloop {

/// The deepest nesting of arrays and objects a JSON input may have. eyeloop's own files need
/// four (a MoveIt sample's matrix rows), the updater's state five.
inline constexpr int kMaxJsonDepth = 64;

/// `text` as one JSON document. A UTF-8 byte-order mark at the start is skipped; anything but
/// white space after the document is refused.
/// @param name  the file (or message) the text came from, the prefix of every message.
/// @throws InputError "<name>: not valid JSON at line L, column C: <reason>" (the reason cut
///         and made printable), or "<name>: line L, column C: JSON nested deeper than
///         <max_depth> arrays and objects".
nlohmann::json ParseJsonText(std::string_view text, const std::string& name,
                             int max_depth = kMaxJsonDepth);

/// The JSON document in the file `path` (ReadFileText's checks: not a folder, at most
/// kMaxTextFileBytes), as ParseJsonText reads it.
/// @throws InputError as ReadFileText and ParseJsonText.
nlohmann::json ReadJsonFile(const std::string& path);

/// `value` for a message: its JSON text, cut to 60 bytes ("..." then), made Printable.
std::string JsonExcerpt(const nlohmann::json& value);

/// `json` as the text of a file: dump(indent), a string's invalid UTF-8 bytes replaced by
/// U+FFFD (a file name in a report may hold any bytes), then a newline.
std::string JsonFileText(const nlohmann::json& json, int indent = 2);
std::string JsonFileText(const nlohmann::ordered_json& json, int indent = 2);

}  // namespace eyeloop
