#include "app/option_groups.h"

#include "core/input_error.h"
#include "core/text.h"

namespace eyeloop::app {
namespace {

std::string WithNote(const std::string& help, const std::string& note) {
  return note.empty() ? help : help + " (" + note + ")";
}

}  // namespace

void AddCameraNameOption(OptionParser& parser, std::string* name, const std::string& context) {
  *name = kDefaultCameraName;
  parser.AddOption("camera-name", "NAME",
                   context + "the camera's name in a ViSP camera XML file (--intrinsics)", name);
}

void AddIntrinsicsOption(OptionParser& parser, std::string* text, const std::string& context,
                         const std::string& default_note) {
  std::string help = context +
                     "camera intrinsics: a ViSP camera XML, OpenCV FileStorage (YAML, XML) or "
                     "ROS camera_info\n      YAML file, with its distortion (the format is read "
                     "from the file), or PX,PY,U0,V0\n      in pixels without distortion";
  if (!default_note.empty()) help += " (default: " + default_note + ")";
  parser.AddOption("intrinsics", "FILE|PX,PY,U0,V0", help, text);
}

void AddSimCameraFlag(OptionParser& parser, bool* flag, const std::string& context) {
  parser.AddFlag("sim-camera",
                 context +
                     "the simulator's camera (640x480, px = py = 600, principal point "
                     "(320, 240))\n      and tag (36h11 id 0, 0.08 m) instead of --intrinsics",
                 flag);
}

void AddTagSizeOption(OptionParser& parser, std::string* value, const std::string& context,
                      const std::string& note) {
  parser.AddOption("tag-size", "M",
                   WithNote(context + "edge of the AprilTag 36h11's black border, metres", note),
                   value);
}

void AddTagIdOption(OptionParser& parser, std::string* value, const std::string& context) {
  parser.AddOption("tag-id", "N",
                   context + "the AprilTag 36h11 id of the tag to use, 0..586" +
                       (value->empty() ? " (default: the only tag in the image)" : ""),
                   value);
}

double ParseTagSize(const std::string& text) {
  const double size = ParseNumber("tag-size", text);
  if (!(size > 0.0)) throw InputError("--tag-size: must be > 0 metres");
  if (!(size <= kMaxTagSizeM)) {
    throw InputError("--tag-size: " + text + " metres is more than " + ShortNumber(kMaxTagSizeM) +
                     " (the edge of the tag's black border, in metres)");
  }
  return size;
}

int ParseTagId(const std::string& text) {
  return static_cast<int>(ParseInteger("tag-id", text, 0, 586, "(AprilTag 36h11 ids)"));
}

void AddLcmUrlOption(OptionParser& parser, std::string* url) {
  parser.AddOption("lcm-url", "URL", "LCM provider URL (default: LCM's own default)", url);
}

void AddSeedOption(OptionParser& parser, std::string* seed, const std::string& purpose) {
  *seed = "1";
  parser.AddOption("seed", "S", "seed of " + purpose, seed);
}

std::uint32_t ParseSeed(const std::string& text) {
  return static_cast<std::uint32_t>(ParseInteger("seed", text, 0, 0xffffffffLL));
}

}  // namespace eyeloop::app
