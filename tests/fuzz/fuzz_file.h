// The fuzzers' way to hand bytes to a reader that takes a path: one scratch file per process.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

namespace eyeloop::fuzz {

/// Writes `data` to a file of this process (in $TMPDIR or /tmp) named by `extension` (".xml")
/// and returns its path; each call replaces the file's contents.
inline std::string WriteScratchFile(const std::uint8_t* data, size_t size,
                                    const std::string& extension) {
  const char* directory = std::getenv("TMPDIR");
  const std::string path = std::string(directory && *directory ? directory : "/tmp") +
                           "/eyeloop_fuzz_" + std::to_string(getpid()) + extension;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace eyeloop::fuzz
