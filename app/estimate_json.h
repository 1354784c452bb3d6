// The JSON form of a hand-eye estimate, as `eyeloop calibrate --json` writes it.
#pragma once

#include "calib/handeye_estimate.h"

#include <nlohmann/json.hpp>

namespace eyeloop::app {

struct EstimateJsonContext {
  bool eye_to_hand = false;  ///< name the poses fMc / eMo instead of eMc / fMo
  bool scale_requested = false;
  int station_count = 0;
};

nlohmann::ordered_json EstimateToJson(const calib::HandEyeEstimate& estimate,
                                      const EstimateJsonContext& context);

}  // namespace eyeloop::app
