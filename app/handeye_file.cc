#include "app/handeye_file.h"

#include "core/file_io.h"
#include "core/input_error.h"
#include "core/json_file.h"
#include "core/pose.h"
#include "core/text.h"
#include "io/easy_handeye_yaml.h"
#include "io/visp_pose_yaml.h"

#include <nlohmann/json.hpp>


namespace eyeloop::app {
namespace {

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Eigen::Isometry3d FromCalibrateJson(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  if (json.is_object() && json.contains("fMc")) {
    throw InputError(path + ": an eye-to-hand result (fMc); the servo needs eMc (eye-in-hand)");
  }
  if (!json.is_object() || !json.contains("eMc") || !json["eMc"].is_object()) {
    throw InputError(path + ": no \"eMc\" (expected the output of eyeloop calibrate --json)");
  }
  // calibrate writes the translation of a "translation_up_to_line" verdict as one point of the
  // line (with free_translation_axis): a number, but not a determined one.
  if (json.contains("observability") && json["observability"] != "full") {
    const std::string verdict = json["observability"].is_string()
                                    ? json["observability"].get<std::string>()
                                    : json["observability"].dump();
    throw InputError(path + ": eMc is not fully determined (observability " + verdict +
                     "); the servo needs the whole transform: calibrate again with stations "
                     "that rotate about two different axes");
  }
  const nlohmann::json& eMc = json["eMc"];
  const auto numbers = [&](const char* key, size_t count) {
    if (!eMc.contains(key) || eMc[key].is_null()) {
      throw InputError(path + ": eMc " + key + " is null: the calibration did not determine it" +
                       (json.contains("observability") && json["observability"].is_string()
                            ? " (observability " + json["observability"].get<std::string>() + ")"
                            : std::string()));
    }
    if (!eMc[key].is_array() || eMc[key].size() != count) {
      throw InputError(path + ": eMc " + key + " must be " + std::to_string(count) + " numbers");
    }
    Eigen::VectorXd out(static_cast<Eigen::Index>(count));
    for (size_t i = 0; i < count; ++i) {
      if (!eMc[key][i].is_number()) {
        throw InputError(path + ": eMc " + key + " must be " + std::to_string(count) + " numbers");
      }
      out(static_cast<Eigen::Index>(i)) = eMc[key][i].get<double>();
    }
    return out;
  };
  const Eigen::Vector3d translation = numbers("translation", 3);
  const Eigen::Vector4d wxyz = numbers("quaternion_wxyz", 4);
  try {
    return eyeloop::PoseFromTranslationQuaternion(translation, wxyz);
  } catch (const InputError& error) {
    throw InputError(path + ": eMc: " + error.what());
  }
}

Eigen::Isometry3d FromEasyHandeye(const std::string& path) {
  const io::EasyHandeyeCalibration calibration = io::ReadEasyHandeyeYaml(path);
  if (calibration.eye_on_hand == false) {
    throw InputError(path +
                     ": an eye-on-base calibration (eye_on_hand: false, the camera in the "
                     "robot's base); the servo needs eMc (eye-in-hand)");
  }
  return calibration.transform;
}

}  // namespace

Eigen::Isometry3d LoadHandEye(const std::string& path) {
  const Eigen::Isometry3d eMc = EndsWith(path, ".json") ? FromCalibrateJson(path)
                                : io::LooksLikeEasyHandeyeYaml(ReadFileText(path))
                                    ? FromEasyHandeye(path)
                                    : io::ReadVispPose(path);
  const double length = eMc.translation().norm();
  if (!(length <= kMaxHandEyeTranslationM)) {
    throw InputError(path + ": eMc translation is " + ShortestNumber(length) +
                     " m long, more than the plausible " +
                     ShortestNumber(kMaxHandEyeTranslationM) + " m");
  }
  return eMc;
}

}  // namespace eyeloop::app
