// For the fuzzers of readers that take a path: the input written to a file of this process's
// own, rewritten for each input (in $TMPDIR, else /tmp; /dev/shm is faster where it exists).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

namespace eyeloop::fuzz {

/// Writes `data` to a file named `name` (e.g. "samples.json": readers choose by extension) in a
/// folder of this process's own, and returns its path.
inline std::string WriteInputFile(const std::uint8_t* data, std::size_t size,
                                  const std::string& name) {
  static const std::string folder = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string path = std::string(tmp != nullptr ? tmp : "/tmp") + "/eyeloop-fuzz-" +
                       std::to_string(::getpid());
    std::system(("mkdir -p '" + path + "'").c_str());
    return path;
  }();
  const std::string path = folder + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace eyeloop::fuzz
