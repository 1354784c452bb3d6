#include "vision/aruco_dictionary.h"

#include "core/input_error.h"

#include <opencv2/aruco/dictionary.hpp>

#include <algorithm>
#include <cctype>

namespace eyeloop::vision {
namespace {

std::string Upper(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return text;
}

}  // namespace

const std::vector<ArucoDictionary>& ArucoDictionaries() {
  using namespace cv::aruco;
  static const std::vector<ArucoDictionary> dictionaries = {
      {"4X4_50", DICT_4X4_50, 50},
      {"4X4_100", DICT_4X4_100, 100},
      {"4X4_250", DICT_4X4_250, 250},
      {"4X4_1000", DICT_4X4_1000, 1000},
      {"5X5_50", DICT_5X5_50, 50},
      {"5X5_100", DICT_5X5_100, 100},
      {"5X5_250", DICT_5X5_250, 250},
      {"5X5_1000", DICT_5X5_1000, 1000},
      {"6X6_50", DICT_6X6_50, 50},
      {"6X6_100", DICT_6X6_100, 100},
      {"6X6_250", DICT_6X6_250, 250},
      {"6X6_1000", DICT_6X6_1000, 1000},
      {"7X7_50", DICT_7X7_50, 50},
      {"7X7_100", DICT_7X7_100, 100},
      {"7X7_250", DICT_7X7_250, 250},
      {"7X7_1000", DICT_7X7_1000, 1000},
      {"ARUCO_ORIGINAL", DICT_ARUCO_ORIGINAL, 1024},
      {"APRILTAG_16h5", DICT_APRILTAG_16h5, 30},
      {"APRILTAG_25h9", DICT_APRILTAG_25h9, 35},
      {"APRILTAG_36h10", DICT_APRILTAG_36h10, 2320},
      {"APRILTAG_36h11", DICT_APRILTAG_36h11, 587},
  };
  return dictionaries;
}

const ArucoDictionary& FindArucoDictionary(const std::string& name) {
  std::string wanted = Upper(name);
  if (wanted.rfind("DICT_", 0) == 0) wanted = wanted.substr(5);
  for (const ArucoDictionary& dictionary : ArucoDictionaries()) {
    if (Upper(dictionary.name) == wanted) return dictionary;
  }
  std::string names;
  for (const ArucoDictionary& dictionary : ArucoDictionaries()) {
    names += (names.empty() ? "" : ", ") + dictionary.name;
  }
  throw InputError("unknown ArUco dictionary '" + name + "' (OpenCV's are " + names + ")");
}

}  // namespace eyeloop::vision
