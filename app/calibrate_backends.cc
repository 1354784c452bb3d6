// The full executable's backends of `eyeloop calibrate`: the peers and the LCM-log reader.
#include "app/calibrate_command.h"
#include "core/input_error.h"
#include "core/text.h"
#include "peers/peer_methods.h"

namespace eyeloop::app {
namespace {

// A peer method's name; the message lists eyeloop's own methods too.
peers::PeerMethod ParseMethod(const std::string& name) {
  std::string valid = "eyeloop, linear, subset-mean";
  for (const peers::PeerMethod method : peers::AllPeerMethods()) {
    if (peers::ToString(method) == name) return method;
    valid += ", " + peers::ToString(method);
  }
  throw InputError("--method: unknown method " + Quote(name) + " (valid: " + valid + ")");
}

}  // namespace

CalibrateBackends FullCalibrateBackends() {
  CalibrateBackends backends;
  backends.peer = [](const std::string& name) -> PeerSolver {
    const peers::PeerMethod method = ParseMethod(name);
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
