// The order of `eyeloop autocalibrate`'s images: a shell expands image-*.png as image-0.png,
// image-1.png, image-10.png, image-11.png, image-2.png, ..., which pairs the images with the
// wrong robot poses. Names that carry the pose's index are put in the index's order.
#pragma once

#include <string>
#include <vector>

namespace eyeloop::app {

/// `paths` in the order of the number each file name ends with (the last run of digits in the
/// name without its extension), when every name has one and they are distinct: image-2.png
/// before image-10.png. Otherwise `paths` unchanged (the order given is the order meant).
std::vector<std::string> OrderedByIndexInName(const std::vector<std::string>& paths);

}  // namespace eyeloop::app
