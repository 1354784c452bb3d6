// build/bin/eyeloop: one executable, one subcommand per job. It runs `calibrate` on station
// files with eyeloop's own methods itself, loading neither ViSP's vision stack nor OpenCV's
// image codecs, and replaces itself (execv: same process, arguments, signals and exit code)
// with the full executable for every other run (app/dispatch.h, docs/benchmarks/startup.md).
#include "app/calibrate_command.h"
#include "app/command.h"
#include "app/dispatch.h"

#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

namespace {

// libexec/eyeloop/eyeloop-full next to this executable's bin/ (the build tree and an install
// have the same layout).
std::string FullExecutable() {
  char path[PATH_MAX];
  const ssize_t length = readlink("/proc/self/exe", path, sizeof path - 1);
  if (length <= 0) return "";
  const std::string self(path, static_cast<size_t>(length));
  return self.substr(0, self.rfind('/')) + "/../libexec/eyeloop/eyeloop-full";
}

[[noreturn]] void RunInFullExecutable(char** argv) {
  const std::string full = FullExecutable();
  execv(full.c_str(), argv);
  std::cerr << "eyeloop: cannot run " << (full.empty() ? "the full executable" : full) << ": "
            << std::strerror(errno) << "\n";
  std::exit(eyeloop::app::kExitFailure);
}

}  // namespace

int main(int argc, char** argv) {
  return eyeloop::app::Dispatch(
      argc, argv, [argv](const std::string& name, const eyeloop::app::Arguments& arguments) {
        if (name == "calibrate") {
          try {
            return eyeloop::app::RunCalibrateWith(arguments, {});
          } catch (const eyeloop::app::NeedsFullExecutable&) {
          }
        }
        RunInFullExecutable(argv);
      });
}
