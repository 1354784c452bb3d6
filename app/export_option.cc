#include "app/export_option.h"

#include "core/file_io.h"
#include "core/input_error.h"
#include "core/json_file.h"
#include "core/pose.h"
#include "core/pose_json.h"
#include "core/text.h"
#include "io/handeye_export.h"
#include "io/visp_pose_yaml.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

namespace eyeloop::app {
namespace {

constexpr const char* kRosOptical = "ros-optical";

// REP 103's optical frame in its camera's body frame (x forward, y left, z up): z forward, x
// right, y down; rpy (-pi/2, 0, -pi/2), no translation.
Eigen::Isometry3d RosOpticalInMount() {
  Eigen::Isometry3d m_M_c = Eigen::Isometry3d::Identity();
  m_M_c.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return m_M_c;
}

// The mount file: a JSON {"translation": [...], "quaternion_wxyz": [...]} or a vpPoseVector YAML.
Eigen::Isometry3d ReadMount(const std::string& text) {
  if (text == kRosOptical) return RosOpticalInMount();
  if (text.size() < 5 || text.compare(text.size() - 5, 5, ".json") != 0) {
    return io::ReadVispPose(text);
  }
  return eyeloop::PoseFromJson(ReadJsonFile(text), text);
}

io::ExportFrames Frames(const ExportOptionText& text, bool eye_to_hand) {
  io::ExportFrames frames;
  frames.eye_in_hand = !eye_to_hand;
  frames.parent = eye_to_hand ? "base_link" : "tool0";
  frames.child = text.camera_mount.empty() ? "camera_optical_frame" : "camera_link";
  frames.target = "calibration_target";
  if (!text.frames.empty()) {
    const size_t comma = text.frames.find(',');
    frames.parent = text.frames.substr(0, comma);
    frames.child = comma == std::string::npos ? "" : text.frames.substr(comma + 1);
  }
  const std::string c = text.camera_mount.empty() ? "c" : "m";
  const std::string camera =
      text.camera_mount.empty() ? "the camera's optical frame c" : "the camera's mount frame m";
  frames.what = eye_to_hand ? "fM" + c + " (" + camera + " in the robot's base frame f)"
                            : "eM" + c + " (" + camera + " in the flange frame e)";
  return frames;
}

}  // namespace

void AddExportOptions(OptionParser& parser, ExportOptionText* text) {
  parser.AddRepeatedOption(
      "export", "FORMAT[=FILE]",
      "also write eMc (fMc) as ros-static-tf (static_transform_publisher's x y z qx qy qz qw\n"
      "      parent child), urdf (a fixed joint's <origin xyz rpy>), easy-handeye (its "
      "calibration YAML),\n      matrix (4x4) or opencv-yaml (FileStorage R, t); to FILE, or "
      "to standard output; repeatable",
      &text->exports);
  parser.AddOption("frames", "PARENT,CHILD",
                   "the frame names in the exports (default tool0 or, --eye-to-hand, base_link; "
                   "camera_optical_frame,\n      or camera_link with --camera-mount)",
                   &text->frames);
  parser.AddOption("camera-mount", "FILE|ros-optical",
                   "export the camera's mount frame m instead of its optical frame c: FILE holds "
                   "mMc, the optical\n      frame's pose in the mount frame (JSON translation "
                   "and quaternion_wxyz, or a vpPoseVector YAML), as\n      the camera's URDF "
                   "joint from its mount link to its optical frame gives it; ros-optical: REP "
                   "103's\n      rotation (rpy -pi/2, 0, -pi/2), no translation",
                   &text->camera_mount);
}

void CheckExportOptions(const ExportOptionText& text) {
  std::set<std::string> paths;
  for (const std::string& spec_text : text.exports) {
    const io::ExportSpec spec = io::ParseExportSpec(spec_text);
    const std::string path = spec.path.empty() ? "standard output" : spec.path;
    if (!spec.path.empty() && !paths.insert(spec.path).second) {
      throw InputError("--export: two exports to " + Quote(path));
    }
  }
  if (!text.frames.empty()) {
    const size_t comma = text.frames.find(',');
    const auto valid = [](const std::string& name) {
      if (name.empty()) return false;
      for (char c : name) {
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/' || c == '-' ||
              c == '.')) {
          return false;
        }
      }
      return true;
    };
    if (comma == std::string::npos || !valid(text.frames.substr(0, comma)) ||
        !valid(text.frames.substr(comma + 1))) {
      throw InputError(
          "--frames: expected PARENT,CHILD, two frame names of letters, digits and "
          "_ / - ., got " +
          Quote(text.frames));
    }
  }
  if (!text.camera_mount.empty()) {
    try {
      ReadMount(text.camera_mount);
    } catch (const InputError& error) {
      throw InputError(std::string("--camera-mount: ") + error.what());
    }
  }
}

bool WriteExports(const ExportOptionText& text, const calib::HandEyeEstimate& estimate,
                  bool eye_to_hand, std::ostream& out, std::ostream& err) {
  if (text.exports.empty()) return true;
  if (!estimate.IsRotationUsable() || !estimate.IsTranslationUsable()) {
    err << "eyeloop: not writing the --export files: a transform needs its rotation and its "
           "translation, and the data did not determine "
        << (estimate.IsRotationUsable() ? "the translation" : "the rotation") << "\n";
    return false;
  }
  Eigen::Isometry3d M = estimate.eMc;
  if (!text.camera_mount.empty()) M = io::WithCameraMount(M, ReadMount(text.camera_mount));
  const io::ExportFrames frames = Frames(text, eye_to_hand);
  for (const std::string& spec_text : text.exports) {
    const io::ExportSpec spec = io::ParseExportSpec(spec_text);
    const std::string content = io::ExportText(spec.format, M, frames);
    if (spec.path.empty()) {
      out << content;
    } else {
      eyeloop::WriteFileAtomically(spec.path, content);
      out << "wrote " << spec.path << " (" << io::ToString(spec.format) << ")\n";
    }
  }
  return true;
}

}  // namespace eyeloop::app
