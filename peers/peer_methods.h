// The methods users compare eyeloop with, called rather than rewritten: OpenCV 4.6's
// cv::calibrateHandEye (five methods) and ViSP 3.5's vpHandEyeCalibration::calibrate.
#pragma once

#include "calib/handeye_estimate.h"
#include "calib/station.h"

#include <string>
#include <vector>

namespace eyeloop::peers {

enum class PeerMethod {
  kOpenCvTsai,
  kOpenCvPark,
  kOpenCvHoraud,
  kOpenCvAndreff,
  kOpenCvDaniilidis,
  kVisp,
};

/// All peers, in the order above.
const std::vector<PeerMethod>& AllPeerMethods();

/// "opencv-tsai", ..., "visp".
std::string ToString(PeerMethod method);

/// Parses a name of ToString's; throws InputError listing the valid names otherwise.
PeerMethod ParsePeerMethod(const std::string& name);

/// Runs a peer on eye-in-hand stations (use ToEyeInHandForm first for eye-to-hand ones). A
/// failure (an exception, a non-finite or non-rotation answer, ViSP's error code) is returned as
/// kUnobservable with the peer's message. The peers report no verdict of their own: an answer
/// gets the one eyeloop's linear method finds on the same stations (calib/kronecker.h), so what
/// the motions do not determine is not reported (translation zeroed, or projected off the free
/// axis), and data no rigid eMc explains are kInconsistent; its AX = XB residuals are measured
/// on the motions (calib::FillMotionResiduals). Both peers form their own motions from every
/// pair of stations.
/// @throws InputError when a station is not a finite rigid transform (calib::ValidateStations).
calib::HandEyeEstimate CalibrateWithPeer(const std::vector<calib::Station>& stations, PeerMethod method);

}  // namespace eyeloop::peers
