#include "calib/change_detector.h"

#include "core/input_error.h"
#include "core/rotation.h"
#include "core/units.h"
#include "sim/station_simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <tuple>
#include <vector>

namespace eyeloop::calib {
namespace {

constexpr double kRate = 30.0;  // stations per second

// How the arm moves: a servo's smooth path of viewpoints around the target (amplitude 1: the
// excitation turns' size, about 15 deg; 0: standing still).
struct Path {
  double amplitude = 1.0;
  double period_s = 4.0;
};

Eigen::Isometry3d ViewAt(double t, const Path& path) {
  const double phase = 2.0 * M_PI * t / path.period_s;
  const double a = path.amplitude;
  return sim::CameraInTarget(0.25 * a * std::sin(phase), 0.2 * a * std::sin(0.7 * phase + 1.0),
                             0.3 * a * std::cos(0.5 * phase), 0.5 + 0.05 * a * std::sin(phase));
}

// Stations at 30 Hz along `path`, the camera on `eMc_at(t)`, with pose noise as the simulated
// AprilTag gives it (0.5 mm lateral, 1.5 mm depth, 1 mrad), times `noise` (a still camera sees
// nearly the same image, whose pose varies far less).
template <typename HandEyeAt>
std::vector<Station> Stations(int count, const Path& path, HandEyeAt eMc_at, std::uint32_t seed,
                              double noise = 1.0) {
  const Eigen::Isometry3d eMc0 = sim::DefaultHandEye(7);
  Eigen::Isometry3d fMo = Eigen::Isometry3d::Identity();
  fMo.translation() = Eigen::Vector3d(0.6, 0.1, 0.0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Station> stations;
  for (int i = 0; i < count; ++i) {
    const double t = i / kRate;
    // The robot follows the view on the nominal mount; the camera may sit elsewhere.
    const Eigen::Isometry3d fMe = fMo * ViewAt(t, path) * eMc0.inverse();
    Eigen::Isometry3d cMo = eMc_at(t).inverse() * fMe.inverse() * fMo;
    const Eigen::Vector3d n_t =
        noise * Eigen::Vector3d{5e-4 * normal(rng), 5e-4 * normal(rng), 1.5e-3 * normal(rng)};
    const Eigen::Vector3d n_R =
        noise * Eigen::Vector3d{1e-3 * normal(rng), 1e-3 * normal(rng), 1e-3 * normal(rng)};
    cMo.linear() = RotationExp(n_R) * cMo.linear();
    cMo.translation() += n_t;
    stations.push_back(Station{fMe, cMo});
  }
  return stations;
}

Eigen::Isometry3d Knocked(const Eigen::Isometry3d& eMc, double degrees, double mm,
                          std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d axis{normal(rng), normal(rng), normal(rng)};
  const Eigen::Vector3d shift{normal(rng), normal(rng), normal(rng)};
  Eigen::Isometry3d knocked = eMc;
  knocked.linear() = eMc.linear() * RotationExp(degrees * kDegree * axis.normalized());
  knocked.translation() += 1e-3 * mm * shift.normalized();
  return knocked;
}

struct Detections {
  std::vector<DetectedChange> changes;
};

Detections Detect(
    const std::vector<Station>& stations, const Eigen::Isometry3d& reference,
    const ChangeDetectorOptions& options = {},
    const Eigen::Matrix<double, 6, 1>& drift_rate = Eigen::Matrix<double, 6, 1>::Zero()) {
  ChangeDetector detector(options);
  Detections run;
  for (size_t i = 0; i < stations.size(); ++i) {
    if (std::optional<DetectedChange> change =
            detector.Add(stations[i], static_cast<std::int64_t>(i), static_cast<double>(i) / kRate,
                         reference, drift_rate)) {
      run.changes.push_back(*change);
    }
  }
  return run;
}

const Eigen::Isometry3d& Nominal() {
  static const Eigen::Isometry3d eMc = sim::DefaultHandEye(7);
  return eMc;
}

TEST(ChangeDetectorTest, FindsAKnockAtTheStationItHappened) {
  for (const double degrees : {1.0, 5.0}) {
    for (const Path path : {Path{1.0}, Path{0.2}, Path{0.0}}) {
      for (std::uint32_t seed = 1; seed <= 3; ++seed) {
        const int knock = 45;
        const Eigen::Isometry3d knocked =
            Knocked(Nominal(), degrees, degrees == 1.0 ? 3.0 : 20.0, seed);
        const std::vector<Station> stations = Stations(
            120, path, [&](double t) { return t * kRate < knock ? Nominal() : knocked; }, seed);
        // The detector starts from an eMc 10 deg / 50 mm off, as a servo without calibration.
        const Detections run = Detect(stations, Knocked(Nominal(), 10.0, 50.0, 99));
        ASSERT_EQ(run.changes.size(), 1u)
            << degrees << " deg, amplitude " << path.amplitude << ", seed " << seed;
        const DetectedChange& change = run.changes.front();
        EXPECT_NEAR(static_cast<double>(change.first_index), knock, 1.0);
        // Confirmed with the fewest stations after it, 8: 0.27 s at 30 Hz.
        EXPECT_EQ(change.stations_after, 8);
        EXPECT_NEAR(change.rotation_rad.norm() / kDegree, degrees, 0.3 * degrees);
      }
    }
  }
}

// Long runs, moving fast, slowly, or standing still; from the right eMc and from far off. One
// test per path and start, so that each stays short under the sanitizers (20 times slower).
class NoChangeWithoutAKnockTest : public ::testing::TestWithParam<std::tuple<Path, double>> {};

TEST_P(NoChangeWithoutAKnockTest, InThirtySecondsOfImages) {
  const auto [path, off_deg] = GetParam();
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const std::vector<Station> stations = Stations(
        900, path, [](double) { return Nominal(); }, seed);
    const Detections run = Detect(stations, Knocked(Nominal(), off_deg, 5.0 * off_deg, 99));
    EXPECT_TRUE(run.changes.empty())
        << "amplitude " << path.amplitude << ", " << off_deg << " deg off, seed " << seed
        << ": change at " << run.changes.front().first_index << ", ratio "
        << run.changes.front().likelihood_ratio;
  }
}

INSTANTIATE_TEST_SUITE_P(PathsAndStarts, NoChangeWithoutAKnockTest,
                         ::testing::Combine(::testing::Values(Path{1.0}, Path{1.5, 2.0}, Path{0.2},
                                                              Path{0.0}),
                                            ::testing::Values(0.0, 10.0)));

TEST(ChangeDetectorTest, ASlowDriftIsNoKnock) {
  // A mount creeping by 1 deg and 1 mm per minute, for a minute.
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, -1.0).normalized();
  const auto drifting = [&](double t) {
    Eigen::Isometry3d eMc = Nominal();
    eMc.linear() = eMc.linear() * RotationExp((t / 60.0) * kDegree * axis);
    eMc.translation() += 1e-3 * (t / 60.0) * axis;
    return eMc;
  };
  for (const Path path : {Path{1.0}, Path{0.0}}) {
    const Detections run = Detect(Stations(1800, path, drifting, 4), Nominal());
    EXPECT_TRUE(run.changes.empty()) << "amplitude " << path.amplitude;
  }
}

// A still camera's pose noise is low enough (here 0.06 of a moving one's) that a drift of a
// few degrees a minute moves it by many sigmas within the window. Given the mount's drift rate,
// a change no larger than the drift's turn over the window is the drift; a real knock on the
// drifting mount is still found.
TEST(ChangeDetectorTest, OnADriftingMountOnlyAKnockBeyondTheDriftCounts) {
  const double speed = 3.0 * kDegree / 60.0;
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, -1.0).normalized();
  const auto drifting = [&](double t) {
    Eigen::Isometry3d eMc = Nominal();
    eMc.linear() = eMc.linear() * RotationExp(speed * t * axis);
    return eMc;
  };
  // The same drift as calib's model has it: turning about eRc axis in the end-effector frame.
  Eigen::Matrix<double, 6, 1> rate = Eigen::Matrix<double, 6, 1>::Zero();
  rate.tail<3>() = speed * (Nominal().linear() * axis);
  EXPECT_TRUE(
      Detect(Stations(1800, Path{0.0}, drifting, 4, 0.06), Nominal(), {}, rate).changes.empty());
  // 0.03 deg at 5 s, 9 sigmas of this noise: a knock on a fixed mount, the drift on this one.
  const Eigen::Isometry3d small = Knocked(Eigen::Isometry3d::Identity(), 0.03, 0.0, 5);
  const std::vector<Station> nudged = Stations(
      300, Path{0.0}, [&](double t) { return t < 5.0 ? Nominal() : Nominal() * small; }, 4, 0.06);
  EXPECT_EQ(Detect(nudged, Nominal()).changes.size(), 1u);
  EXPECT_TRUE(Detect(nudged, Nominal(), {}, rate).changes.empty());
  const Eigen::Isometry3d knock = Knocked(Eigen::Isometry3d::Identity(), 1.0, 3.0, 5);
  const std::vector<Station> knocked = Stations(
      300, Path{0.0}, [&](double t) { return t < 5.0 ? drifting(t) : drifting(t) * knock; }, 4,
      0.06);
  const Detections run = Detect(knocked, Nominal(), {}, rate);
  ASSERT_EQ(run.changes.size(), 1u);
  EXPECT_NEAR(static_cast<double>(run.changes.front().first_index), 150.0, 1.0);
  // A knock that only shifts the camera, by 2 mm, is no turn at all, and is still found.
  const Eigen::Isometry3d shift = Knocked(Eigen::Isometry3d::Identity(), 0.0, 2.0, 6);
  const std::vector<Station> shifted = Stations(
      300, Path{0.0}, [&](double t) { return t < 5.0 ? drifting(t) : drifting(t) * shift; }, 4,
      0.06);
  EXPECT_EQ(Detect(shifted, Nominal(), {}, rate).changes.size(), 1u);
}

