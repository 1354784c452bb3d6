#include "app/progress_line.h"

#include <unistd.h>

#include <utility>

namespace eyeloop::app {

ProgressLine::ProgressLine(std::ostream& out, std::string command, bool enabled)
    : out_(out), command_(std::move(command)), enabled_(enabled) {}

ProgressLine::~ProgressLine() { Done(); }

bool ProgressLine::ForTerminal(bool quiet) { return !quiet && ::isatty(STDERR_FILENO) == 1; }

ProgressCallback ProgressLine::Callback() {
  if (!enabled_) return {};
  return [this](const std::string& stage, long done, long total) { Show(stage, done, total); };
}

void ProgressLine::Show(const std::string& stage, long done, long total) {
  const auto now = std::chrono::steady_clock::now();
  if (stage == last_stage_ && now - last_shown_ < std::chrono::milliseconds(100)) return;
  last_stage_ = stage;
  last_shown_ = now;
  out_ << "\r\033[K" << command_ << ": " << stage << " " << done;
  if (total > 0) out_ << "/" << total;
  out_ << std::flush;
  shown_ = true;
}

void ProgressLine::Done() {
  if (!shown_) return;
  out_ << "\r\033[K" << std::flush;
  shown_ = false;
}

}  // namespace eyeloop::app
