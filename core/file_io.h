// Opening files to read and replacing files atomically, with messages that name the file.
#pragma once

#include "core/input_error.h"

#include <fstream>
#include <string>

namespace eyeloop {

/// `path` opened for reading (binary).
/// @throws InputError "<path>: cannot open file: it is a folder" or
///         "<path>: cannot open file: <reason>".
std::ifstream OpenForReading(const std::string& path);

/// The whole content of `path`.
/// @throws InputError as OpenForReading, or "<path>: cannot read: <reason>".
std::string ReadFileText(const std::string& path);

/// Writes `content` to `path` atomically: a temporary file in the same folder, flushed to disk,
/// then renamed over `path`, so readers see the old file or the new one, never a part.
/// @throws InputError "<path>: cannot write: <reason>".
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace eyeloop