// Images whose robot poses are those of `lag_s` later (a camera clock behind the robot's, or a
// late frame), for an arm that stands still for 3 s and then moves off fast: from that moment
// every image's pose is off by the arm's motion over lag_s, the same offset while the velocity
// holds, a step at the start of the motion. It is no knock; a knock at that moment still is.
// While the twist stays constant the two are the same offset of eMc, told apart only by how
// well a lag explains the step (ChangeDetectorOptions::timing_explained_fraction). The detector
// errs towards the knock, since a missed knock leaves a wrong eMc in use: of 40 lagged runs
// (seeds 1-20, two lags), 5 are taken for a knock; every knock is found.
TEST(ChangeDetectorTest, ATimingErrorAtTheStartOfAFastMotionIsRarelyAKnockButAKnockThenIs) {
  Eigen::Isometry3d fMo = Eigen::Isometry3d::Identity();
  fMo.translation() = Eigen::Vector3d(0.6, 0.1, 0.0);
  const Eigen::Isometry3d fMe0 = fMo * ViewAt(0.0, Path{0.0}) * Nominal().inverse();
  Eigen::Matrix<double, 6, 1> twist;  // the flange's, end-effector frame: 0.1 m/s, 0.3 rad/s
  twist << 0.06, -0.05, 0.06, 0.2, 0.15, -0.15;
  const auto flange = [&](double t) {
    const double moving = std::max(0.0, t - 3.0);
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    motion.linear() = RotationExp(moving * twist.tail<3>());
    motion.translation() = moving * twist.head<3>();
    return fMe0 * motion;
  };
  int taken_for_knocks = 0;
  for (const double lag_s : {0.02, 0.04}) {
    for (std::uint32_t seed = 1; seed <= 20; ++seed) {
      std::mt19937 rng(seed);
      std::normal_distribution<double> normal(0.0, 1.0);
      std::vector<Station> stations;
      for (int i = 0; i < 150; ++i) {
        const double t = i / kRate;
        Eigen::Isometry3d cMo = Nominal().inverse() * flange(t - lag_s).inverse() * fMo;
        cMo.linear() = RotationExp(1e-3 * Eigen::Vector3d{normal(rng), normal(rng), normal(rng)}) *
                       cMo.linear();
        cMo.translation() +=
            Eigen::Vector3d{5e-4 * normal(rng), 5e-4 * normal(rng), 1.5e-3 * normal(rng)};
        stations.push_back(Station{flange(t), cMo});
      }
      taken_for_knocks += Detect(stations, Nominal()).changes.empty() ? 0 : 1;
    }
  }
  EXPECT_LE(taken_for_knocks, 8) << "of 40 lagged runs";
  // A real knock just as the motion starts, images on time, is still one.
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const Eigen::Isometry3d knocked = Knocked(Nominal(), 1.0, 3.0, seed);
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<Station> stations;
    for (int i = 0; i < 150; ++i) {
      const double t = i / kRate;
      const Eigen::Isometry3d& eMc = t < 3.0 ? Nominal() : knocked;
      Eigen::Isometry3d cMo = eMc.inverse() * flange(t).inverse() * fMo;
      cMo.linear() =
          RotationExp(1e-3 * Eigen::Vector3d{normal(rng), normal(rng), normal(rng)}) * cMo.linear();
      cMo.translation() +=
          Eigen::Vector3d{5e-4 * normal(rng), 5e-4 * normal(rng), 1.5e-3 * normal(rng)};
      stations.push_back(Station{flange(t), cMo});
    }
    const Detections run = Detect(stations, Nominal());
    ASSERT_EQ(run.changes.size(), 1u) << "seed " << seed;
    EXPECT_NEAR(static_cast<double>(run.changes.front().first_index), 90.0, 1.0);
  }
}

