// Random vectors drawn from a seeded engine in a fixed order, so that one seed gives the same
// numbers whichever compiler built eyeloop. C++ leaves unspecified the order in which a call's
// arguments are evaluated: gcc's build evaluates Eigen::Vector3d(d(rng), d(rng), d(rng)) right to
// left and clang's left to right, so the two builds drew different scenes, noise and test data
// from the same seed. Draw a vector with these, in separate statements, or in a braced
// initializer (which the standard evaluates left to right), never as several arguments of one
// call or operands of one operator.
#pragma once

#include <Eigen/Core>

namespace eyeloop {

/// (d(engine), d(engine)), x drawn first.
template <class Distribution, class Engine>
Eigen::Vector2d DrawVector2(Distribution& distribution, Engine& engine) {
  const double x = distribution(engine);
  const double y = distribution(engine);
  return Eigen::Vector2d(x, y);
}

/// (d(engine), d(engine), d(engine)), x drawn first, then y, then z.
template <class Distribution, class Engine>
Eigen::Vector3d DrawVector3(Distribution& distribution, Engine& engine) {
  const double x = distribution(engine);
  const double y = distribution(engine);
  const double z = distribution(engine);
  return Eigen::Vector3d(x, y, z);
}

}  // namespace eyeloop
