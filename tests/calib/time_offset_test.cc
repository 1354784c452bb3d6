// The time offset between camera and robot stamps: body twists and re-timing, the offset
// recovered from stations of a smooth trajectory (exact and noisy, its sigma checked against
// the spread over seeds), and the cases that determine nothing.
#include "calib/time_offset.h"

#include "calib/pipeline.h"
#include "core/input_error.h"
#include "core/rotation.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"
#include "test_utilities/smooth_trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace eyeloop::calib {
namespace {

using test::Pose;
using test::PosesNear;
using test::Rot;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct Scene {
  Eigen::Isometry3d eMc = Pose(Rot(1.4, {0.1, 0.2, 1.0}), {0.046, -0.021, 0.09});
  Eigen::Isometry3d fMo = Pose(Eigen::Matrix3d::Identity(), {0.6, 0.0, -0.1});
};

struct Noise {
  Eigen::Vector3d translation_m{0.0003, 0.0003, 0.001};  // depth noise 3x the lateral one
  double rotation_rad = 0.001;
};

// Images at 30 Hz over `duration_s`; the camera pose of image i is the one of the robot at
// t_i + offset_s, the station's fMe the one at t_i, its twist the screw motion between the
// robot poses at t_i -+ 10 ms.
std::vector<TimedStation> MakeStations(const Scene& scene, double offset_s, double duration_s,
                                       const Noise* noise, std::mt19937* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<TimedStation> stations;
  for (double t = 0.0; t < duration_s; t += 1.0 / 30.0) {
    TimedStation timed;
    timed.time_s = t;
    timed.station.fMe = test::SmoothTrajectoryfMe(t);
    timed.e_twist = BodyTwistBetween(test::SmoothTrajectoryfMe(t - 0.01),
                                     test::SmoothTrajectoryfMe(t + 0.01), 0.02);
    Eigen::Isometry3d cMo =
        scene.eMc.inverse() * test::SmoothTrajectoryfMe(t + offset_s).inverse() * scene.fMo;
    if (noise != nullptr) {
      const Eigen::Vector3d dt(normal(*rng), normal(*rng), normal(*rng));
      const Eigen::Vector3d dr(normal(*rng), normal(*rng), normal(*rng));
      cMo.translation() += noise->translation_m.cwiseProduct(dt);
      cMo.linear() = RotationExp(noise->rotation_rad * dr) * cMo.linear();
    }
    timed.station.cMo = cMo;
    stations.push_back(timed);
  }
  return stations;
}

// Exact re-timing: the robot poses of the trajectory itself at t_i + offset.
StationsAtOffset ExactlyRetimed(const std::vector<TimedStation>& stations) {
  return [stations](double offset_s) {
    std::vector<Station> retimed;
    for (const TimedStation& timed : stations) {
      retimed.push_back({test::SmoothTrajectoryfMe(timed.time_s + offset_s), timed.station.cMo});
    }
    return retimed;
  };
}

TEST(TimeOffsetTest, BodyTwistAndItsExponentialAreInverse) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d a = test::RandomPose(rng, 3.0, 1.0);
    const Eigen::Isometry3d b = a * test::RandomPose(rng, 2.5, 0.5);
    const double dt = 0.01 + 0.1 * trial;
    const Vector6d twist = BodyTwistBetween(a, b, dt);
    EXPECT_TRUE(PosesNear(MoveByBodyTwist(a, twist, dt), b, 1e-12, 1e-12)) << trial;
    EXPECT_TRUE(
        test::MatricesNear(BodyTwistBetween(a, MoveByBodyTwist(a, twist, dt), dt), twist, 1e-9));
    // Half the time goes half the way along the same screw; the twist is the body twist
    // (expressed in the moving frame): exp(dt twist) is applied on the right.
    const Eigen::Isometry3d half = MoveByBodyTwist(a, twist, 0.5 * dt);
    EXPECT_TRUE(PosesNear(MoveByBodyTwist(half, twist, 0.5 * dt), b, 1e-12, 1e-12));
  }
  // A pure translation along e's x for 2 s at 0.1 m/s moves by 0.2 m along the rotated x.
  const Eigen::Isometry3d fMe = Pose(Rot(M_PI / 2, {0, 0, 1}), {1, 2, 3});
  Vector6d v_x = Vector6d::Zero();
  v_x(0) = 0.1;
  EXPECT_TRUE(test::MatricesNear(MoveByBodyTwist(fMe, v_x, 2.0).translation(),
                                 Eigen::Vector3d(1.0, 2.2, 3.0), 1e-15));
}