TEST(ChangeDetectorTest, TwoKnocksAFewSecondsApartAreBothFound) {
  const Eigen::Isometry3d first = Knocked(Nominal(), 3.0, 10.0, 5);
  const Eigen::Isometry3d second = Knocked(first, 2.0, 5.0, 6);
  const std::vector<Station> stations = Stations(
      200, Path{0.5}, [&](double t) { return t < 2.0   ? Nominal()
                                             : t < 3.0 ? first
                                                       : second; }, 8);
  const Detections run = Detect(stations, Nominal());
  ASSERT_EQ(run.changes.size(), 2u);
  EXPECT_NEAR(static_cast<double>(run.changes[0].first_index), 60.0, 1.0);
  EXPECT_NEAR(static_cast<double>(run.changes[1].first_index), 90.0, 1.0);
}

TEST(ChangeDetectorTest, AShortBurstOfWrongPosesIsNoKnock) {
  // Three images in a row whose pose is 10 deg off (a flip the tracker then corrects).
  std::vector<Station> stations = Stations(
      150, Path{0.5}, [](double) { return Nominal(); }, 9);
  for (int i = 70; i < 73; ++i) {
    stations[static_cast<size_t>(i)].cMo.linear() = RotationExp(Eigen::Vector3d(0.17, 0.0, 0.0)) *
                                                    stations[static_cast<size_t>(i)].cMo.linear();
  }
  EXPECT_TRUE(Detect(stations, Nominal()).changes.empty());
}

TEST(ChangeDetectorTest, RefusesOptionsOutOfRange) {
  ChangeDetectorOptions options;
  options.capacity = 10;  // below 6 + 8
  EXPECT_THROW(ChangeDetector{options}, InputError);
  options = {};
  options.min_likelihood_ratio = 0.0;
  EXPECT_THROW(ChangeDetector{options}, InputError);
  options = {};
  options.iterations = 0;
  EXPECT_THROW(ChangeDetector{options}, InputError);
}

}  // namespace
}  // namespace eyeloop::calib
