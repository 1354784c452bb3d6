// One guard for third-party code that prints (ViSP 3.5 prints on standard output from
// vpHandEyeCalibration and vpXmlParserCamera): a library must not print, so such calls run
// inside a StandardOutputCapture.
#pragma once

#include <cstdio>
#include <mutex>
#include <sstream>
#include <streambuf>
#include <string>

namespace eyeloop {

/// For its lifetime, what is printed on standard output is kept instead of shown: std::cout's
/// stream buffer is replaced by a string buffer (whatever buffer std::cout had, which comes back
/// afterwards), and file descriptor 1 (printf, puts) points at an anonymous temporary file.
/// Captures are serialised by a process-wide mutex. Other threads that print while a capture is
/// active are captured too: use it around short calls only.
class StandardOutputCapture {
 public:
  StandardOutputCapture();
  ~StandardOutputCapture();
  StandardOutputCapture(const StandardOutputCapture&) = delete;
  StandardOutputCapture& operator=(const StandardOutputCapture&) = delete;

  /// What was printed since the capture began: through std::cout first, then through file
  /// descriptor 1 (whose part is missing if the temporary file could not be made).
  std::string Text() const;

 private:
  std::lock_guard<std::mutex> lock_;
  std::ostringstream stream_text_;
  std::streambuf* previous_stream_buffer_ = nullptr;
  std::FILE* captured_ = nullptr;
  int saved_ = -1;
};

}  // namespace eyeloop
