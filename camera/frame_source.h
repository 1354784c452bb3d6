// Where a camera node's frames come from: a V4L2 device, a video file or a list of image files,
// each giving 8-bit grey frames (colour converted) with a capture time. OpenCV's videoio does the
// capture (its V4L2 backend for devices, FFmpeg for files) and imgcodecs the image files.
//
// Times: utime, microseconds since the Unix epoch (the wall clock), as every eyeloop message.
#pragma once

#include "vision/gray_image.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace eyeloop::camera {

/// What one read gave.
enum class ReadStatus {
  kFrame,     ///< a frame
  kBadFrame,  ///< this frame could not be decoded (ReadResult::problem says why); go on
  kEnd,       ///< no more frames (the end of a file or list, or a device that stopped)
};

struct ReadResult {
  ReadStatus status = ReadStatus::kEnd;
  vision::GrayImage image;  ///< kFrame: the frame, GRAY8, named after its file or its index
  /// kFrame from a live source: the capture time, from the driver's timestamp when it gives one
  /// (driver_stamp), else the time the frame was read; 0 from a file (the node stamps a replayed
  /// frame when it publishes it).
  std::int64_t capture_utime = 0;
  bool driver_stamp = false;
  std::string problem;  ///< kBadFrame, kEnd: why, naming the file or the frame
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame. A device blocks until the driver delivers one.
  virtual ReadResult Read() = 0;
  /// What is read, for progress lines: "/dev/video0 (V4L2, 640x480, 30 Hz)",
  /// "run.mkv (FFmpeg, 640x480, 30 Hz, 300 frames)", "dir/*.png (12 files)".
  virtual std::string Description() const = 0;
  /// The source's own frame rate, Hz: the device's, the file's; 0 when it has none (images).
  virtual double NominalRateHz() const = 0;
  /// True for a device: frames come at the driver's pace and are stamped when captured; false
  /// for files, which the node replays at a rate of its choosing.
  virtual bool Live() const = 0;
};

/// A V4L2 device's settings; 0 leaves the driver's own.
struct DeviceSettings {
  int width = 0;         ///< pixels
  int height = 0;        ///< pixels
  double rate_hz = 0.0;  ///< frames per second
  /// Manual exposure in the driver's units (V4L2's exposure_absolute: 100 us); 0: automatic.
  double exposure = 0.0;
};

/// Opens V4L2 device `path` (/dev/video0) with OpenCV's V4L2 backend and asks for `settings`;
/// what the driver grants is in Description().
/// A device that stops delivering ends the source (kEnd) after OpenCV's V4L2 wait (10 s).
/// @throws InputError naming the device: it does not exist, is not a character device, or
///         cannot be opened (busy, no permission, not a capture device).
std::unique_ptr<FrameSource> OpenDevice(const std::string& path, const DeviceSettings& settings);

/// Opens video file `path` with FFmpeg (through OpenCV).
/// @throws InputError naming the file: missing, not a video FFmpeg can decode, or stating no
///         frame rate in (0, 1000] Hz while `need_rate` is set.
std::unique_ptr<FrameSource> OpenVideoFile(const std::string& path, bool need_rate);

/// The image files `pattern` names, in name order: a folder (every file in it but hidden ones),
/// a glob ("dir/*.png", the wildcards * ? [...] in the file name part), or one file.
/// @throws InputError naming the pattern when the folder does not exist or nothing matches.
std::vector<std::string> ImageFilesOf(const std::string& pattern);

/// The frames of image files `paths` (not empty), in that order, `description` naming them
/// ("dir/*.png"). Each is read when its turn comes: a file that is not a readable image is a
/// kBadFrame.
std::unique_ptr<FrameSource> OpenImageFiles(const std::string& description,
                                            std::vector<std::string> paths);

}  // namespace eyeloop::camera
