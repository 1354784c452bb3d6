#include "core/json_file.h"

#include "core/file_io.h"
#include "core/text.h"

#include <algorithm>
#include <cstddef>

namespace eyeloop {
namespace {

// The 1-based line and column of the byte at `offset` (0-based) in `text`.
std::string Position(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  const std::string_view before = text.substr(0, offset);
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(before.begin(), before.end(), '\n'));
  const std::size_t line_start = before.rfind('\n');
  const std::size_t column = line_start == std::string_view::npos ? offset + 1 : offset - line_start;
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// Refuses nesting deeper than `max_depth` before nlohmann's parser builds the tree: its printer
// (dump) recurses, and a 100000-deep array would overflow the stack there.
void CheckDepth(std::string_view text, const std::string& name, int max_depth) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) {
        throw InputError(name + ": " + Position(text, k) + ": JSON nested deeper than " +
                         std::to_string(max_depth) + " arrays and objects");
      }
    } else if (c == ']' || c == '}') {
      --depth;  // a stray closing bracket is the parser's to report
    }
  }
}

// nlohmann's message without its "[json.exception...] parse error at line L, column C: "
// prefix (the position is given in ours), cut and printable: its "last read" may quote a long
// piece of the input.
std::string Reason(const nlohmann::json::exception& error) {
  std::string_view what = error.what();
  if (const std::size_t bracket = what.find("] "); what.substr(0, 1) == "[" &&
                                                    bracket != std::string_view::npos) {
    what.remove_prefix(bracket + 2);
  }
  if (const std::size_t column = what.find("column "); column != std::string_view::npos) {
    if (const std::size_t colon = what.find(": ", column); colon != std::string_view::npos) {
      what.remove_prefix(colon + 2);
    }
  }
  constexpr std::size_t kMaxLength = 160;
  if (what.size() <= kMaxLength) return Printable(what);
  return Printable(what.substr(0, kMaxLength)) + "...";
}

}  // namespace

nlohmann::json ParseJsonText(std::string_view text, const std::string& name, int max_depth) {
  CheckDepth(text, name, max_depth);
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& error) {
    // error.byte counts the bytes read, the offending one included.
    const std::size_t offset = error.byte > 0 ? error.byte - 1 : 0;
    throw InputError(name + ": not valid JSON at " + Position(text, offset) + ": " +
                     Reason(error));
  } catch (const nlohmann::json::exception& error) {
    // A number beyond a double (out_of_range.406), which carries no position.
    throw InputError(name + ": not valid JSON: " + Reason(error));
  }
}

nlohmann::json ReadJsonFile(const std::string& path) {
  return ParseJsonText(ReadFileText(path), path);
}

std::string JsonExcerpt(const nlohmann::json& value) {
  constexpr std::size_t kMaxLength = 60;
  const std::string text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() <= kMaxLength) return Printable(text);
  return Printable(text.substr(0, kMaxLength)) + "...";
}

std::string JsonFileText(const nlohmann::json& json, int indent) {
  return json.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string JsonFileText(const nlohmann::ordered_json& json, int indent) {
  return json.dump(indent, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace eyeloop
