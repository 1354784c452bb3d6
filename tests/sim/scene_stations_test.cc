#include "sim/scene_stations.h"

#include "core/rotation.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace eyeloop::sim {
namespace {

using test::PosesNear;
using test::ThrowsInputErrorMentioning;

SceneStationOptions Options(std::uint32_t seed) {
  SceneStationOptions options;
  options.seed = seed;
  return options;
}

// The camera centre of station i in the scene frame w, metres.
Eigen::Vector3d CameraCentre(const SceneStations& stations, int i) {
  return stations.cMw[i].inverse().translation();
}

// The largest rotation angle (rad) of a camera from the first station's orientation.
double LargestTurnFromFirst(const SceneStations& stations) {
  double largest = 0.0;
  for (size_t i = 1; i < stations.cMw.size(); ++i) {
    largest = std::max(largest, eyeloop::RotationAngle(stations.cMw[0].linear() *
                                                       stations.cMw[i].linear().transpose()));
  }
  return largest;
}

TEST(SceneStationsTest, EveryModeKeepsTheTruthChain) {
  for (const bool pure_rotations : {false, true}) {
    for (const bool dominant_axis : {false, true}) {
      for (const double motion_scale : {1.0, 0.1}) {
        SceneStationOptions options = Options(3);
        options.pure_rotations = pure_rotations;
        options.dominant_axis = dominant_axis;
        options.motion_scale = motion_scale;
        const SceneStations stations = SimulateSceneStations(options);
        ASSERT_EQ(stations.fMe.size(), 12u);
        for (size_t i = 0; i < stations.fMe.size(); ++i) {
          EXPECT_TRUE(PosesNear(stations.fMe[i] * stations.eMc * stations.cMw[i], stations.fMw,
                                1e-12, 1e-12))
              << "station " << i;
        }
      }
    }
  }
}

// Exactly one axis: every camera orientation is the first one turned about x of w, and every
// camera centre stays in the plane x = 0 of w (each motion's translation is perpendicular to
// its rotation axis).
TEST(SceneStationsTest, ASingleAxisTurnsEveryCameraAboutXOfTheScene) {
  SceneStationOptions options = Options(5);
  options.dominant_axis = true;
  options.off_axis_rad = 0.0;
  const SceneStations stations = SimulateSceneStations(options);
  for (size_t i = 1; i < stations.cMw.size(); ++i) {
    // wRc_i * inv(wRc_0): the turn from camera 0 to camera i, in w.
    const Eigen::Matrix3d turn = stations.cMw[i].linear().transpose() * stations.cMw[0].linear();
    const Eigen::Vector3d log = eyeloop::RotationLog(turn);
    EXPECT_LT(log.tail<2>().norm(), 1e-12) << "station " << i << ": " << log.transpose();
    EXPECT_NEAR(CameraCentre(stations, static_cast<int>(i)).x(), 0.0, 1e-12) << "station " << i;
  }
  EXPECT_GT(LargestTurnFromFirst(stations), 0.2);
}

// The other axes' spread is there, and bounded by off_axis_rad (tilt about y and roll each
// within it: the turn's y, z components within 2 off_axis_rad, the rotation about x excepted).
TEST(SceneStationsTest, ADominantAxisLeavesTheOtherAxesWithinTheirSpread) {
  SceneStationOptions options = Options(7);
  options.dominant_axis = true;
  options.off_axis_rad = 0.02;
  const SceneStations stations = SimulateSceneStations(options);
  double largest_off_axis = 0.0;
  for (size_t i = 0; i < stations.cMw.size(); ++i) {
    const double x = CameraCentre(stations, static_cast<int>(i)).x();
    largest_off_axis = std::max(largest_off_axis, std::abs(x));
    // A tilt about y of at most off_axis_rad moves the centre along x by at most d sin(it).
    EXPECT_LE(std::abs(x), 1.1 * options.viewing_distance_m * std::sin(options.off_axis_rad))
        << "station " << i;
  }
  EXPECT_GT(largest_off_axis, 1e-3);
}

TEST(SceneStationsTest, SmallMotionsScaleTheTurnsAndTheDistances) {
  const SceneStations normal = SimulateSceneStations(Options(9));
  SceneStationOptions options = Options(9);
  options.motion_scale = 0.1;
  const SceneStations small = SimulateSceneStations(options);
  // Same draws, scaled tilts and rolls: the turns shrink about tenfold.
  EXPECT_NEAR(LargestTurnFromFirst(small), 0.1 * LargestTurnFromFirst(normal),
              0.01 * LargestTurnFromFirst(normal));
  for (size_t i = 0; i < small.cMw.size(); ++i) {
    const double distance = CameraCentre(small, static_cast<int>(i)).norm();
    EXPECT_NEAR(distance, options.viewing_distance_m, 0.01 * options.viewing_distance_m + 1e-12)
        << "station " << i;
  }
}

TEST(SceneStationsTest, OutOfRangeOptionsAreNamed) {
  SceneStationOptions options = Options(1);
  options.off_axis_rad = -0.1;
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { SimulateSceneStations(options); }, "off_axis_rad"));
  options = Options(1);
  options.motion_scale = 0.0;
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { SimulateSceneStations(options); }, "motion_scale"));
  options.motion_scale = 1.5;
  EXPECT_TRUE(ThrowsInputErrorMentioning([&] { SimulateSceneStations(options); }, "motion_scale"));
}

}  // namespace
}  // namespace eyeloop::sim
