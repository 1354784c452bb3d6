// `eyeloop calibrate`, with the parts that need ViSP's vision stack or OpenCV's image codecs
// (the peer methods, the LCM-log input) given as backends, so that the light `eyeloop`
// executable runs the common case, station files with eyeloop's own methods, without loading
// them (docs/benchmarks/startup.md), and hands every other run to the full one.
#pragma once

#include "app/calibrate_log.h"
#include "app/command.h"
#include "calib/handeye_estimate.h"
#include "calib/station.h"

#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace eyeloop::app {

/// A peer method bound to its name: solves eye-in-hand stations.
using PeerSolver = std::function<calib::HandEyeEstimate(const std::vector<calib::Station>&)>;

/// What `calibrate` needs beyond eyeloop's own methods on station files. Empty members: not
/// available in this executable.
struct CalibrateBackends {
  /// The peer method of that name (peers/peer_methods.h).
  /// @throws InputError for a name that is no method, listing the valid ones.
  std::function<PeerSolver(const std::string& name)> peer;
  /// The --lcm-log input (app/calibrate_log.h).
  std::function<LogCalibration(const LogOptionText&, bool eye_to_hand, const StationSolver&,
                               std::ostream&, const ProgressCallback&)>
      log;
};

/// Thrown by RunCalibrateWith, after the options parsed, when the run needs a backend it was
/// not given: the caller runs the command again in the full executable.
struct NeedsFullExecutable {};

/// `eyeloop calibrate` with the given backends; returns the exit code (app/command.h).
/// @throws NeedsFullExecutable as above; InputError on bad input.
int RunCalibrateWith(const Arguments& arguments, const CalibrateBackends& backends);

/// The full executable's backends: every peer method and the LCM-log reader.
CalibrateBackends FullCalibrateBackends();

}  // namespace eyeloop::app
