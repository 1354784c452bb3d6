// What to do when a calibration's data fall short, in words: the next stations to take for
// the verdict the data gave (calibrate's "next:" line and the JSON's "advice").
#pragma once

#include "app/estimate_json.h"
#include "calib/handeye_estimate.h"

#include <string>

namespace eyeloop::app {

/// "" for a full verdict; otherwise the stations or checks that would determine the rest, e.g.
/// "rotate about an axis not parallel to (0.00, 0.00, 1.00) (the flange frame) to determine the
/// translation along it".
std::string Advice(const calib::HandEyeEstimate& estimate, const EstimateJsonContext& context);

}  // namespace eyeloop::app
