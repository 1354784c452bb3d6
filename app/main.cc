// build/bin/eyeloop: one executable, one subcommand per job.
#include "app/command.h"
#include "core/input_error.h"
#include "core/internal_error.h"

#include <exception>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

namespace {

struct Command {
  const char* name;
  const char* summary;
  std::function<int(const eyeloop::app::Arguments&)> run;
};

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"autocalibrate", "hand-eye calibration without a target, from images of any scene",
       eyeloop::app::RunAutocalibrate},
      {"calibrate", "hand-eye calibration from robot and camera poses (CSV or ViSP YAML)",
       eyeloop::app::RunCalibrate},
      {"demo", "the embedded demo: calibration, then a servo mission, all simulated",
       eyeloop::app::RunDemo},
      {"poses", "target poses cMo from images (AprilTag 36h11 or chessboard)",
       eyeloop::app::RunPoses},
      {"servo", "the servoing node: tag detection, task-function servo, commands over LCM",
       eyeloop::app::RunServo},
      {"simrobot", "the simulated arm and camera as an LCM node", eyeloop::app::RunSimRobot},
  };
  return commands;
}

void PrintHelp(std::ostream& out) {
  out << "usage: eyeloop <command> [options]\n\n"
         "eyeloop servos a robot arm with an eye-in-hand camera and estimates the hand-eye\n"
         "transform eMc (camera pose in the end-effector frame).\n\ncommands:\n";
  for (const Command& command : Commands()) {
    out << "  " << command.name << std::string(15 - std::string(command.name).size(), ' ')
        << command.summary << "\n";
  }
  out << "\n'eyeloop <command> --help' describes a command.\n"
         "exit codes: 0 ok, 1 internal failure, 2 bad input or usage, 3 data determine nothing\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintHelp(std::cerr);
    return eyeloop::app::kExitBadInput;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintHelp(std::cout);
    return eyeloop::app::kExitOk;
  }
  const eyeloop::app::Arguments arguments(argv + 2, argv + argc);
  for (const Command& command : Commands()) {
    if (name != command.name) continue;
    try {
      return command.run(arguments);
    } catch (const eyeloop::InputError& error) {
      std::cerr << "eyeloop " << name << ": " << error.what() << "\n";
      return eyeloop::app::kExitBadInput;
    } catch (const eyeloop::InternalError& error) {
      std::cerr << "eyeloop " << name << ": internal error (this is a bug): " << error.what()
                << "\n";
      return eyeloop::app::kExitFailure;
    } catch (const std::exception& error) {
      std::cerr << "eyeloop " << name << ": internal error: " << error.what() << "\n";
      return eyeloop::app::kExitFailure;
    }
  }
  std::cerr << "eyeloop: unknown command '" << name << "'\n\n";
  PrintHelp(std::cerr);
  return eyeloop::app::kExitBadInput;
}
