// messages/image_message.h: camera_image_t to GrayImage, packed or strided, and every malformed
// message refused with the image named.
#include "messages/image_message.h"

#include "test_utilities/input_error.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace eyeloop::messages {
namespace {

using test::ThrowsInputErrorMentioning;

eyeloop_msgs::camera_image_t Message(int width, int height, int row_stride) {
  eyeloop_msgs::camera_image_t message;
  message.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
  message.utime = 1000;
  message.seq = 7;
  message.width = width;
  message.height = height;
  message.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
  message.row_stride = row_stride;
  message.size = row_stride * height;
  message.data.resize(static_cast<size_t>(message.size));
  for (size_t k = 0; k < message.data.size(); ++k) message.data[k] = static_cast<uint8_t>(k % 251);
  return message;
}

TEST(ImageMessageTest, PackedRowsAreCopiedAsTheyAre) {
  const eyeloop_msgs::camera_image_t message = Message(5, 3, 5);
  const vision::GrayImage image = DecodeCameraImage(message);
  EXPECT_EQ(image.width, 5);
  EXPECT_EQ(image.height, 3);
  EXPECT_EQ(image.name, "image 7");
  EXPECT_EQ(image.pixels, std::vector<std::uint8_t>(message.data.begin(), message.data.end()));
}

TEST(ImageMessageTest, PaddedRowsLoseTheirPadding) {
  const eyeloop_msgs::camera_image_t message = Message(4, 3, 6);
  const vision::GrayImage image = DecodeCameraImage(message);
  ASSERT_EQ(image.pixels.size(), 12u);
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 4; ++column) {
      EXPECT_EQ(image.pixels[static_cast<size_t>(row * 4 + column)],
                message.data[static_cast<size_t>(row * 6 + column)])
          << "row " << row << ", column " << column;
    }
  }
}

TEST(ImageMessageTest, MalformedMessagesAreRefusedNamingTheImage) {
  eyeloop_msgs::camera_image_t rgb = Message(4, 3, 4);
  rgb.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_RGB8;
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { DecodeCameraImage(rgb); }, "image 7"));
  eyeloop_msgs::camera_image_t short_stride = Message(4, 3, 4);
  short_stride.row_stride = 3;
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { DecodeCameraImage(short_stride); }, "image 7"));
  eyeloop_msgs::camera_image_t truncated = Message(4, 3, 4);
  truncated.data.pop_back();
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { DecodeCameraImage(truncated); }, "GRAY8"));
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { DecodeCameraImage(Message(0, 3, 4)); }, "image"));
  // Control: the same message, well formed, decodes.
  EXPECT_NO_THROW(DecodeCameraImage(Message(4, 3, 4)));
}

}  // namespace
}  // namespace eyeloop::messages
