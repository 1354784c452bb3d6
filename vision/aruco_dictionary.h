// OpenCV's predefined ArUco dictionaries (the aruco module of opencv_contrib), by name.
#pragma once

#include <string>
#include <vector>

namespace eyeloop::vision {

/// A predefined dictionary: its name as OpenCV spells it without the DICT_ prefix
/// ("5X5_100", "ARUCO_ORIGINAL", "APRILTAG_36h11"), OpenCV's id for it, and its size.
struct ArucoDictionary {
  std::string name;
  int opencv_id = 0;
  int markers = 0;
};

/// All of OpenCV 4.6's predefined dictionaries.
const std::vector<ArucoDictionary>& ArucoDictionaries();

/// The dictionary called `name`: with or without the DICT_ prefix, in any case
/// ("DICT_5X5_100", "5x5_100", "apriltag_36h11").
/// @throws InputError naming the dictionaries there are.
const ArucoDictionary& FindArucoDictionary(const std::string& name);

}  // namespace eyeloop::vision
