#include "app/live_display.h"

#include <visp3/core/vpDisplay.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/gui/vpDisplayX.h>

#include <algorithm>
#include <cstdlib>

namespace eyeloop::app {

struct LiveDisplay::Window {
  vpImage<unsigned char> image;
  vpDisplayX display;
};

LiveDisplay::LiveDisplay() = default;
LiveDisplay::~LiveDisplay() = default;

bool LiveDisplay::Available() {
  const char* display = std::getenv("DISPLAY");
  return display != nullptr && display[0] != '\0';
}

void LiveDisplay::Show(const vision::GrayImage& image,
                       const std::vector<Eigen::Vector2d>& detected_px,
                       const std::vector<Eigen::Vector2d>& desired_px, const std::string& caption) {
  if (!Available()) return;
  if (!window_) {
    window_ = std::make_unique<Window>();
    window_->image.resize(static_cast<unsigned>(image.height), static_cast<unsigned>(image.width));
    window_->display.init(window_->image, 0, 0, "eyeloop servo");
  }
  if (static_cast<int>(window_->image.getWidth()) != image.width ||
      static_cast<int>(window_->image.getHeight()) != image.height) {
    return;  // the stream changed size; the window keeps the first one
  }
  std::copy(image.pixels.begin(), image.pixels.end(), window_->image.bitmap);
  vpDisplay::display(window_->image);
  const auto cross = [&](const Eigen::Vector2d& uv, const vpColor& color) {
    vpDisplay::displayCross(window_->image, vpImagePoint(uv.y(), uv.x()), 12, color, 2);
  };
  for (const Eigen::Vector2d& uv : desired_px) cross(uv, vpColor::red);
  for (const Eigen::Vector2d& uv : detected_px) cross(uv, vpColor::green);
  vpDisplay::displayText(window_->image, 20, 20, caption, vpColor::yellow);
  vpDisplay::flush(window_->image);
}

}  // namespace eyeloop::app
