#include "core/stdout_capture.h"

#include <fcntl.h>
#include <unistd.h>

#include <iostream>

namespace eyeloop {
namespace {

std::mutex& CaptureMutex() {
  static std::mutex mutex;
  return mutex;
}

void FlushStandardOutput() {
  std::cout.flush();
  std::fflush(stdout);
}

}  // namespace

StandardOutputCapture::StandardOutputCapture() : lock_(CaptureMutex()) {
  FlushStandardOutput();
  previous_stream_buffer_ = std::cout.rdbuf(stream_text_.rdbuf());
  saved_ = ::dup(STDOUT_FILENO);
  if (saved_ < 0) return;
  captured_ = std::tmpfile();
  const int target = captured_ != nullptr ? ::fileno(captured_) : ::open("/dev/null", O_WRONLY);
  if (target >= 0) ::dup2(target, STDOUT_FILENO);
  if (captured_ == nullptr && target >= 0) ::close(target);
}

StandardOutputCapture::~StandardOutputCapture() {
  FlushStandardOutput();
  std::cout.rdbuf(previous_stream_buffer_);
  if (saved_ >= 0) {
    ::dup2(saved_, STDOUT_FILENO);
    ::close(saved_);
  }
  if (captured_ != nullptr) std::fclose(captured_);
}

std::string StandardOutputCapture::Text() const {
  FlushStandardOutput();
  std::string text = stream_text_.str();
  if (captured_ == nullptr) return text;
  char buffer[4096];
  const int fd = ::fileno(captured_);
  for (off_t offset = 0;;) {
    const ssize_t n = ::pread(fd, buffer, sizeof buffer, offset);
    if (n <= 0) break;
    text.append(buffer, static_cast<size_t>(n));
    offset += n;
  }
  return text;
}

}  // namespace eyeloop
