// A command's progress on one line of standard error, rewritten in place ("eyeloop
// autocalibrate: features 12/40"), only when standard error is a terminal and the command was
// not asked to be quiet; the line is cleared when the work is done.
#pragma once

#include "core/progress.h"

#include <chrono>
#include <ostream>
#include <string>

namespace eyeloop::app {

class ProgressLine {
 public:
  /// Shows progress on `out` when `enabled`; ForTerminal decides it for standard error.
  ProgressLine(std::ostream& out, std::string command, bool enabled);
  ~ProgressLine();

  /// Enabled when standard error is a terminal and not `quiet`.
  static bool ForTerminal(bool quiet);

  /// The callback to hand to the libraries (empty when disabled). It updates the line at most
  /// ten times a second, and at each new stage.
  ProgressCallback Callback();

  /// Clears the line.
  void Done();

 private:
  void Show(const std::string& stage, long done, long total);

  std::ostream& out_;
  std::string command_;
  bool enabled_;
  bool shown_ = false;
  std::string last_stage_;
  std::chrono::steady_clock::time_point last_shown_{};
};

}  // namespace eyeloop::app
