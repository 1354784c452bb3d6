// Progress of a long computation, reported to whoever runs it (libraries never print: the
// commands show it on a terminal, app/progress_line.h).
#pragma once

#include <functional>
#include <string>

namespace eyeloop {

/// Called as work advances: `stage` names the step ("features", "bundle adjustment", ...),
/// `done` of `total` units are finished (`total` <= 0 when unknown). Called from the thread
/// doing the work; it must be cheap.
using ProgressCallback = std::function<void(const std::string& stage, long done, long total)>;

}  // namespace eyeloop
