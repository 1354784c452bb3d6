// Opening files to read and replacing files atomically, with messages that name the file.
#pragma once

#include "core/input_error.h"

#include <cstddef>
#include <fstream>
#include <string>
#include <vector>

namespace eyeloop {

/// `path` opened for reading (binary).
/// @throws InputError "<path>: cannot open file: it is a folder" or
///         "<path>: cannot open file: <reason>".
std::ifstream OpenForReading(const std::string& path);

/// The largest text file (CSV, YAML, JSON) a reader takes, bytes: 64 MiB, some hundred thousand
/// stations, far beyond any calibration; a larger input (or an endless one such as /dev/zero)
/// is refused before it fills the memory.
inline constexpr std::size_t kMaxTextFileBytes = std::size_t{64} << 20;

/// The whole content of `path`, at most `max_bytes` bytes.
/// @throws InputError as OpenForReading, "<path>: cannot read: <reason>", or "<path>: larger
///         than <max_bytes> bytes ...".
std::string ReadFileText(const std::string& path, std::size_t max_bytes = kMaxTextFileBytes);

/// One line of a text file that holds something: neither blank nor a '#' comment.
struct ContentLine {
  int number = 0;    ///< 1-based
  std::string text;  ///< without its line end ("\n" or "\r\n") and its leading and trailing blanks
};

/// The content lines of the text file `path`, read whole by ReadFileText (so no line of an
/// endless input grows without bound), one leading UTF-8 byte-order mark skipped; `last_line`,
/// when given, receives the file's last line number (1 for an empty file).
/// @throws InputError as ReadFileText.
std::vector<ContentLine> ReadContentLines(const std::string& path, int* last_line = nullptr);

/// Writes `content` to `path` atomically: a temporary file in the same folder, flushed to disk,
/// then renamed over `path`, so readers see the old file or the new one, never a part.
/// @throws InputError "<path>: cannot write: <reason>".
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace eyeloop
