// The full executable's backends of `eyeloop calibrate`: the peers and the LCM-log reader.
#include "app/calibrate_command.h"
#include "peers/peer_methods.h"

namespace eyeloop::app {

CalibrateBackends FullCalibrateBackends() {
  CalibrateBackends backends;
  backends.peer = [](const std::string& name) -> PeerSolver {
    const peers::PeerMethod method = peers::ParsePeerMethod(name);
    return [method](const std::vector<calib::Station>& stations) {
      return peers::CalibrateWithPeer(stations, method);
    };
  };
  backends.log = CalibrateFromLog;
  return backends;
}

int RunCalibrate(const Arguments& arguments) {
  return RunCalibrateWith(arguments, FullCalibrateBackends());
}

}  // namespace eyeloop::app
