// messages/camera_info_message.h and camera_info_t's validated decoding: every distortion model
// round-trips through the message, and a message no camera model can be is refused.
#include "messages/camera_info_message.h"

#include "core/input_error.h"
#include "messages/channels.h"
#include "messages/validated_decode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace eyeloop::messages {
namespace {

vision::CameraIntrinsics Pinhole() {
  return vision::MakeIntrinsicsWithoutDistortion(600.0, 610.0, 321.5, 239.0);
}

std::vector<unsigned char> Encode(const eyeloop_msgs::camera_info_t& message) {
  std::vector<unsigned char> bytes(static_cast<std::size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

TEST(CameraInfoMessageTest, EveryDistortionModelRoundTrips) {
  std::vector<vision::CameraIntrinsics> models(4, Pinhole());
  models[1].distortion = vision::VispDistortion(-0.1, 0.1);
  models[2].distortion.model = vision::DistortionModel::kRadialTangential;
  models[2].distortion.coefficients = {-0.3, 0.08, 1e-3, -5e-4, -0.01, 0.01,
                                       0.0,  0.0,  1e-4, 0.0,   0.0,   0.0};
  models[3].distortion.model = vision::DistortionModel::kEquidistant;
  models[3].distortion.coefficients[0] = -0.01;
  models[3].distortion.coefficients[1] = 0.002;
  for (const vision::CameraIntrinsics& model : models) {
    const eyeloop_msgs::camera_info_t message = CameraInfoMessage(model, 640, 480, "camera-1", 7);
    const std::vector<unsigned char> bytes = Encode(message);
    const Decoded<eyeloop_msgs::camera_info_t> decoded =
        DecodeValid<eyeloop_msgs::camera_info_t>(bytes.data(), bytes.size());
    ASSERT_TRUE(decoded) << decoded.rejection.reason;
    const vision::CameraIntrinsics back = IntrinsicsOfCameraInfo(*decoded.message);
    EXPECT_EQ(back.px, model.px);
    EXPECT_EQ(back.py, model.py);
    EXPECT_EQ(back.u0, model.u0);
    EXPECT_EQ(back.v0, model.v0);
    EXPECT_EQ(back.distortion.model, model.distortion.model);
    EXPECT_EQ(back.distortion.coefficients, model.distortion.coefficients);
    EXPECT_EQ(back.image_width, 640u);
    EXPECT_EQ(back.image_height, 480u);
    EXPECT_EQ(decoded.message->session_id, "camera-1");
    EXPECT_EQ(decoded.message->utime, 7);
  }
}

TEST(CameraInfoMessageTest, AMessageNoCameraCanBeIsRefusedAsOutOfRange) {
  const auto refused = [](eyeloop_msgs::camera_info_t message, const std::string& reason) {
    const std::vector<unsigned char> bytes = Encode(message);
    const Decoded<eyeloop_msgs::camera_info_t> decoded =
        DecodeValid<eyeloop_msgs::camera_info_t>(bytes.data(), bytes.size());
    ASSERT_FALSE(decoded) << reason;
    EXPECT_NE(decoded.rejection.reason.find(reason), std::string::npos) << decoded.rejection.reason;
    EXPECT_THROW(IntrinsicsOfCameraInfo(message), InputError);
  };
  const eyeloop_msgs::camera_info_t valid = CameraInfoMessage(Pinhole(), 640, 480, "camera-1", 1);
  eyeloop_msgs::camera_info_t message = valid;
  message.distortion_model = 9;
  refused(message, "distortion_model 9");
  message = valid;
  message.distortion[0] = 0.1;  // pinhole: no coefficient
  refused(message, "distortion[0]");
  message = valid;
  message.width = 8;
  refused(message, "width 8");
  message = valid;
  message.px = -600.0;
  refused(message, "px");
  message = valid;
  message.u0 = 1e7;
  refused(message, "u0");
  // A lens that folds over inside the image: k1 = -2 turns back before the corners.
  message = valid;
  message.distortion_model = eyeloop_msgs::camera_info_t::DISTORTION_RADIAL_TANGENTIAL;
  message.distortion[0] = -2.0;
  refused(message, "camera_info_t");
  message = valid;
  message.session_id = "";
  const std::vector<unsigned char> bytes = Encode(message);
  const Decoded<eyeloop_msgs::camera_info_t> sessionless =
      DecodeValid<eyeloop_msgs::camera_info_t>(bytes.data(), bytes.size());
  ASSERT_FALSE(sessionless);
  EXPECT_NE(sessionless.rejection.reason.find("session_id is empty"), std::string::npos);
}

TEST(CameraInfoMessageTest, NotFiniteAndWrongVersionsAreRefusedByTheirKind) {
  eyeloop_msgs::camera_info_t message = CameraInfoMessage(Pinhole(), 640, 480, "camera-1", 1);
  message.py = std::numeric_limits<double>::quiet_NaN();
  std::vector<unsigned char> bytes = Encode(message);
  auto decoded = DecodeValid<eyeloop_msgs::camera_info_t>(bytes.data(), bytes.size());
  ASSERT_FALSE(decoded);
  EXPECT_EQ(decoded.rejection.kind, RejectionKind::kOutOfRange);
  message = CameraInfoMessage(Pinhole(), 640, 480, "camera-1", 1);
  message.version = 99;
  bytes = Encode(message);
  decoded = DecodeValid<eyeloop_msgs::camera_info_t>(bytes.data(), bytes.size());
  ASSERT_FALSE(decoded);
  EXPECT_EQ(decoded.rejection.kind, RejectionKind::kVersion);
  bytes.pop_back();
  EXPECT_EQ(CheckEncoding(MessageType::kCameraInfo, bytes.data(), bytes.size())->kind,
            RejectionKind::kTruncated);
  EXPECT_EQ(ChannelType(kCameraInfoChannel), MessageType::kCameraInfo);
}

}  // namespace
}  // namespace eyeloop::messages
