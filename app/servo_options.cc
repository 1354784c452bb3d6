#include "app/servo_options.h"

#include "app/intrinsics_option.h"
#include "app/option_groups.h"
#include "app/simulator_defaults.h"
#include "core/input_error.h"
#include "core/units.h"
#include "vision/camera_intrinsics.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

namespace eyeloop::app {

void AddServoOptions(OptionParser& parser, ServoOptionText* text) {
  parser.AddOption("features", "pose|points",
                   "position-based (tag pose, default) or image-based (the 4 tag corners) servo",
                   &text->features);
  parser.AddOption("gain", "LAMBDA", "constant gain of T_c = -lambda L^+ e, 1/s (default 1.0)",
                   &text->gain);
  parser.AddOption("adaptive-gain", "L0,LINF,SLOPE",
                   "adaptive gain instead (ViSP's vpAdaptiveGain): lambda at 0, at infinity, "
                   "slope at 0",
                   &text->adaptive_gain);
  parser.AddOption("max-velocity", "M_S,RAD_S",
                   "velocity saturation keeping the direction (default 0.25,0.75)",
                   &text->max_velocity);
  parser.AddOption("smooth-start", "S",
                   "time constant of the smooth start, s; 0 disables (default 0.2)",
                   &text->smooth_start);
  parser.AddOption("tolerance", "MM,DEG",
                   "a goal is reached when the tag is within these of its goal pose, mean of the "
                   "last 10 images (default 0.2,0.05)",
                   &text->tolerance);
  AddIntrinsicsOption(parser, &text->intrinsics, "",
                      "the simulator's camera, px = py = 600, principal point (320, 240)");
  AddCameraNameOption(parser, &text->camera_name);
  AddTagSizeOption(parser, &text->tag_size);
  AddTagIdOption(parser, &text->tag_id);
  parser.AddOption("quad-decimate", "D",
                   "AprilTag quad decimation: 1 slowest, 2 default (corners are refined anyway)",
                   &text->quad_decimate);
}

servo::ServoNodeOptions MakeServoNodeOptions(const ServoOptionText& text) {
  servo::ServoNodeOptions options;
  if (text.features == "pose") {
    options.servo.features = servo::FeatureKind::kPose;
  } else if (text.features == "points") {
    options.servo.features = servo::FeatureKind::kImagePoints;
  } else {
    throw InputError("--features: 'pose' or 'points', not '" + text.features + "'");
  }
  servo::GainOptions& gain = options.servo.law.gain;
  gain.lambda = ParseNumber("gain", text.gain);
  if (!text.adaptive_gain.empty()) {
    const std::vector<double> values = ParseNumberList("adaptive-gain", text.adaptive_gain, 3);
    gain.adaptive = true;
    gain.lambda_zero = values[0];
    gain.lambda_infinity = values[1];
    gain.slope_at_zero = values[2];
  }
  try {
    servo::ValidateGainOptions(gain);
  } catch (const InputError& error) {
    throw InputError(std::string(text.adaptive_gain.empty() ? "--gain: " : "--adaptive-gain: ") +
                     error.what());
  }
  // A gain beyond 100/s would halve the error in 7 ms, faster than any camera's frame rate:
  // a typing error, not a setting.
  constexpr double kMaxGainPerS = 100.0;
  if (!(gain.lambda <= kMaxGainPerS) ||
      (gain.adaptive && !(gain.lambda_zero <= kMaxGainPerS && gain.slope_at_zero <= 1e6))) {
    throw InputError(std::string(text.adaptive_gain.empty() ? "--gain" : "--adaptive-gain") +
                     ": lambda at most " + std::to_string(static_cast<int>(kMaxGainPerS)) +
                     " 1/s (and the slope at most 1e6)");
  }
  const std::vector<double> limits = ParseNumberList("max-velocity", text.max_velocity, 2);
  if (!(limits[0] > 0.0) || !(limits[1] > 0.0)) {
    throw InputError("--max-velocity: both limits must be positive");
  }
  if (!(limits[0] <= 10.0) || !(limits[1] <= 10.0)) {
    throw InputError("--max-velocity: at most 10 m/s and 10 rad/s, got '" + text.max_velocity +
                     "'");
  }
  options.servo.law.max_linear_velocity_m_s = limits[0];
  options.servo.law.max_angular_velocity_rad_s = limits[1];
  options.servo.law.smooth_start_s = ParseNumber("smooth-start", text.smooth_start);
  if (!(options.servo.law.smooth_start_s >= 0.0)) {
    throw InputError("--smooth-start: must be >= 0");
  }
  if (!(options.servo.law.smooth_start_s <= 60.0)) {
    throw InputError("--smooth-start: at most 60 s, got '" + text.smooth_start + "'");
  }
  const std::vector<double> tolerance = ParseNumberList("tolerance", text.tolerance, 2);
  if (!(tolerance[0] > 0.0) || !(tolerance[1] > 0.0)) {
    throw InputError("--tolerance: both must be positive");
  }
  if (!(tolerance[0] <= 1000.0) || !(tolerance[1] <= 180.0)) {
    throw InputError("--tolerance: at most 1000 mm and 180 degrees, got '" + text.tolerance + "'");
  }
  options.servo.converged_translation_m = 1e-3 * tolerance[0];
  options.servo.converged_rotation_rad = tolerance[1] * kDegree;

  if (text.intrinsics.empty()) {
    // The simulator's camera, its image size left open (a servo may watch any camera).
    options.intrinsics = SimulatorCameraIntrinsics();
    options.intrinsics.image_width = 0;
    options.intrinsics.image_height = 0;
  } else {
    vision::IntrinsicsSelection selection;
    selection.camera_name = text.camera_name;
    options.intrinsics = ParseIntrinsicsOption(text.intrinsics, selection);
  }
  options.tag.tag_size_m = ParseTagSize(text.tag_size);
  options.tag.tag_id = ParseTagId(text.tag_id);
  options.tag.quad_decimate = static_cast<float>(ParseNumber("quad-decimate", text.quad_decimate));
  if (!(options.tag.quad_decimate >= 1.0f)) throw InputError("--quad-decimate: must be >= 1");
  if (!(options.tag.quad_decimate <= 16.0f)) {
    throw InputError("--quad-decimate: at most 16 (the tag would not be found)");
  }
  return options;
}

namespace {

// "DEG,MM" of an angle (rad) and a length (m), as the help shows a default.
std::string DegreesMillimetres(double rad, double m) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.3g,%.3g", rad / kDegree, 1e3 * m);
  return text;
}

std::string DegreesOnly(double rad) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3g", rad / kDegree);
  return text;
}