TEST(TimeOffsetTest, RetimedMovesEveryRobotPoseAlongItsTwist) {
  const Scene scene;
  const std::vector<TimedStation> timed = MakeStations(scene, 0.0, 1.0, nullptr, nullptr);
  const std::vector<Station> retimed = Retimed(timed, 0.004);
  ASSERT_EQ(retimed.size(), timed.size());
  for (size_t i = 0; i < timed.size(); ++i) {
    // First order in the offset: the true pose 4 ms later within the twist's curvature error.
    EXPECT_TRUE(
        PosesNear(retimed[i].fMe, test::SmoothTrajectoryfMe(timed[i].time_s + 0.004), 3e-5, 1e-5));
    EXPECT_TRUE(test::MatricesNear(retimed[i].cMo.matrix(), timed[i].station.cMo.matrix(), 0.0));
  }
}

TEST(TimeOffsetTest, ExactStationsGiveTheOffset) {
  const Scene scene;
  for (const double offset : {-0.02, 0.0, 0.0123}) {
    const std::vector<TimedStation> stations = MakeStations(scene, offset, 4.0, nullptr, nullptr);
    const TimeOffsetEstimate exact = EstimateTimeOffset(ExactlyRetimed(stations), scene.eMc);
    ASSERT_TRUE(exact.determined) << offset << ": " << exact.message;
    EXPECT_NEAR(*exact.offset_s, offset, 2e-6) << offset;
    EXPECT_LT(*exact.sigma_s, 1e-6) << offset;
    EXPECT_GE(exact.cost_decrease, 0.0);
    EXPECT_TRUE(exact.message.empty()) << exact.message;
    EXPECT_GT(exact.evaluations, 41);
    // Along the twists: first order in the offset (measured: 0.025 ms at -20 ms).
    const TimeOffsetEstimate first_order = EstimateTimeOffset(stations, scene.eMc);
    ASSERT_TRUE(first_order.determined) << offset << ": " << first_order.message;
    EXPECT_NEAR(*first_order.offset_s, offset, 3e-4) << offset;
  }
}

// The offset over 20 seeds: each error within 4 sigma, and sigma matches the spread (the RMS of
// error / sigma near 1).
TEST(TimeOffsetTest, NoisyStationsGiveTheOffsetWithinItsSigma) {
  const Scene scene;
  const Noise noise;
  const double offset = -0.02;
  double sum_squared_z = 0.0, largest_sigma = 0.0;
  constexpr int kTrials = 20;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::mt19937 rng(100 + trial);
    const std::vector<TimedStation> stations = MakeStations(scene, offset, 4.0, &noise, &rng);
    const HandEyeEstimate at_zero = Calibrate(Retimed(stations, 0.0));
    ASSERT_EQ(at_zero.observability, Observability::kFull);
    const TimeOffsetEstimate estimate = EstimateTimeOffset(ExactlyRetimed(stations), at_zero.eMc);
    ASSERT_TRUE(estimate.determined) << trial << ": " << estimate.message;
    const double z = (*estimate.offset_s - offset) / *estimate.sigma_s;
    EXPECT_LT(std::abs(z), 4.0) << trial << ": offset " << *estimate.offset_s << " sigma "
                                << *estimate.sigma_s;
    sum_squared_z += z * z;
    largest_sigma = std::max(largest_sigma, *estimate.sigma_s);
    EXPECT_GT(estimate.cost_decrease, 100.0) << trial;  // 20 ms is many sigmas from 0
  }
  const double rms_z = std::sqrt(sum_squared_z / kTrials);
  EXPECT_GT(rms_z, 0.6);
  EXPECT_LT(rms_z, 1.5);
  EXPECT_LT(largest_sigma, 1e-3);
}

