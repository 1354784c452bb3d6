// eyeloop camera (app/camera_command.cc, camera/): its refusals, what it publishes (read back
// from an LCM log written through LCM's file:// provider), and end to end over udpm:// in a
// private network namespace: the camera node replays a video (written here with
// cv::VideoWriter) or an image folder of the tag at the servo's goal, the servo consumes it
// against `eyeloop simrobot --no-images` and completes its mission; a camera whose stated
// intrinsics are not the servo's makes the servo refuse its images; the servo on a ChArUco board
// (--target-file) from a video of it.
#include "messages/camera_info_message.h"
#include "messages/channels.h"
#include "messages/validated_decode.h"
#include "recording/lcm_log_reader.h"
#include "sim/sim_robot.h"
#include "sim/target_camera.h"
#include "test_utilities/cli_fixture.h"
#include "test_utilities/private_network.h"
#include "test_utilities/servo_files.h"
#include "vision/aruco_textures.h"
#include "vision/gray_image.h"
#include "vision/synthetic_camera.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace eyeloop {
namespace {

constexpr char kIntrinsics[] = "600,600,320,240";  // the simulator's camera

// `count` renders of the tag at sim::NominalTagInCamera (noise seeds 1..count).
std::vector<vision::GrayImage> TagFrames(int count) {
  std::vector<vision::GrayImage> frames;
  for (int k = 0; k < count; ++k) {
    sim::TargetCameraOptions options;
    options.seed = static_cast<std::uint32_t>(k + 1);
    options.samples_per_pixel = 4;
    frames.push_back(sim::TargetCamera(options).Render(sim::NominalTagInCamera()));
  }
  return frames;
}

cv::Mat ToMat(const vision::GrayImage& image) {
  return cv::Mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()))
      .clone();
}

// A lossless colour video (FFV1 in Matroska) of `frames` repeated to `count` frames at `fps`.
void WriteVideo(const std::string& path, const std::vector<vision::GrayImage>& frames, int count,
                double fps) {
  cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), fps,
                         cv::Size(frames[0].width, frames[0].height), /*isColor=*/true);
  ASSERT_TRUE(writer.isOpened()) << "OpenCV's FFmpeg writer cannot write FFV1 to " << path;
  for (int k = 0; k < count; ++k) {
    cv::Mat colour;
    cv::cvtColor(ToMat(frames[static_cast<std::size_t>(k) % frames.size()]), colour,
                 cv::COLOR_GRAY2BGR);
    writer.write(colour);
  }
}

// What a log written through file:// holds on the camera's two channels.
struct Published {
  std::vector<eyeloop_msgs::camera_image_t> images;
  std::vector<eyeloop_msgs::camera_info_t> infos;
  long invalid = 0;
};

Published ReadLog(const std::string& path) {
  Published published;
  recording::LcmLogReader reader(path);
  while (const recording::LogEvent* event = reader.Next()) {
    if (event->channel == messages::kCameraImageChannel) {
      auto decoded = messages::DecodeValid<eyeloop_msgs::camera_image_t>(event->data.data(),
                                                                         event->data.size());
      decoded ? published.images.push_back(*decoded.message) : void(++published.invalid);
    } else if (event->channel == messages::kCameraInfoChannel) {
      auto decoded = messages::DecodeValid<eyeloop_msgs::camera_info_t>(event->data.data(),
                                                                        event->data.size());
      decoded ? published.infos.push_back(*decoded.message) : void(++published.invalid);
    }
  }
  return published;
}

class CameraCommandTest : public test::CliFixture {
 protected:
  std::string LogUrl(const std::string& name) const { return "file://" + Path(name) + "?mode=w"; }
};

