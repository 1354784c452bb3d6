// The frame sources OpenCV's cv::VideoCapture reads: a V4L2 device and a video file.
#include "camera/frame_source.h"

#include "core/input_error.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>

#include <sys/stat.h>

namespace eyeloop::camera {
namespace {

std::int64_t WallUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::int64_t MonotonicUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4g", value);
  return text;
}

// A decoded frame (grey, BGR, BGRA; 8 or 16 bits) as 8-bit grey; false for another layout.
bool ToGray(const cv::Mat& frame, vision::GrayImage* image) {
  if (frame.empty() || frame.dims != 2) return false;
  cv::Mat gray;
  switch (frame.channels()) {
    case 1:
      gray = frame;
      break;
    case 3:
      cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(frame, gray, cv::COLOR_BGRA2GRAY);
      break;
    default:
      return false;
  }
  if (gray.depth() == CV_16U) {
    cv::Mat eight;
    gray.convertTo(eight, CV_8U, 1.0 / 256.0);
    gray = eight;
  } else if (gray.depth() != CV_8U) {
    return false;
  }
  image->width = gray.cols;
  image->height = gray.rows;
  image->pixels.resize(static_cast<std::size_t>(gray.cols) * gray.rows);
  for (int row = 0; row < gray.rows; ++row) {
    const std::uint8_t* line = gray.ptr<std::uint8_t>(row);
    std::copy(line, line + gray.cols,
              image->pixels.begin() + static_cast<std::ptrdiff_t>(row) * gray.cols);
  }
  return true;
}

class CaptureSource : public FrameSource {
 public:
  CaptureSource(cv::VideoCapture capture, std::string name, bool live)
      : capture_(std::move(capture)), name_(std::move(name)), live_(live) {
    const double rate = capture_.get(cv::CAP_PROP_FPS);
    rate_hz_ = (std::isfinite(rate) && rate > 0.0 && rate <= 1000.0) ? rate : 0.0;
    width_ = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH));
    height_ = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
    const double frames = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    // A crafted file may state any count: beyond 1e12 frames (a year at 30 kHz) it is no count.
    frame_count_ = (!live_ && std::isfinite(frames) && frames > 0.0 && frames < 1e12)
                       ? static_cast<long>(frames)
                       : 0;
  }

  ReadResult Read() override {
    ReadResult result;
    cv::Mat frame;
    // One bad packet in a file is skipped by FFmpeg itself; read() fails at the end or when the
    // device stops delivering.
    if (!capture_.read(frame)) {
      result.status = ReadStatus::kEnd;
      result.problem =
          live_ ? name_ + ": the device delivers no more frames"
                : name_ + ": end of the video after " + std::to_string(index_) + " frames";
      return result;
    }
    ++index_;
    const std::int64_t read_utime = WallUtime();
    if (!ToGray(frame, &result.image)) {
      result.status = ReadStatus::kBadFrame;
      result.problem = name_ + ": frame " + std::to_string(index_) + " has " +
                       std::to_string(frame.channels()) + " channels of depth " +
                       std::to_string(frame.depth()) + ", not a grey or colour image";
      return result;
    }
    result.status = ReadStatus::kFrame;
    result.image.name = name_ + " frame " + std::to_string(index_);
    if (live_) {
      result.capture_utime = read_utime;
      // V4L2 buffers are stamped on the monotonic clock (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC);
      // OpenCV's V4L2 backend gives that stamp as CAP_PROP_POS_MSEC. A stamp not within 1 s
      // before the read is of another clock, and not used.
      const double stamp_ms = capture_.get(cv::CAP_PROP_POS_MSEC);
      if (std::isfinite(stamp_ms) && stamp_ms > 0.0) {
        const std::int64_t age_us = MonotonicUtime() - std::llround(1e3 * stamp_ms);
        if (age_us >= 0 && age_us <= 1'000'000) {
          result.capture_utime = read_utime - age_us;
          result.driver_stamp = true;
        }
      }
    }
    return result;
  }

  std::string Description() const override {
    std::string text = name_ + " (" + (live_ ? "V4L2" : "FFmpeg") + ", " + std::to_string(width_) +
                       "x" + std::to_string(height_);
    text += rate_hz_ > 0.0 ? ", " + Number(rate_hz_) + " Hz" : ", no frame rate";
    if (frame_count_ > 0) text += ", " + std::to_string(frame_count_) + " frames";
    return text + ")";
  }
  double NominalRateHz() const override { return rate_hz_; }
  bool Live() const override { return live_; }

 private:
  cv::VideoCapture capture_;
  std::string name_;
  bool live_;
  double rate_hz_ = 0.0;
  int width_ = 0;
  int height_ = 0;
  long frame_count_ = 0;
  long index_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> OpenDevice(const std::string& path, const DeviceSettings& settings) {
  struct stat status {};
  if (::stat(path.c_str(), &status) != 0) {
    throw InputError("--device " + path + ": no such device");
  }
  if (!S_ISCHR(status.st_mode)) {
    throw InputError("--device " + path +
                     ": not a character device (a V4L2 device is /dev/videoN)");
  }
  cv::VideoCapture capture;
  // OpenCV's V4L2 backend logs its failures to stderr; the message below is the one that counts.
  if (!capture.open(path, cv::CAP_V4L2)) {
    throw InputError("--device " + path +
                     ": cannot open it (busy with another program, no permission, or not a "
                     "capture device)");
  }
  if (settings.width > 0 && settings.height > 0) {
    capture.set(cv::CAP_PROP_FRAME_WIDTH, settings.width);
    capture.set(cv::CAP_PROP_FRAME_HEIGHT, settings.height);
  }
  if (settings.rate_hz > 0.0) capture.set(cv::CAP_PROP_FPS, settings.rate_hz);
  if (settings.exposure > 0.0) {
    capture.set(cv::CAP_PROP_AUTO_EXPOSURE, 1);  // V4L2_EXPOSURE_MANUAL
    capture.set(cv::CAP_PROP_EXPOSURE, settings.exposure);
  }
  return std::make_unique<CaptureSource>(std::move(capture), path, /*live=*/true);
}

std::unique_ptr<FrameSource> OpenVideoFile(const std::string& path, bool need_rate) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw InputError("--video " + path + ": no such file");
  }
  cv::VideoCapture capture;
  if (!capture.open(path, cv::CAP_FFMPEG)) {
    throw InputError("--video " + path + ": not a video FFmpeg can decode");
  }
  if (!(capture.get(cv::CAP_PROP_FRAME_WIDTH) > 0.0 &&
        capture.get(cv::CAP_PROP_FRAME_HEIGHT) > 0.0)) {
    throw InputError("--video " + path + ": FFmpeg finds no video stream in it");
  }
  auto source = std::make_unique<CaptureSource>(std::move(capture), path, /*live=*/false);
  if (need_rate && source->NominalRateHz() <= 0.0) {
    throw InputError("--video " + path +
                     ": the file states no frame rate in (0, 1000] Hz; give --rate HZ");
  }
  return source;
}

}  // namespace eyeloop::camera
