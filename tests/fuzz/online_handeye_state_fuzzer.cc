// The online hand-eye updater's saved state (io/online_handeye_state.h): the JSON text, read,
// checked for plausibility and restored; a restored updater must then solve and take a station.
#include "io/online_handeye_state.h"

#include "core/input_error.h"

#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    eyeloop::calib::OnlineHandEye updater = eyeloop::calib::OnlineHandEye::FromState(
        eyeloop::io::OnlineHandEyeStateFromJson(text, "fuzz"));
    (void)updater.Solve();
    eyeloop::calib::Station station;
    station.fMe = Eigen::Isometry3d::Identity();
    station.cMo = Eigen::Isometry3d::Identity();
    station.fMe.translation() = Eigen::Vector3d(0.3, 0.1, 0.5);
    station.cMo.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
    const double last_time_s = updater.state().keyframes.last_time_s;
    (void)updater.AddStation(station, last_time_s + 0.1);
    (void)updater.Solve();
  } catch (const eyeloop::InputError&) {
  }
  return 0;
}