TEST(TimeOffsetTest, StationsWithoutMotionDetermineNoOffset) {
  // Stop and go: the robot stands still at each image (zero twist), at poses that determine eMc.
  const Scene scene;
  std::mt19937 rng(7);
  std::vector<TimedStation> stations;
  for (int i = 0; i < 20; ++i) {
    TimedStation timed;
    timed.time_s = i;
    timed.station.fMe =
        Pose(Eigen::Matrix3d::Identity(), {0.5, 0.0, 0.4}) * test::RandomPose(rng, 0.4, 0.1);
    timed.station.cMo = scene.eMc.inverse() * timed.station.fMe.inverse() * scene.fMo;
    stations.push_back(timed);
  }
  const TimeOffsetEstimate estimate = EstimateTimeOffset(stations, scene.eMc);
  EXPECT_FALSE(estimate.determined);
  EXPECT_FALSE(estimate.offset_s.has_value());
  EXPECT_FALSE(estimate.sigma_s.has_value());
  EXPECT_NE(estimate.message.find("does not move"), std::string::npos) << estimate.message;

  // Still, but with the twists that encoder noise makes (1e-5 rad of joint noise differentiated
  // over 20 ms: about 1e-3 rad/s, 1e-3 m/s) and camera noise: too little motion to bound the
  // offset within the range.
  std::normal_distribution<double> normal(0.0, 1.0);
  const Noise noise;
  for (TimedStation& timed : stations) {
    for (int j = 0; j < 6; ++j) timed.e_twist(j) = 1e-3 * normal(rng);
    timed.station.cMo.translation() +=
        noise.translation_m.cwiseProduct(Eigen::Vector3d{normal(rng), normal(rng), normal(rng)});
    timed.station.cMo.linear() =
        RotationExp(noise.rotation_rad * Eigen::Vector3d{normal(rng), normal(rng), normal(rng)}) *
        timed.station.cMo.linear();
  }
  const TimeOffsetEstimate jitter = EstimateTimeOffset(stations, scene.eMc);
  EXPECT_FALSE(jitter.determined) << jitter.offset_s.value_or(0.0) << " +- "
                                  << jitter.sigma_s.value_or(0.0);
  EXPECT_FALSE(jitter.offset_s.has_value());
  EXPECT_NE(jitter.message.find("sigma"), std::string::npos) << jitter.message;
}

TEST(TimeOffsetTest, OffsetBeyondTheRangeIsNotReportedAsFound) {
  const Scene scene;
  const std::vector<TimedStation> stations = MakeStations(scene, 0.15, 4.0, nullptr, nullptr);
  TimeOffsetOptions options;
  options.range_s = 0.1;
  const TimeOffsetEstimate estimate =
      EstimateTimeOffset(ExactlyRetimed(stations), scene.eMc, options);
  EXPECT_FALSE(estimate.determined);
  EXPECT_FALSE(estimate.offset_s.has_value());
  EXPECT_NE(estimate.message.find("edge of the range"), std::string::npos) << estimate.message;
  // A wider range finds it.
  options.range_s = 0.3;
  const TimeOffsetEstimate wider = EstimateTimeOffset(ExactlyRetimed(stations), scene.eMc, options);
  ASSERT_TRUE(wider.determined) << wider.message;
  EXPECT_NEAR(*wider.offset_s, 0.15, 2e-6);
}

TEST(TimeOffsetTest, EyeToHandStationsAreRetimedBeforeTheirInversion) {
  // The camera fixed at fMc, the target on the flange at eMo: cMo = inv(fMc) fMe(t + d) eMo.
  const Eigen::Isometry3d fMc = Pose(Rot(2.5, {1, 0.2, 0}), {0.6, 0.0, 1.2});
  const Eigen::Isometry3d eMo = Pose(Rot(0.2, {0, 1, 0}), {0.0, 0.0, 0.05});
  const double offset = 0.025;
  std::vector<TimedStation> stations;
  for (double t = 0.0; t < 4.0; t += 1.0 / 30.0) {
    TimedStation timed;
    timed.time_s = t;
    timed.station.fMe = test::SmoothTrajectoryfMe(t);
    timed.e_twist = BodyTwistBetween(test::SmoothTrajectoryfMe(t - 0.01),
                                     test::SmoothTrajectoryfMe(t + 0.01), 0.02);
    timed.station.cMo = fMc.inverse() * test::SmoothTrajectoryfMe(t + offset) * eMo;
    stations.push_back(timed);
  }
  TimeOffsetOptions options;
  options.eye_to_hand = true;
  const TimeOffsetEstimate estimate = EstimateTimeOffset(stations, fMc, options);
  ASSERT_TRUE(estimate.determined) << estimate.message;
  EXPECT_NEAR(*estimate.offset_s, offset, 3e-4);  // first order (measured: 0.23 ms)
}

TEST(TimeOffsetTest, BadOptionsThrow) {
  const Scene scene;
  const std::vector<TimedStation> stations = MakeStations(scene, 0.0, 1.0, nullptr, nullptr);
  TimeOffsetOptions options;
  options.range_s = 0.0;
  EXPECT_THROW(EstimateTimeOffset(stations, scene.eMc, options), InputError);
  options = {};
  options.grid_points = 3;
  EXPECT_THROW(EstimateTimeOffset(stations, scene.eMc, options), InputError);
  options = {};
  options.tolerance_s = -1.0;
  EXPECT_THROW(EstimateTimeOffset(stations, scene.eMc, options), InputError);
  // Too few stations is an answer, not an error.
  const std::vector<TimedStation> two(stations.begin(), stations.begin() + 2);
  EXPECT_FALSE(EstimateTimeOffset(two, scene.eMc).determined);
}

}  // namespace
}  // namespace eyeloop::calib
