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

}  // namespace eyeloop::app
