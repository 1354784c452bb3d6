// The servo's command-line options, shared by `eyeloop servo` and `eyeloop demo`.
#pragma once

#include "app/option_parser.h"
#include "servo/servo_node.h"

#include <string>

namespace eyeloop::app {

/// The servo options as typed; defaults are the simulator's camera and tag.
struct ServoOptionText {
  std::string features = "pose";
  std::string gain = "1.0";
  std::string adaptive_gain;  // empty: constant gain
  std::string max_velocity = "0.25,0.75";
  std::string smooth_start = "0.2";
  std::string tolerance = "0.2,0.05";
  std::string intrinsics;  // empty: the simulator's camera
  std::string camera_name = "Camera";
  std::string tag_size = "0.08";
  std::string tag_id = "0";
  std::string quad_decimate = "2";
};

/// Registers --features, --gain, --adaptive-gain, --max-velocity, --smooth-start, --tolerance,
/// --intrinsics, --camera-name, --tag-size, --tag-id, --quad-decimate on `parser`.
void AddServoOptions(OptionParser& parser, ServoOptionText* text);

/// The node options of `text` (mission and eMc left for the caller).
/// @throws InputError naming the option when a value is invalid.
servo::ServoNodeOptions MakeServoNodeOptions(const ServoOptionText& text);

/// The online recalibration options of `eyeloop servo` as typed. Empty texts stand for the
/// defaults of servo::RecalibrationOptions and calib::OnlineOptions.
struct RecalibrationOptionText {
  bool recalibrate = false;
  std::string state_path;   ///< implies recalibrate
  std::string max_step;     ///< "DEG,MM"
  std::string sigma;        ///< "DEG,MM"
  std::string excitation;   ///< "DEG"
  std::string time_offset;  ///< "S"
};

/// Registers --recalibrate, --recalibration-state, --max-handeye-step, --handeye-sigma,
/// --excitation and --time-offset on `parser`, their help showing the library's defaults.
void AddRecalibrationOptions(OptionParser& parser, RecalibrationOptionText* text);

/// The recalibration options of `text`: enabled by --recalibrate or --recalibration-state; the
/// updater's scale model, forgetting and windows are the library's defaults (a state file saved
/// with others is refused when loaded), its usable thresholds and the step bounds from `text`.
/// @throws InputError naming the option when a value is invalid, or when a step, threshold or
///         excitation is given without recalibration.
servo::RecalibrationOptions MakeRecalibrationOptions(const RecalibrationOptionText& text);

}  // namespace eyeloop::app
