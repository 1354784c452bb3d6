// The servo's live view in an X window (ViSP's vpDisplayX): the camera image, the tag corners
// detected (green) and where the goal wants them (red), and the servo's state. Only when an X
// display is there ($DISPLAY set); off unless asked for (--display).
#pragma once

#include "vision/gray_image.h"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace eyeloop::app {

class LiveDisplay {
 public:
  /// Opens nothing yet: the window opens on the first Show, at the image's size.
  LiveDisplay();
  ~LiveDisplay();
  LiveDisplay(const LiveDisplay&) = delete;
  LiveDisplay& operator=(const LiveDisplay&) = delete;

  /// Whether an X display can be opened ($DISPLAY is set); when not, Show does nothing.
  static bool Available();

  /// Shows `image` with the detected corners, the desired corners (pixels) and a caption.
  void Show(const vision::GrayImage& image, const std::vector<Eigen::Vector2d>& detected_px,
            const std::vector<Eigen::Vector2d>& desired_px, const std::string& caption);

 private:
  struct Window;
  std::unique_ptr<Window> window_;
};

}  // namespace eyeloop::app
