// The options several commands share, each declared once here (name, value name, help text,
// default, validation): the camera, the target (an AprilTag 36h11), LCM and the random seed.
// A command registers the ones it takes; `context` prefixes a help text with where the option
// applies (e.g. "--lcm-log: "). Options one command alone takes stay in its file.
#pragma once

#include "app/option_parser.h"
#include "vision/apriltag_estimator.h"
#include "vision/camera_intrinsics.h"

#include <cstdint>
#include <string>

namespace eyeloop::app {

// ---- camera ----

/// The default of --camera-name.
inline constexpr char kDefaultCameraName[] = "Camera";

/// --camera-name NAME (default Camera): the camera's name in a ViSP camera XML file. `*name` is
/// set to the default here.
void AddCameraNameOption(OptionParser& parser, std::string* name, const std::string& context = "");
/// --intrinsics FILE|PX,PY,U0,V0: a camera intrinsics file (ViSP camera XML, OpenCV FileStorage
/// YAML/XML or ROS camera_info YAML, the format detected from its content) or a pinhole camera
/// without distortion (pixels); parse it with ParseIntrinsicsOption (app/intrinsics_option.h).
/// `default_note`, when not empty, says what an absent --intrinsics means.
void AddIntrinsicsOption(OptionParser& parser, std::string* text, const std::string& context = "",
                         const std::string& default_note = "");
/// --sim-camera: the simulator's camera and tag (app/simulator_defaults.h).
void AddSimCameraFlag(OptionParser& parser, bool* flag, const std::string& context = "");

// ---- target: one AprilTag 36h11 ----

/// --tag-size M: edge of the tag's black border, metres. The default is `*value` as given
/// (empty: none); `note` is added to the help in parentheses when not empty.
void AddTagSizeOption(OptionParser& parser, std::string* value, const std::string& context = "",
                      const std::string& note = "");
/// --tag-id N: the AprilTag 36h11 id, 0..586. The default is `*value` as given; empty: the only
/// tag in the image.
void AddTagIdOption(OptionParser& parser, std::string* value, const std::string& context = "");
/// The largest --tag-size, metres: beyond it a number is a wrong unit (millimetres?), and the
/// tag's corners would be placed kilometres away.
inline constexpr double kMaxTagSizeM = 10.0;
/// @throws InputError "--tag-size: ..." unless `text` is a number in (0, kMaxTagSizeM].
double ParseTagSize(const std::string& text);
/// @throws InputError "--tag-id: ..." unless `text` is an integer in 0..586.
int ParseTagId(const std::string& text);

// ---- LCM ----

/// --lcm-url URL: the LCM provider (default: LCM's own); checked when opened (OpenLcm).
void AddLcmUrlOption(OptionParser& parser, std::string* url);

// ---- random seed ----

/// --seed S (default 1): the seed of the command's random generator; `purpose` ends the help,
/// e.g. "the random subsets" gives "seed of the random subsets".
void AddSeedOption(OptionParser& parser, std::string* seed, const std::string& purpose);
/// @throws InputError "--seed: ..." unless `text` is an integer in 0..4294967295.
std::uint32_t ParseSeed(const std::string& text);

}  // namespace eyeloop::app