TEST_F(CameraCommandTest, BadSourcesAndOptionsAreRefusedWithExitTwo) {
  std::ofstream(Path("garbage.mkv")) << "not a video at all\n";
  std::filesystem::create_directories(Path("empty"));
  struct Case {
    std::vector<std::string> arguments;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{}, "give one source"},
      {{"--video", Path("a.mkv"), "--images", Path("empty")}, "give one source"},
      {{"--video", Path("missing.mkv")}, "no such file"},
      {{"--video", Path("garbage.mkv")}, Path("garbage.mkv")},
      {{"--images", Path("empty")}, "no file matches"},
      {{"--images", Path("nowhere/*.png")}, "no folder"},
      {{"--images", Path("empty") + "/*.png"}, "no file matches"},
      {{"--device", "/dev/eyeloop-no-such-camera"}, "no such device"},
      {{"--device", Path("garbage.mkv")}, "not a character device"},
      {{"--video", Path("garbage.mkv"), "--size", "640x480"}, "for --device"},
      {{"--images", Path("empty"), "--rate", "0"}, "--rate"},
      {{"--images", Path("empty"), "--rate", "1e9"}, "--rate"},
      {{"--images", Path("empty"), "--intrinsics", "600,600"}, "--intrinsics"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> arguments = c.arguments;
    arguments.insert(arguments.end(), {"--lcm-url", LogUrl("out.lcm")});
    const test::CommandResult result = Run("camera", arguments);
    EXPECT_EQ(result.exit_code, 2) << c.message << "\n" << result.err;
    EXPECT_NE(result.err.find(c.message), std::string::npos) << result.err;
  }
}

