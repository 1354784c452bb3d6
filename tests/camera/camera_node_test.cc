// camera/camera_node.h and camera/frame_source.h on LCM's memq:// (one process): which files a
// pattern names, what the node publishes, its pacing by the subscriber's answers, and the frames
// it refuses.
#include "camera/camera_node.h"

#include "core/input_error.h"
#include "messages/camera_info_message.h"
#include "messages/channels.h"
#include "messages/lcm_wait.h"
#include "messages/validated_decode.h"
#include "vision/gray_image.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace eyeloop::camera {
namespace {

using testing::HasSubstr;

vision::GrayImage Gray(int width, int height, std::uint8_t level) {
  vision::GrayImage image;
  image.width = width;
  image.height = height;
  image.pixels.assign(static_cast<std::size_t>(width) * height, level);
  image.name = "grey";
  return image;
}

// Collects what the node publishes on memq://; with `answer`, answers each image with a servo
// status stamped as the image, as the servo does.
class Subscriber {
 public:
  Subscriber(lcm::LCM& lcm, bool answer) : lcm_(lcm), answer_(answer) {
    lcm.subscribe(messages::kCameraImageChannel, &Subscriber::OnImage, this);
    lcm.subscribe(messages::kCameraInfoChannel, &Subscriber::OnInfo, this);
  }
  std::vector<eyeloop_msgs::camera_image_t> images;
  std::vector<eyeloop_msgs::camera_info_t> infos;

 private:
  void OnImage(const lcm::ReceiveBuffer* buffer, const std::string&) {
    auto decoded =
        messages::DecodeValid<eyeloop_msgs::camera_image_t>(buffer->data, buffer->data_size);
    ASSERT_TRUE(decoded) << decoded.rejection.reason;
    images.push_back(*decoded.message);
    if (!answer_) return;
    eyeloop_msgs::servo_status_t status{};
    status.version = eyeloop_msgs::servo_status_t::CURRENT_VERSION;
    status.utime = decoded.message->utime;
    status.goal_name = "goal";
    lcm_.publish(messages::kServoStatusChannel, &status);
  }
  void OnInfo(const lcm::ReceiveBuffer* buffer, const std::string&) {
    auto decoded =
        messages::DecodeValid<eyeloop_msgs::camera_info_t>(buffer->data, buffer->data_size);
    ASSERT_TRUE(decoded) << decoded.rejection.reason;
    infos.push_back(*decoded.message);
  }
  lcm::LCM& lcm_;
  bool answer_;
};

class CameraNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = std::filesystem::temp_directory_path() /
                 ("eyeloop_camera_node_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(directory_);
    std::filesystem::create_directories(directory_);
  }
  void TearDown() override { std::filesystem::remove_all(directory_); }
  std::string Path(const std::string& name) const { return (directory_ / name).string(); }

  // frame-0.png ... frame-(n-1).png, 64x48, grey levels 10, 20, ...
  std::vector<std::string> WriteFrames(int count) const {
    std::vector<std::string> paths;
    for (int k = 0; k < count; ++k) {
      paths.push_back(Path("frame-" + std::to_string(k) + ".png"));
      vision::WriteGrayImage(paths.back(), Gray(64, 48, static_cast<std::uint8_t>(10 * (k + 1))));
    }
    return paths;
  }

  std::filesystem::path directory_;
};

