// SIGINT and SIGTERM as a stop flag for the nodes' loops.
#pragma once

#include <atomic>

namespace eyeloop::app {

/// Installs handlers for SIGINT and SIGTERM that set the returned flag (once per process).
const std::atomic<bool>& InstallStopSignalHandlers();

}  // namespace eyeloop::app
