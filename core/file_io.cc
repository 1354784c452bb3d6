#include "core/file_io.h"

#include "core/text.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <system_error>

namespace eyeloop {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& message) { throw InputError(message); }

std::string ErrnoText(int error) { return std::generic_category().message(error); }

}  // namespace

// Writes `content` to a new temporary file next to `path`, flushes it to disk, then renames it
// over `path`: readers see the old file or the new one, never a part.
void WriteFileAtomically(const std::string& path, const std::string& content) {
  const fs::path target(path);
  if (!target.has_filename()) Fail(path + ": cannot write: not a file name");
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  static std::atomic<unsigned> counter{0};
  std::string temporary;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    temporary = (folder / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) +
                           "-" + std::to_string(counter++)))
                    .string();
    fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) {
      Fail(path + ": cannot write: cannot create a temporary file in " + folder.string() + ": " +
           ErrnoText(errno));
    }
  }
  if (fd < 0) Fail(path + ": cannot write: no free temporary file name in " + folder.string());

  const auto give_up = [&](const std::string& step, int error) {
    ::close(fd);
    ::unlink(temporary.c_str());
    Fail(path + ": cannot write: " + step + ": " + ErrnoText(error));
  };
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      give_up("write", errno);
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) give_up("fsync", errno);
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    Fail(path + ": cannot write: close: " + ErrnoText(error));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    Fail(path + ": cannot write: rename: " + ErrnoText(error));
  }
}

// Opens `path` for reading or throws "<path>: cannot open file: <reason>".
std::ifstream OpenForReading(const std::string& path) {
  std::error_code ignored;
  if (fs::is_directory(path, ignored)) Fail(path + ": cannot open file: it is a folder");
  errno = 0;
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    Fail(path + ": cannot open file" + (errno != 0 ? ": " + ErrnoText(errno) : std::string()));
  }
  return file;
}

std::string ReadFileText(const std::string& path, std::size_t max_bytes) {
  std::ifstream file = OpenForReading(path);
  std::string text;
  char buffer[65536];
  // Read in pieces rather than asking for the size: a pipe or a device has none.
  while (file) {
    file.read(buffer, sizeof buffer);
    const std::size_t count = static_cast<std::size_t>(file.gcount());
    if (count > max_bytes - text.size()) {
      Fail(path + ": larger than " + std::to_string(max_bytes) +
           " bytes, the most eyeloop reads from a text file");
    }
    text.append(buffer, count);
  }
  if (file.bad()) Fail(path + ": cannot read: " + ErrnoText(errno));
  return text;
}

std::vector<ContentLine> ReadContentLines(const std::string& path, int* last_line) {
  const std::string text = ReadFileText(path);
  std::istringstream file{std::string(WithoutByteOrderMark(text))};
  std::vector<ContentLine> lines;
  std::string line;
  int number = 0;
  while (std::getline(file, line)) {
    ++number;
    StripCarriageReturn(line);
    const std::string_view content = Trim(line);
    if (content.empty() || content.front() == '#') continue;
    lines.push_back({number, std::string(content)});
  }
  if (last_line) *last_line = std::max(number, 1);
  return lines;
}

}  // namespace eyeloop
