// A test fixture with a fixed true eMc and fMo and exact stations at seeded random robot poses.
#pragma once

#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace eyeloop::test {

class StationFixture : public ::testing::Test {
 protected:
  StationFixture(std::uint32_t seed, const Eigen::Isometry3d& eMc, const Eigen::Isometry3d& fMo)
      : rng_(seed), eMc_(eMc), fMo_(fMo) {}

  /// `count` exact stations at robot poses rotated up to 1 rad and moved up to 0.5 m.
  std::vector<calib::Station> RandomStations(int count) {
    std::vector<Eigen::Isometry3d> fMe;
    for (int i = 0; i < count; ++i) fMe.push_back(RandomPose(rng_, 1.0, 0.5));
    return StationsFromRobotPoses(fMe, eMc_, fMo_);
  }

  std::mt19937 rng_;
  Eigen::Isometry3d eMc_, fMo_;
};

}  // namespace eyeloop::test