// Two positive numbers "DEG,MM" of option `name`, as (rad, m).
std::pair<double, double> ParseAngleLength(const std::string& name, const std::string& text) {
  const std::vector<double> values = ParseNumberList(name, text, 2);
  if (!(values[0] > 0.0) || !(values[1] > 0.0)) {
    throw InputError("--" + name + ": both must be positive (degrees, millimetres)");
  }
  if (!(values[0] <= 180.0) || !(values[1] <= 1000.0)) {
    throw InputError("--" + name + ": at most 180 degrees and 1000 mm, got '" + text + "'");
  }
  return {values[0] * kDegree, 1e-3 * values[1]};
}

}  // namespace

void AddRecalibrationOptions(OptionParser& parser, RecalibrationOptionText* text) {
  const servo::RecalibrationOptions defaults;
  parser.AddFlag("recalibrate",
                 "online recalibration: estimate eMc from the servo's own motions and move the "
                 "servo's eMc towards each usable estimate by a bounded step",
                 &text->recalibrate);
  parser.AddOption("recalibration-state", "FILE",
                   "implies --recalibrate: the updater's state, restored from FILE at start when "
                   "it exists (the servo then starts from its estimate when usable) and saved "
                   "to it after each accepted motion; a corrupt FILE, or one saved with other "
                   "options, is refused: delete it to start afresh",
                   &text->state_path);
  parser.AddOption(
      "max-handeye-step", "DEG,MM",
      "on each image the servo's eMc moves towards the latest usable estimate by at most this "
      "rotation and translation (default " +
          DegreesMillimetres(defaults.max_rotation_step_rad, defaults.max_translation_step_m) + ")",
      &text->max_step);
  parser.AddOption("handeye-sigma", "DEG,MM",
                   "an estimate is usable when its one-sigma bounds are within these (default " +
                       DegreesMillimetres(defaults.updater.max_rotation_sigma_rad,
                                          defaults.updater.max_translation_sigma_m) +
                       ")",
                   &text->sigma);
  parser.AddOption("excitation", "DEG",
                   "when nothing usable is known yet at the first detection (and after a "
                   "knocked camera is detected), the servo first turns the camera by this much "
                   "about its x axis (the sign is the sense), then about its optical axis, both "
                   "about the tag's centre (the two initial motions of Andreff et al., "
                   "RR-3507), then goes through the mission; 0: no such motions (default " +
                       DegreesOnly(defaults.excitation.angle_rad) + ")",
                   &text->excitation);
  parser.AddOption("time-offset", "S",
                   "the robot pose of an image stamped t is the one at t + S, seconds (a camera "
                   "whose clock or transport lags: negative); measure it with eyeloop calibrate "
                   "--lcm-log FILE --estimate-time-offset RANGE_S (default 0)",
                   &text->time_offset);
}

servo::RecalibrationOptions MakeRecalibrationOptions(const RecalibrationOptionText& text) {
  servo::RecalibrationOptions options;
  options.enabled = text.recalibrate || !text.state_path.empty();
  options.state_path = text.state_path;
  if (!options.enabled) {
    for (const auto& [name, value] :
         {std::pair{"--max-handeye-step", &text.max_step},
          std::pair{"--handeye-sigma", &text.sigma}, std::pair{"--excitation", &text.excitation},
          std::pair{"--time-offset", &text.time_offset}}) {
      if (!value->empty()) {
        throw InputError(std::string(name) + ": only with --recalibrate or --recalibration-state");
      }
    }
  }
  if (!text.max_step.empty()) {
    std::tie(options.max_rotation_step_rad, options.max_translation_step_m) =
        ParseAngleLength("max-handeye-step", text.max_step);
  }
  if (!text.sigma.empty()) {
    std::tie(options.updater.max_rotation_sigma_rad, options.updater.max_translation_sigma_m) =
        ParseAngleLength("handeye-sigma", text.sigma);
  }
  if (!text.excitation.empty()) {
    const double degrees = ParseNumber("excitation", text.excitation);
    if (!(std::abs(degrees) <= 45.0)) {
      throw InputError("--excitation: degrees in [-45, 45] (the tag stays detectable), 0 for none");
    }
    options.excitation.angle_rad = degrees * kDegree;
  }
  if (!text.time_offset.empty()) {
    options.time_offset_s = ParseNumber("time-offset", text.time_offset);
    if (!(std::abs(options.time_offset_s) <= 1.0)) {
      throw InputError("--time-offset: seconds in [-1, 1]");
    }
  }
  return options;
}

}  // namespace eyeloop::app
