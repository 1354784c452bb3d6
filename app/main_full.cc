// libexec/eyeloop/eyeloop-full: every command (build/bin/eyeloop hands it what it does not run
// itself; app/dispatch.h).
#include "app/command.h"
#include "app/dispatch.h"

#include <map>
#include <string>

int main(int argc, char** argv) {
  using eyeloop::app::Arguments;
  static const std::map<std::string, int (*)(const Arguments&)> commands = {
      {"autocalibrate", eyeloop::app::RunAutocalibrate},
      {"calibrate", eyeloop::app::RunCalibrate},
      {"camera", eyeloop::app::RunCamera},
      {"demo", eyeloop::app::RunDemo},
      {"poses", eyeloop::app::RunPoses},
      {"servo", eyeloop::app::RunServo},
      {"robot", eyeloop::app::RunRobot},
      {"simrobot", eyeloop::app::RunSimRobot}};
  return eyeloop::app::Dispatch(argc, argv, [](const std::string& name, const Arguments& arguments) {
    return commands.at(name)(arguments);
  });
}
