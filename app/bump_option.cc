#include "app/bump_option.h"

#include "app/option_parser.h"
#include "core/input_error.h"
#include "core/text.h"
#include "core/units.h"

#include <cmath>

namespace eyeloop::app {
namespace {

// A knock on the camera beyond these is a typing error: a bump later than about 115 days, or a
// camera moved by more than a metre on its mount.
constexpr double kMaxBumpTimeS = 1e7;
constexpr double kMaxBumpMillimetres = 1000.0;

}  // namespace

std::vector<sim::CameraBump> ParseCameraBumps(const std::string& text, std::uint32_t seed) {
  std::vector<sim::CameraBump> bumps;
  for (const std::string_view item_view : Split(text, ';')) {
    const std::string item(item_view);
    const int index = static_cast<int>(bumps.size());
    const std::string where =
        "--bump-camera: bump " + std::to_string(index + 1) + " " + Quote(item) + ": ";
    std::vector<double> numbers;
    for (const std::string_view field : Split(item, ',')) {
      numbers.push_back(ParseNumber("bump-camera", std::string(field)));
    }
    if (!(numbers[0] >= 0.0)) throw InputError(where + "T_S must be >= 0");
    if (!(numbers[0] <= kMaxBumpTimeS)) {
      throw InputError(where + "T_S must be at most " + ShortNumber(kMaxBumpTimeS) + " s");
    }
    sim::CameraBump bump;
    if (numbers.size() == 2 || numbers.size() == 3) {
      const double degrees = numbers[1], millimetres = numbers.size() == 3 ? numbers[2] : 0.0;
      if (!(degrees >= 0.0 && degrees <= 180.0)) {
        throw InputError(where + "DEG must be in [0, 180]");
      }
      if (!(millimetres >= 0.0 && millimetres <= kMaxBumpMillimetres)) {
        throw InputError(where + "MM must be in [0, " + ShortNumber(kMaxBumpMillimetres) + "]");
      }
      bump = sim::RandomCameraBump(numbers[0], degrees * kDegree, millimetres * 1e-3, seed, index);
    } else if (numbers.size() == 7) {
      bump.time_s = numbers[0];
      bump.rotation_e = kDegree * Eigen::Vector3d(numbers[1], numbers[2], numbers[3]);
      bump.translation_e = 1e-3 * Eigen::Vector3d(numbers[4], numbers[5], numbers[6]);
      if (!(bump.rotation_e.norm() <= M_PI)) {
        throw InputError(where + "the rotation RX,RY,RZ must be at most 180 degrees");
      }
      if (!(bump.translation_e.norm() <= 1e-3 * kMaxBumpMillimetres)) {
        throw InputError(where + "the move TX,TY,TZ must be at most " +
                         ShortNumber(kMaxBumpMillimetres) + " mm");
      }
    } else {
      throw InputError(where +
                       "expected T_S,DEG[,MM] or T_S,RX,RY,RZ,TX,TY,TZ (2, 3 or 7 "
                       "comma-separated numbers), got " +
                       std::to_string(numbers.size()));
    }
    if (!bumps.empty() && bump.time_s < bumps.back().time_s) {
      throw InputError(where + "T_S is before the previous bump's: list the bumps in time order");
    }
    bumps.push_back(bump);
  }
  return bumps;
}

}  // namespace eyeloop::app
