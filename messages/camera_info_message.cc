#include "messages/camera_info_message.h"

#include "core/input_error.h"
#include "vision/intrinsics_agreement.h"

#include <cstdio>
#include <string>

namespace eyeloop::messages {
namespace {

using Info = eyeloop_msgs::camera_info_t;

std::int8_t ModelCode(vision::DistortionModel model) {
  switch (model) {
    case vision::DistortionModel::kNone:
      return Info::DISTORTION_NONE;
    case vision::DistortionModel::kVisp:
      return Info::DISTORTION_VISP_KUD;
    case vision::DistortionModel::kRadialTangential:
      return Info::DISTORTION_RADIAL_TANGENTIAL;
    case vision::DistortionModel::kEquidistant:
      return Info::DISTORTION_EQUIDISTANT;
  }
  return Info::DISTORTION_NONE;
}

vision::DistortionModel ModelOfCode(std::int8_t code) {
  switch (code) {
    case Info::DISTORTION_NONE:
      return vision::DistortionModel::kNone;
    case Info::DISTORTION_VISP_KUD:
      return vision::DistortionModel::kVisp;
    case Info::DISTORTION_RADIAL_TANGENTIAL:
      return vision::DistortionModel::kRadialTangential;
    case Info::DISTORTION_EQUIDISTANT:
      return vision::DistortionModel::kEquidistant;
    default:
      throw InputError("distortion_model " + std::to_string(code) + " is not a DISTORTION_*");
  }
}

}  // namespace

eyeloop_msgs::camera_info_t CameraInfoMessage(const vision::CameraIntrinsics& intrinsics, int width,
                                              int height, const std::string& session_id,
                                              std::int64_t utime) {
  Info message{};
  message.version = Info::CURRENT_VERSION;
  message.utime = utime;
  message.session_id = session_id;
  message.width = width;
  message.height = height;
  message.px = intrinsics.px;
  message.py = intrinsics.py;
  message.u0 = intrinsics.u0;
  message.v0 = intrinsics.v0;
  message.distortion_model = ModelCode(intrinsics.distortion.model);
  for (int i = 0; i < 12; ++i) message.distortion[i] = intrinsics.distortion.coefficients[i];
  return message;
}

vision::CameraIntrinsics IntrinsicsOfCameraInfo(const eyeloop_msgs::camera_info_t& message) {
  for (const auto& [name, side] : {std::pair{"width", message.width}, {"height", message.height}}) {
    if (side < kMinImageSide || side > kMaxImageSide) {
      throw InputError(std::string(name) + " " + std::to_string(side) + " is not in [" +
                       std::to_string(kMinImageSide) + ", " + std::to_string(kMaxImageSide) + "]");
    }
  }
  vision::CameraIntrinsics intrinsics;
  intrinsics.px = message.px;
  intrinsics.py = message.py;
  intrinsics.u0 = message.u0;
  intrinsics.v0 = message.v0;
  intrinsics.distortion.model = ModelOfCode(message.distortion_model);
  const int count = vision::DistortionCoefficientCount(intrinsics.distortion.model);
  for (int i = 0; i < 12; ++i) {
    if (i >= count && message.distortion[i] != 0.0) {
      char value[32];
      std::snprintf(value, sizeof(value), "%.6g", message.distortion[i]);
      throw InputError("distortion[" + std::to_string(i) + "] is " + value + " but the model " +
                       vision::DistortionModelName(intrinsics.distortion.model) + " has " +
                       std::to_string(count) + " coefficients");
    }
    intrinsics.distortion.coefficients[i] = message.distortion[i];
  }
  intrinsics.image_width = static_cast<unsigned>(message.width);
  intrinsics.image_height = static_cast<unsigned>(message.height);
  return vision::ValidateIntrinsics(intrinsics, "camera_info_t of session " + message.session_id);
}

std::optional<std::string> CameraStatement::ForImage(int image_width, int image_height) const {
  if (disagreement) return disagreement;
  if (image_width == width && image_height == height) return std::nullopt;
  return "it states " + std::to_string(width) + "x" + std::to_string(height) +
         " images but sends " + std::to_string(image_width) + "x" + std::to_string(image_height);
}

std::optional<CameraStatement> JudgeCameraInfo(const void* data, std::size_t size,
                                               const vision::CameraIntrinsics& own,
                                               std::optional<Rejection>* rejection) {
  rejection->reset();
  const Decoded<Info> decoded = DecodeValid<Info>(data, size);
  CameraStatement statement;
  if (decoded) {
    const Info& info = *decoded.message;
    statement.session_id = info.session_id;
    statement.width = info.width;
    statement.height = info.height;
    // Validated with the same checks: this cannot throw.
    statement.disagreement = vision::IntrinsicsDisagreement(own, IntrinsicsOfCameraInfo(info));
    return statement;
  }
  *rejection = decoded.rejection;
  const Decoded<Info> formed = DecodeWellFormed<Info>(data, size);
  if (!formed || formed.message->session_id.empty() ||
      decoded.rejection.kind == RejectionKind::kVersion) {
    return std::nullopt;
  }
  statement.session_id = formed.message->session_id;
  statement.width = formed.message->width;
  statement.height = formed.message->height;
  statement.disagreement =
      "the camera states intrinsics that are not valid (" + decoded.rejection.reason + ")";
  return statement;
}

}  // namespace eyeloop::messages
