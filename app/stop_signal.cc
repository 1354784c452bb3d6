#include "app/stop_signal.h"

#include <csignal>

namespace eyeloop::app {
namespace {

std::atomic<bool> stop_requested{false};

extern "C" void OnStopSignal(int) { stop_requested = true; }

}  // namespace

const std::atomic<bool>& InstallStopSignalHandlers() {
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  return stop_requested;
}

}  // namespace eyeloop::app
