#include "vision/gray_image.h"

#include "core/input_error.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <fstream>

namespace eyeloop::vision {

GrayImage ReadGrayImage(const std::string& path) {
  if (!std::ifstream(path, std::ios::binary).good()) {
    throw InputError(path + ": cannot open the image file");
  }
  cv::Mat mat;
  try {
    mat = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& error) {
    throw InputError(path + ": not a readable image (" + error.msg + ")");
  }
  if (mat.empty()) throw InputError(path + ": not a readable image");
  GrayImage image;
  image.width = mat.cols;
  image.height = mat.rows;
  image.name = path;
  image.pixels.resize(static_cast<size_t>(mat.cols) * static_cast<size_t>(mat.rows));
  for (int row = 0; row < mat.rows; ++row) {
    const std::uint8_t* source = mat.ptr<std::uint8_t>(row);
    std::copy(source, source + mat.cols, image.pixels.begin() + static_cast<long>(row) * mat.cols);
  }
  return image;
}

void ValidateGrayImage(const GrayImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<size_t>(image.width) * static_cast<size_t>(image.height)) {
    throw InputError(image.name + ": image of " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + " pixels has " +
                     std::to_string(image.pixels.size()) + " bytes");
  }
}

void WriteGrayImage(const std::string& path, const GrayImage& image) {
  ValidateGrayImage(image);
  const cv::Mat mat(image.height, image.width, CV_8UC1,
                    const_cast<std::uint8_t*>(image.pixels.data()));
  bool written = false;
  try {
    written = cv::imwrite(path, mat);
  } catch (const cv::Exception& error) {
    throw InputError(path + ": cannot write the image (" + error.msg + ")");
  }
  if (!written) throw InputError(path + ": cannot write the image");
}

}  // namespace eyeloop::vision
