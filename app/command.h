// The subcommands of build/bin/eyeloop. Each takes the arguments after its name and returns the
// process exit code (see ExitCode).
#pragma once

#include <string>
#include <vector>

namespace eyeloop::app {

/// Exit codes, one meaning each.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,       ///< an unexpected internal failure
  kExitBadInput = 2,      ///< bad input or usage: the message names file, line and problem
  kExitUndetermined = 3,  ///< the data determine nothing usable (e.g. no usable motion)
};

using Arguments = std::vector<std::string>;

int RunAutocalibrate(const Arguments& arguments);
int RunCalibrate(const Arguments& arguments);
int RunCamera(const Arguments& arguments);
int RunPoses(const Arguments& arguments);
int RunRobot(const Arguments& arguments);
int RunDemo(const Arguments& arguments);
int RunServo(const Arguments& arguments);
int RunSimRobot(const Arguments& arguments);

}  // namespace eyeloop::app