TEST_F(CameraNodeTest, APatternNamesAFolderAGlobOrAFile) {
  WriteFrames(3);
  std::ofstream(Path("notes.txt")) << "x\n";
  std::ofstream(Path(".hidden.png")) << "x\n";
  EXPECT_EQ(ImageFilesOf(Path("")).size(), 4u);  // the folder: every file but the hidden one
  EXPECT_THAT(ImageFilesOf(Path("*.png")),
              testing::ElementsAre(Path("frame-0.png"), Path("frame-1.png"), Path("frame-2.png")));
  EXPECT_THAT(ImageFilesOf(Path("frame-[12].png")),
              testing::ElementsAre(Path("frame-1.png"), Path("frame-2.png")));
  EXPECT_THAT(ImageFilesOf(Path("frame-1.png")), testing::ElementsAre(Path("frame-1.png")));
  const auto error = [](const std::string& pattern) {
    try {
      ImageFilesOf(pattern);
    } catch (const InputError& refusal) {
      return std::string(refusal.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(error(Path("*.jpg")), HasSubstr("no file matches"));
  EXPECT_THAT(error(Path("missing.png")), HasSubstr("no such file or folder"));
  EXPECT_THAT(error(Path("no-folder/*.png")), HasSubstr("no folder"));
  EXPECT_THAT(error(Path("*/frame-1.png")), HasSubstr("wildcards only in the file name"));
}

TEST_F(CameraNodeTest, PublishesEachFrameWithItsSessionAndTheIntrinsicsFirst) {
  lcm::LCM lcm("memq://");
  Subscriber subscriber(lcm, /*answer=*/false);
  CameraNodeOptions options;
  options.rate_hz = 200.0;
  options.intrinsics = vision::MakeIntrinsicsWithoutDistortion(60.0, 60.0, 32.0, 24.0);
  CameraNode node(lcm, OpenImageFiles("frames", WriteFrames(4)), options);
  const std::atomic<bool> stop{false};
  EXPECT_EQ(node.Run(stop), CameraNode::RunEnd::kEndOfSource);
  messages::HandlePending(lcm);
  ASSERT_EQ(subscriber.images.size(), 4u);
  ASSERT_EQ(subscriber.infos.size(), 1u);  // 4 frames at 200 Hz: within one info period
  for (std::size_t k = 0; k < 4; ++k) {
    const eyeloop_msgs::camera_image_t& image = subscriber.images[k];
    EXPECT_EQ(image.seq, static_cast<std::int64_t>(k + 1));
    EXPECT_EQ(image.session_id, node.session_id());
    EXPECT_EQ(image.width, 64);
    EXPECT_EQ(image.data[0], 10 * (k + 1));
  }
  EXPECT_EQ(subscriber.infos[0].session_id, node.session_id());
  EXPECT_EQ(messages::IntrinsicsOfCameraInfo(subscriber.infos[0]).image_width, 64u);
  EXPECT_EQ(node.statistics().published, 4);
  EXPECT_EQ(node.statistics().bad_frames, 0);
  EXPECT_NEAR(node.statistics().rate_hz(), 200.0, 60.0);
}

TEST_F(CameraNodeTest, WithoutARateEachImageWaitsForTheSubscribersAnswer) {
  lcm::LCM lcm("memq://");
  Subscriber subscriber(lcm, /*answer=*/true);
  CameraNodeOptions options;
  options.subscriber_wait_s = 5.0;
  CameraNode node(lcm, OpenImageFiles("frames", WriteFrames(5)), options);
  const std::atomic<bool> stop{false};
  EXPECT_EQ(node.Run(stop), CameraNode::RunEnd::kEndOfSource);
  // Each image was received (and answered) before the next was published.
  EXPECT_EQ(subscriber.images.size(), 5u);
  EXPECT_EQ(node.statistics().subscriber_timeouts, 0);
  EXPECT_TRUE(subscriber.infos.empty()) << "no intrinsics given, none stated";
}

TEST_F(CameraNodeTest, WithoutAnAnswerEachImageWaitsAtMostTheWait) {
  lcm::LCM lcm("memq://");
  Subscriber subscriber(lcm, /*answer=*/false);
  CameraNodeOptions options;
  options.subscriber_wait_s = 0.02;
  options.max_images = 3;
  CameraNode node(lcm, OpenImageFiles("frames", WriteFrames(5)), options);
  const std::atomic<bool> stop{false};
  EXPECT_EQ(node.Run(stop), CameraNode::RunEnd::kMaxImages);
  EXPECT_EQ(node.statistics().published, 3);
  EXPECT_EQ(node.statistics().subscriber_timeouts, 3);
}

TEST_F(CameraNodeTest, BadFilesAndOtherSizesAreNotPublishedAndTheNodeGoesOn) {
  std::vector<std::string> paths = WriteFrames(2);
  std::ofstream(Path("broken.png")) << "not an image\n";
  vision::WriteGrayImage(Path("large.png"), Gray(80, 60, 1));
  vision::WriteGrayImage(Path("tiny.png"), Gray(8, 8, 1));
  paths = {Path("tiny.png"), paths[0], Path("broken.png"), Path("large.png"), paths[1]};
  lcm::LCM lcm("memq://");
  Subscriber subscriber(lcm, /*answer=*/false);
  CameraNodeOptions options;
  options.rate_hz = 500.0;
  CameraNode node(lcm, OpenImageFiles("frames", paths), options);
  std::vector<std::string> problems;
  const std::atomic<bool> stop{false};
  node.Run(stop, {}, [&](const std::string& problem) { problems.push_back(problem); });
  messages::HandlePending(lcm);
  EXPECT_EQ(subscriber.images.size(), 2u);
  EXPECT_EQ(node.statistics().frames_read, 5);
  EXPECT_EQ(node.statistics().bad_frames, 3);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_THAT(problems[0], HasSubstr("8x8 is outside the sizes receivers accept"));
  EXPECT_THAT(problems[1], HasSubstr("broken.png"));
  EXPECT_THAT(problems[2], HasSubstr("80x60, but this session's images are 64x48"));
}

TEST_F(CameraNodeTest, IntrinsicsOfAnotherSizeOrInvalidForTheFramesAreAnInputError) {
  lcm::LCM lcm("memq://");
  CameraNodeOptions options;
  options.rate_hz = 100.0;
  options.intrinsics = vision::MakeIntrinsicsWithoutDistortion(60.0, 60.0, 32.0, 24.0);
  options.intrinsics->image_width = 640;
  options.intrinsics->image_height = 480;
  CameraNode node(lcm, OpenImageFiles("frames", WriteFrames(1)), options);
  const std::atomic<bool> stop{false};
  try {
    node.Run(stop);
    ADD_FAILURE() << "intrinsics for 640x480 accepted for 64x48 frames";
  } catch (const InputError& error) {
    EXPECT_THAT(error.what(), HasSubstr("the frames are 64x48 but the intrinsics are for 640x480"));
  }
  // A principal point more than 10 image sizes away from these frames' centre.
  options.intrinsics = vision::MakeIntrinsicsWithoutDistortion(60.0, 60.0, 5000.0, 24.0);
  CameraNode far(lcm, OpenImageFiles("frames", WriteFrames(1)), options);
  EXPECT_THROW(far.Run(stop), InputError);
}

TEST_F(CameraNodeTest, OptionsOutOfRangeAreRefused) {
  lcm::LCM lcm("memq://");
  CameraNodeOptions options;
  options.rate_hz = -1.0;
  EXPECT_THROW(CameraNode(lcm, OpenImageFiles("frames", WriteFrames(1)), options), InputError);
  options = {};
  options.subscriber_wait_s = 0.0;
  EXPECT_THROW(CameraNode(lcm, OpenImageFiles("frames", WriteFrames(1)), options), InputError);
  EXPECT_THROW(CameraNode(lcm, nullptr, CameraNodeOptions{}), InputError);
}

}  // namespace
}  // namespace eyeloop::camera
