#include "app/dispatch.h"

#include "core/input_error.h"
#include "core/internal_error.h"

#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace eyeloop::app {
namespace {

struct CommandSummary {
  const char* name;
  const char* summary;
};

const std::vector<CommandSummary>& Commands() {
  static const std::vector<CommandSummary> commands = {
      {"autocalibrate", "hand-eye calibration without a target, from images of any scene"},
      {"calibrate", "hand-eye calibration from robot and camera poses (CSV or ViSP YAML)"},
      {"camera", "a real camera on LCM: a V4L2 device, a video file or image files"},
      {"demo", "the embedded demo: calibration, then a servo mission, all simulated"},
      {"poses",
       "target poses cMo from images (AprilTags, chessboard, circle grid, ChArUco, ArUco)"},
      {"robot", "the robot side of the LCM protocol on ViSP's robots (simulated or real)"},
      {"servo", "the servoing node: tag detection, task-function servo, commands over LCM"},
      {"simrobot", "the simulated arm and camera as an LCM node"},
  };
  return commands;
}

void PrintHelp(std::ostream& out) {
  out << "usage: eyeloop <command> [options]\n\n"
         "eyeloop servos a robot arm with an eye-in-hand camera and estimates the hand-eye\n"
         "transform eMc (camera pose in the end-effector frame).\n\ncommands:\n";
  for (const CommandSummary& command : Commands()) {
    out << "  " << command.name << std::string(15 - std::string(command.name).size(), ' ')
        << command.summary << "\n";
  }
  out << "\n'eyeloop <command> --help' describes a command.\n"
         "exit codes: 0 ok, 1 internal failure, 2 bad input or usage, 3 data determine nothing\n";
}

}  // namespace

int Dispatch(int argc, char** argv, const CommandRunner& run) {
  if (argc < 2) {
    PrintHelp(std::cerr);
    return kExitBadInput;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintHelp(std::cout);
    return kExitOk;
  }
  const Arguments arguments(argv + 2, argv + argc);
  for (const CommandSummary& command : Commands()) {
    if (name != command.name) continue;
    try {
      return run(name, arguments);
    } catch (const InputError& error) {
      std::cerr << "eyeloop " << name << ": " << error.what() << "\n";
      return kExitBadInput;
    } catch (const InternalError& error) {
      std::cerr << "eyeloop " << name << ": internal error (this is a bug): " << error.what()
                << "\n";
      return kExitFailure;
    } catch (const std::exception& error) {
      std::cerr << "eyeloop " << name << ": internal error: " << error.what() << "\n";
      return kExitFailure;
    }
  }
  std::cerr << "eyeloop: unknown command '" << name << "'\n\n";
  PrintHelp(std::cerr);
  return kExitBadInput;
}

}  // namespace eyeloop::app
