// The front of both executables: the command table, `--help`, and one error policy for every
// command (bad input: exit 2; a bug: exit 1, "this is a bug"). `build/bin/eyeloop` (app/main.cc)
// runs `calibrate` on station files itself and hands every other run to the full executable,
// `libexec/eyeloop/eyeloop-full` (app/main_full.cc), which runs every command: only the latter
// loads ViSP's vision stack and OpenCV's image codecs (docs/benchmarks/startup.md).
#pragma once

#include "app/command.h"

#include <functional>
#include <string>

namespace eyeloop::app {

/// Runs the command `name` on its arguments; returns the exit code. Called only for the names
/// of the command table.
using CommandRunner = std::function<int(const std::string& name, const Arguments& arguments)>;

/// main(): help, the command's name, and the errors that escape `run` turned into messages
/// and exit codes.
int Dispatch(int argc, char** argv, const CommandRunner& run);

}  // namespace eyeloop::app
