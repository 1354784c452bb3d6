// eyeloop camera: a real image source on LCM (camera/camera_node.h).
#include "app/command.h"
#include "app/image_order.h"
#include "app/intrinsics_option.h"
#include "app/lcm_connection.h"
#include "app/option_groups.h"
#include "app/option_parser.h"
#include "app/stop_signal.h"
#include "camera/camera_node.h"
#include "camera/frame_source.h"
#include "core/input_error.h"
#include "core/text.h"

#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace eyeloop::app {
namespace {

// Every option of the command, as typed.
struct CameraOptionText {
  std::string device, video, images, rate, size, exposure, intrinsics, camera_name, lcm_url,
      max_images = "0", wait = "1";
  bool quiet = false;
};

void AddCameraOptions(OptionParser& parser, CameraOptionText* text) {
  parser.AddOption("device", "PATH",
                   "a V4L2 device (/dev/video0), read with OpenCV's V4L2 backend at the "
                   "driver's rate",
                   &text->device);
  parser.AddOption("video", "FILE", "a video file, decoded with FFmpeg, replayed at its own rate",
                   &text->video);
  parser.AddOption("images", "PATTERN",
                   "image files: a folder, a glob in quotes ('dir/*.png') or one file, in the "
                   "order of the number that ends their names (else by name); without --rate "
                   "each is published once the servo has answered the one before (at most "
                   "--wait later)",
                   &text->images);
  parser.AddOption("rate", "HZ",
                   "replay --video or --images at HZ; with --device, the frame rate asked of "
                   "the driver",
                   &text->rate);
  parser.AddOption("size", "WxH", "--device: the frame size asked of the driver, e.g. 1280x720",
                   &text->size);
  parser.AddOption("exposure", "V",
                   "--device: manual exposure in the driver's units (V4L2 exposure_absolute, "
                   "100 us), if the driver allows; default automatic",
                   &text->exposure);
  AddIntrinsicsOption(parser, &text->intrinsics, "",
                      "none: no camera_info is published, and consumers cannot check their "
                      "model; their image size must be the frames'");
  AddCameraNameOption(parser, &text->camera_name);
  parser.AddOption("max-images", "N", "stop after publishing N images; 0: all (default)",
                   &text->max_images);
  parser.AddOption("wait", "S",
                   "--images without --rate: the longest wait for the servo's answer to an "
                   "image, s (default 1)",
                   &text->wait);
  AddLcmUrlOption(parser, &text->lcm_url);
  parser.AddFlag("quiet", "no progress lines (one a second), only the summary", &text->quiet);
}

struct CameraSettings {
  std::unique_ptr<camera::FrameSource> source;
  camera::CameraNodeOptions node;
  std::string intrinsics_description;
};

CameraSettings MakeCameraSettings(const CameraOptionText& text) {
  const int sources = !text.device.empty() + !text.video.empty() + !text.images.empty();
  if (sources != 1) {
    throw InputError("give one source: --device PATH, --video FILE or --images PATTERN");
  }
  if (text.device.empty() && (!text.size.empty() || !text.exposure.empty())) {
    throw InputError("--size and --exposure are for --device");
  }
  CameraSettings settings;
  const double rate =
      text.rate.empty() ? 0.0 : ParseNumberInRange("rate", text.rate, 0.0, 1000.0, "Hz");
  if (!text.rate.empty() && !(rate > 0.0)) throw InputError("--rate: must be > 0");
  settings.node.max_images =
      static_cast<long>(ParseInteger("max-images", text.max_images, 0, 1'000'000'000));
  settings.node.subscriber_wait_s = ParseNumberInRange("wait", text.wait, 0.001, 60.0, "s");
  if (!text.intrinsics.empty()) {
    vision::IntrinsicsSelection selection;
    selection.camera_name = text.camera_name;
    settings.node.intrinsics =
        ParseIntrinsicsOption(text.intrinsics, selection, &settings.intrinsics_description);
  }
  // Opened last: a device or file is opened only once the options are known good.
  if (!text.device.empty()) {
    camera::DeviceSettings device;
    if (!text.size.empty()) {
      std::tie(device.width, device.height) =
          ParseIntegerPair("size", text.size, "WIDTHxHEIGHT, e.g. 640x480", 16384);
    }
    device.rate_hz = rate;
    if (!text.exposure.empty()) {
      device.exposure = ParseNumberInRange("exposure", text.exposure, 1e-6, 1e9);
    }
    settings.source = camera::OpenDevice(text.device, device);
  } else if (!text.video.empty()) {
    settings.node.rate_hz = rate;
    settings.source = camera::OpenVideoFile(text.video, /*need_rate=*/rate == 0.0);
  } else {
    settings.node.rate_hz = rate;
    settings.source = camera::OpenImageFiles(
        text.images, OrderedByIndexInName(camera::ImageFilesOf(text.images)));
  }
  return settings;
}

std::string Rate(double hz) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f", hz);
  return text;
}

// "120 images, 30.0 Hz, 0 bad frames, 0 late, 0 dropped".
std::string Counts(const camera::CameraStatistics& statistics) {
  std::string line = std::to_string(statistics.published) + " images, " +
                     Rate(statistics.rate_hz()) + " Hz, " + std::to_string(statistics.bad_frames) +
                     " bad frames, " + std::to_string(statistics.late) + " late, " +
                     std::to_string(statistics.dropped) + " dropped";
  if (statistics.subscriber_timeouts > 0) {
    line += ", " + std::to_string(statistics.subscriber_timeouts) + " unanswered";
  }
  return line;
}

const char* EndText(camera::CameraNode::RunEnd end) {
  switch (end) {
    case camera::CameraNode::RunEnd::kEndOfSource:
      return "end of the source";
    case camera::CameraNode::RunEnd::kMaxImages:
      return "--max-images reached";
    case camera::CameraNode::RunEnd::kStopped:
      return "stopped";
    case camera::CameraNode::RunEnd::kLcmFailed:
      return "LCM failed";
  }
  return "";
}

}  // namespace

int RunCamera(const Arguments& arguments) {
  CameraOptionText text;
  OptionParser parser(
      "camera (--device PATH | --video FILE | --images PATTERN) [options]",
      "A real image source on LCM: publishes the frames of a V4L2 device, a video file or image\n"
      "files as 8-bit grey camera_image_t on EYELOOP_CAMERA_IMAGE (colour converted), stamped\n"
      "with their capture time (the driver's timestamp when it has one; a replayed file's when\n"
      "it is published), and --intrinsics as camera_info_t on EYELOOP_CAMERA_INFO with the\n"
      "first image and then once a second, so that the servo and calibrate --lcm-log can check\n"
      "that their model is the camera's. A frame that cannot be decoded, or of another size\n"
      "than the first, is not published: it is counted and named, and the node goes on. Prints\n"
      "its rate and counts once a second; SIGINT or SIGTERM stops it.");
  AddCameraOptions(parser, &text);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;
  CameraSettings settings = MakeCameraSettings(text);
  const std::unique_ptr<lcm::LCM> lcm = OpenLcm("camera", text.lcm_url, std::cerr);
  if (!lcm) return kExitFailure;
  camera::CameraNode node(*lcm, std::move(settings.source), settings.node);
  std::cout << "eyeloop camera: session " << node.session_id() << ", "
            << node.source().Description() << ", LCM '" << EffectiveLcmUrl(text.lcm_url) << "'\n"
            << "eyeloop camera: intrinsics "
            << (settings.intrinsics_description.empty() ? "none (no camera_info published)"
                                                        : settings.intrinsics_description)
            << std::endl;
  const std::atomic<bool>& stop = InstallStopSignalHandlers();
  const auto progress = [&](const camera::CameraStatistics& statistics) {
    if (!text.quiet) std::cout << "eyeloop camera: " << Counts(statistics) << std::endl;
  };
  const auto bad_frame = [](const std::string& problem) {
    std::cerr << "eyeloop camera: not published: " << problem << "\n";
  };
  const camera::CameraNode::RunEnd end = node.Run(stop, progress, bad_frame);
  const camera::CameraStatistics& statistics = node.statistics();
  std::cout << "eyeloop camera: " << EndText(end) << ": " << Counts(statistics) << "; "
            << statistics.infos_published << " camera_info";
  if (statistics.published > 0) {
    std::cout << ", " << statistics.width << "x" << statistics.height;
  }
  if (statistics.driver_stamps > 0) {
    std::cout << ", " << statistics.driver_stamps << " stamped by the driver";
  }
  std::cout << std::endl;
  if (end == camera::CameraNode::RunEnd::kLcmFailed) {
    std::cerr << "eyeloop camera: LCM failed: it cannot receive any more messages\n";
    return kExitFailure;
  }
  if (statistics.published == 0 && end == camera::CameraNode::RunEnd::kEndOfSource) {
    std::cerr << "eyeloop camera: " << node.source().Description()
              << ": no frame could be published\n";
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace eyeloop::app