TEST_F(CameraCommandTest, AnImageFolderIsPublishedInIndexOrderSkippingTheBadFiles) {
  const std::vector<vision::GrayImage> frames = TagFrames(3);
  std::filesystem::create_directories(Path("images"));
  // Names whose shell order (1, 10, 2) is not their index order.
  vision::WriteGrayImage(Path("images/frame-1.png"), frames[0]);
  vision::WriteGrayImage(Path("images/frame-2.png"), frames[1]);
  vision::WriteGrayImage(Path("images/frame-10.png"), frames[2]);
  std::ofstream(Path("images/frame-3.png")) << "not a png\n";
  vision::GrayImage small = frames[0];
  small.width = 320;
  small.height = 240;
  small.pixels.resize(320 * 240);
  vision::WriteGrayImage(Path("images/frame-4.png"), small);
  const test::CommandResult result =
      Run("camera", {"--images", Path("images"), "--rate", "100", "--intrinsics", kIntrinsics,
                     "--lcm-url", LogUrl("out.lcm")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_NE(result.err.find("frame-3.png"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("320x240, but this session's images are 640x480"), std::string::npos)
      << result.err;
  EXPECT_NE(result.out.find("3 images"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("2 bad frames"), std::string::npos) << result.out;

  const Published published = ReadLog(Path("out.lcm"));
  EXPECT_EQ(published.invalid, 0);
  ASSERT_EQ(published.images.size(), 3u);
  ASSERT_GE(published.infos.size(), 1u);
  const std::vector<vision::GrayImage> expected = {frames[0], frames[1], frames[2]};
  for (std::size_t k = 0; k < 3; ++k) {
    const eyeloop_msgs::camera_image_t& image = published.images[k];
    EXPECT_EQ(image.seq, static_cast<std::int64_t>(k + 1));
    EXPECT_EQ(image.session_id, published.infos[0].session_id);
    EXPECT_EQ(image.pixel_format, eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8);
    EXPECT_TRUE(std::equal(image.data.begin(), image.data.end(), expected[k].pixels.begin()))
        << "image " << k + 1 << " is not frame " << k + 1 << " (index order)";
    if (k > 0) {
      EXPECT_GT(image.utime, published.images[k - 1].utime);
    }
  }
  // The camera_info came first, with the intrinsics and the images' size.
  const vision::CameraIntrinsics stated = messages::IntrinsicsOfCameraInfo(published.infos[0]);
  EXPECT_EQ(stated.px, 600.0);
  EXPECT_EQ(stated.u0, 320.0);
  EXPECT_EQ(stated.image_width, 640u);
  EXPECT_EQ(stated.image_height, 480u);
  EXPECT_LE(published.infos[0].utime, published.images[0].utime);
}

TEST_F(CameraCommandTest, AColourVideoIsPublishedAsGreyAtItsOwnRate) {
  const std::vector<vision::GrayImage> frames = TagFrames(2);
  WriteVideo(Path("tag.mkv"), frames, 20, 25.0);
  if (HasFatalFailure()) return;
  const test::CommandResult result =
      Run("camera", {"--video", Path("tag.mkv"), "--lcm-url", LogUrl("out.lcm")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_NE(result.out.find("(FFmpeg, 640x480, 25 Hz, 20 frames)"), std::string::npos)
      << result.out;
  const Published published = ReadLog(Path("out.lcm"));
  ASSERT_EQ(published.images.size(), 20u);
  EXPECT_TRUE(published.infos.empty()) << "no --intrinsics, no camera_info";
  for (std::size_t k = 0; k < published.images.size(); ++k) {
    const std::vector<std::uint8_t>& want = frames[k % 2].pixels;
    // FFV1 is lossless; grey -> BGR -> grey gives the grey back.
    EXPECT_TRUE(
        std::equal(published.images[k].data.begin(), published.images[k].data.end(), want.begin()))
        << "frame " << k + 1;
  }
  // Paced at the file's 25 Hz: 19 periods between the first stamp and the last.
  const double span_s =
      1e-6 * static_cast<double>(published.images.back().utime - published.images.front().utime);
  EXPECT_NEAR(span_s, 19.0 / 25.0, 0.1);
}

TEST_F(CameraCommandTest, IntrinsicsForAnotherImageSizeAreRefused) {
  const std::vector<vision::GrayImage> frames = TagFrames(1);
  vision::WriteGrayImage(Path("frame.png"), frames[0]);
  std::ofstream(Path("camera.yaml")) << "image_width: 1280\nimage_height: 720\n"
                                        "camera_name: cam\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                                        "  data: [900, 0, 640, 0, 900, 360, 0, 0, 1]\n"
                                        "distortion_model: plumb_bob\ndistortion_coefficients:\n"
                                        "  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n";
  const test::CommandResult result =
      Run("camera", {"--images", Path("frame.png"), "--intrinsics", Path("camera.yaml"),
                     "--lcm-url", LogUrl("out.lcm")});
  EXPECT_EQ(result.exit_code, 2) << result.out << result.err;
  EXPECT_NE(result.err.find("the frames are 640x480 but the intrinsics are for 1280x720"),
            std::string::npos)
      << result.err;
}

TEST_F(CameraCommandTest, AV4l2DeviceIsPublishedWhenThereIsOne) {
  std::string device;
  for (int k = 0; k < 8 && device.empty(); ++k) {
    const std::string path = "/dev/video" + std::to_string(k);
    if (std::filesystem::exists(path)) device = path;
  }
  if (device.empty())
    GTEST_SKIP() << "no /dev/video0..7 on this machine: the V4L2 path is untested here";
  const test::CommandResult result =
      Run("camera", {"--device", device, "--max-images", "5", "--lcm-url", LogUrl("out.lcm")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const Published published = ReadLog(Path("out.lcm"));
  EXPECT_EQ(published.images.size(), 5u);
}

// End to end over udpm://, in a private network namespace.
class CameraEndToEndTest : public test::CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    network_ = test::ProbePrivateNetwork();
    if (!network_.available()) GTEST_SKIP() << network_.unavailable_reason;
    test::WriteHandEye(Path("eMc.json"), sim::SimRobotOptions().eMc);
  }

  // The servo (to `goal`, by default the tag's pose in the frames; `servo_options` added), then
  // the arm, then `camera`; the servo's exit code in servo.rc, its report in servo.json.
  void RunScene(const std::string& camera, const std::string& servo_intrinsics,
                const Eigen::Isometry3d& goal = sim::NominalTagInCamera(),
                const std::string& servo_options = "") {
    std::ofstream script(Path("scene.sh"));
    script << "set -u\ncd " << test::ShellQuote(directory_.string()) << "\n"
           << "EYELOOP=" << test::ShellQuote(std::string(EYELOOP_BINARY_DIR) + "/bin/eyeloop")
           << "\nURL=" << test::ShellQuote(test::kPrivateLcmUrl) << "\n"
           << "trap 'kill -KILL $(jobs -p) 2>/dev/null' EXIT\n"
           << "stdbuf -oL \"$EYELOOP\" servo --eMc eMc.json --goal " << test::PoseText(goal)
           << " --intrinsics " << servo_intrinsics << " " << servo_options
           << " --lcm-url \"$URL\" --timeout 60 --report servo.json >servo.out 2>&1 & servo=$!\n"
           << "for i in $(seq 600); do grep -q '^eyeloop servo: session' servo.out && break; "
              "sleep 0.05; done\n"
           << "\"$EYELOOP\" simrobot --no-images --lcm-url \"$URL\" >robot.out 2>&1 & robot=$!\n"
           << "sleep 0.5\n"
           << "\"$EYELOOP\" camera " << camera << " --lcm-url \"$URL\" >camera.out 2>&1 & "
           << "camera=$!\n"
           << "wait $servo; echo $? >servo.rc\n"
           << "kill -INT $camera $robot; wait $camera $robot\n";
    script.close();
    ASSERT_EQ(test::RunInPrivateNetwork(network_, Path("scene.sh"), Path("scene.out")), 0)
        << test::ReadTextFile(Path("scene.out"));
  }

  int ServoExitCode() const {
    int code = -1;
    std::ifstream(Path("servo.rc")) >> code;
    return code;
  }
  nlohmann::json ServoReport() const {
    std::ifstream file(Path("servo.json"));
    return file ? nlohmann::json::parse(file) : nlohmann::json::object();
  }
  std::string Outputs() const {
    std::string text;
    for (const char* name : {"servo", "robot", "camera"}) {
      text += std::string("--- ") + name + ".out:\n" +
              test::ReadTextFile(Path(std::string(name) + ".out"));
    }
    return text;
  }

  test::PrivateNetwork network_;
};

TEST_F(CameraEndToEndTest, TheServoCompletesItsMissionOnAVideoFromTheCameraNode) {
  WriteVideo(Path("tag.mkv"), TagFrames(4), 300, 30.0);
  if (HasFatalFailure()) return;
  RunScene("--video tag.mkv --intrinsics " + std::string(kIntrinsics), kIntrinsics);
  if (HasFatalFailure()) return;
  ASSERT_EQ(ServoExitCode(), 0) << Outputs();
  const nlohmann::json report = ServoReport();
  EXPECT_EQ(report.value("result", ""), "mission_complete") << Outputs();
  EXPECT_EQ(report.value("camera_intrinsics", ""), "confirmed") << Outputs();
  EXPECT_GE(report.value("detected", 0L), 10) << Outputs();
  EXPECT_EQ(report.value("not_detected", -1L), 0) << Outputs();
  EXPECT_EQ(report.value("malformed", -1L), 0) << Outputs();
}

TEST_F(CameraEndToEndTest, TheServoTakesAnImageFolderAsFastAsItAnswers) {
  std::filesystem::create_directories(Path("images"));
  const std::vector<vision::GrayImage> frames = TagFrames(4);
  for (int k = 0; k < 200; ++k) {
    vision::WriteGrayImage(Path("images/tag-" + std::to_string(k) + ".png"),
                           frames[static_cast<std::size_t>(k) % frames.size()]);
  }
  RunScene("--images images --intrinsics " + std::string(kIntrinsics), kIntrinsics);
  if (HasFatalFailure()) return;
  ASSERT_EQ(ServoExitCode(), 0) << Outputs();
  const nlohmann::json report = ServoReport();
  EXPECT_EQ(report.value("result", ""), "mission_complete") << Outputs();
  EXPECT_EQ(report.value("camera_intrinsics", ""), "confirmed") << Outputs();
  EXPECT_GE(report.value("detected", 0L), 10) << Outputs();
}

TEST_F(CameraEndToEndTest, TheServoRefusesACameraWhoseIntrinsicsAreNotItsOwn) {
  WriteVideo(Path("tag.mkv"), TagFrames(2), 150, 30.0);
  if (HasFatalFailure()) return;
  // The camera says 610 px; the servo was given 600 px: 6.7 px apart at the image's corners.
  RunScene("--video tag.mkv --intrinsics 610,610,320,240", kIntrinsics);
  if (HasFatalFailure()) return;
  EXPECT_EQ(ServoExitCode(), 2) << Outputs();
  const nlohmann::json report = ServoReport();
  EXPECT_EQ(report.value("result", ""), "camera_mismatch") << Outputs();
  EXPECT_EQ(report.value("camera_intrinsics", ""), "mismatch");
  EXPECT_EQ(report.value("commands", -1L), 0) << "no command from a camera it cannot trust";
  const std::string servo_out = test::ReadTextFile(Path("servo.out"));
  EXPECT_NE(servo_out.find("differ by up to"), std::string::npos) << servo_out;
}

// A ChArUco board seen 0.45 m ahead, its centre on the optical axis; the servo's goal is that
// pose of the board's frame (its top-left outer corner). Position-based from all its corners,
// and image-based on the four that span the view.
class BoardEndToEndTest : public CameraEndToEndTest,
                          public ::testing::WithParamInterface<const char*> {};

TEST_P(BoardEndToEndTest, TheServoCompletesItsMissionOnAChArUcoBoard) {
  const vision::CharucoOptions board = test::SevenByFiveCharuco();
  std::ofstream(Path("board.json"))
      << R"({"target": "charuco", "board": [7, 5], "square": 0.03, "marker": 0.022,)"
      << R"( "dictionary": "5X5_100"})"
      << "\n";
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  cMo.translation() =
      Eigen::Vector3d(0.0, 0.0, 0.45) -
      cMo.linear() * Eigen::Vector3d(3.5 * board.square_m, 2.5 * board.square_m, 0.0);
  std::mt19937 rng(1);
  std::vector<vision::GrayImage> frames;
  for (int k = 0; k < 3; ++k) {
    frames.push_back(test::RenderPlane(vision::MakeIntrinsicsWithoutDistortion(600, 600, 320, 240),
                                       640, 480, cMo, test::CharucoTexture(board), &rng, 2.0, 0.0,
                                       2));
  }
  WriteVideo(Path("board.mkv"), frames, 240, 30.0);
  if (HasFatalFailure()) return;
  RunScene("--video board.mkv --intrinsics " + std::string(kIntrinsics), kIntrinsics, cMo,
           // The three renders' poses differ by up to 0.4 mm and 0.2 degrees (rendering noise):
           // this test is about the target's path through the servo, not its precision.
           std::string("--target-file board.json --tolerance 1,0.5 --features ") + GetParam());
  if (HasFatalFailure()) return;
  ASSERT_EQ(ServoExitCode(), 0) << Outputs();
  const nlohmann::json report = ServoReport();
  EXPECT_EQ(report.value("result", ""), "mission_complete") << Outputs();
  EXPECT_GE(report.value("detected", 0L), 10) << Outputs();
  EXPECT_EQ(report.value("not_detected", -1L), 0) << Outputs();
}

INSTANTIATE_TEST_SUITE_P(Features, BoardEndToEndTest, ::testing::Values("pose", "points"));

}  // namespace
}  // namespace eyeloop
