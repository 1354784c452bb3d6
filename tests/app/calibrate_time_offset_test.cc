// `eyeloop calibrate --estimate-time-offset`: the offset found from stations of a smooth
// trajectory, the hand-eye transform solved again there, the cases that search or solve nothing,
// and the JSON's time_offset object.
#include "app/calibrate_time_offset.h"

#include "calib/pipeline.h"
#include "core/rotation.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace eyeloop::app {
namespace {

using test::Pose;
using test::Rot;

// A smooth robot trajectory fMe(t): rotations about three axes and translations, with periods
// of 2-3.3 s (as tests/calib/time_offset_test.cc).
Eigen::Isometry3d TrajectoryfMe(double t) {
  const Eigen::Vector3d angles(0.3 * std::sin(2.0 * M_PI * t / 2.0),
                               0.3 * std::sin(2.0 * M_PI * t / 2.6 + 1.0),
                               0.4 * std::sin(2.0 * M_PI * t / 3.3 + 2.0));
  const Eigen::Vector3d position(0.5 + 0.1 * std::sin(2.0 * M_PI * t / 2.9),
                                 0.1 * std::cos(2.0 * M_PI * t / 2.3), 0.4);
  return Pose(Rot(M_PI, {1, 0, 0}) * RotationExp(angles), position);
}

const Eigen::Isometry3d kTrueeMc = Pose(Rot(1.4, {0.1, 0.2, 1.0}), {0.046, -0.021, 0.09});
const Eigen::Isometry3d kfMo = Pose(Eigen::Matrix3d::Identity(), {0.6, 0.0, -0.1});

// Images at 30 Hz for 4 s whose camera poses are those of the robot `late_s` after their stamp
// (the camera stamps `late_s` early); stations_at(d) takes the robot poses at stamp + d, exactly.
calib::StationsAtOffset ImagesStampedEarlyBy(double late_s) {
  return [late_s](double offset_s) {
    std::vector<calib::Station> stations;
    for (int i = 0; i < 120; ++i) {
      const double t = i / 30.0;
      const Eigen::Isometry3d cMo =
          kTrueeMc.inverse() * TrajectoryfMe(t + late_s).inverse() * kfMo;
      stations.push_back({TrajectoryfMe(t + offset_s), cMo});
    }
    return stations;
  };
}

double RotationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

TEST(CalibrateTimeOffsetTest, TheOffsetFoundIsWhereTheStationsAreSolvedAgain) {
  const calib::StationsAtOffset stations_at = ImagesStampedEarlyBy(0.0123);
  int solves = 0;
  const HandEyeSolver solve = [&](const std::vector<calib::Station>& stations) {
    ++solves;
    return calib::Calibrate(stations);
  };
  const std::vector<calib::Station> at_applied = stations_at(0.0);
  const calib::HandEyeEstimate before = calib::Calibrate(at_applied);
  ASSERT_EQ(before.observability, calib::Observability::kFull);

  const TimeOffsetResolution resolution = ResolveAtEstimatedTimeOffset(
      stations_at, at_applied, before, solve, /*applied_s=*/0.005, /*range_s=*/0.1, false);
  ASSERT_TRUE(resolution.report.estimate.has_value());
  ASSERT_TRUE(resolution.report.estimate->determined) << resolution.report.estimate->message;
  EXPECT_NEAR(*resolution.report.estimate->offset_s, 0.0123, 2e-6);
  // The total is the applied offset plus the one found.
  EXPECT_NEAR(*resolution.report.total_s(), 0.0173, 2e-6);
  EXPECT_EQ(solves, 1);
  ASSERT_EQ(resolution.stations.size(), at_applied.size());
  EXPECT_TRUE(resolution.stations[5].fMe.isApprox(
      TrajectoryfMe(5 / 30.0 + *resolution.report.estimate->offset_s), 1e-12));
  // Solved again at the offset, eMc is the truth; at the applied offset it was not.
  EXPECT_LT(RotationError(resolution.estimate.eMc, kTrueeMc), 1e-5);
  EXPECT_LT((resolution.estimate.eMc.translation() - kTrueeMc.translation()).norm(), 1e-5);
  EXPECT_GT((before.eMc.translation() - kTrueeMc.translation()).norm(), 1e-4);
}

TEST(CalibrateTimeOffsetTest, WithoutAFullVerdictNothingIsSearchedOrSolved) {
  int calls = 0;
  const calib::StationsAtOffset stations_at = [&](double) {
    ++calls;
    return std::vector<calib::Station>();
  };
  const HandEyeSolver solve = [&](const std::vector<calib::Station>&) {
    ++calls;
    return calib::HandEyeEstimate();
  };
  calib::HandEyeEstimate rotation_only;
  rotation_only.observability = calib::Observability::kRotationOnly;
  rotation_only.eMc.translation() << 1.0, 2.0, 3.0;
  const std::vector<calib::Station> stations(4);
  const TimeOffsetResolution resolution =
      ResolveAtEstimatedTimeOffset(stations_at, stations, rotation_only, solve, 0.25, 0.1, false);
  EXPECT_EQ(calls, 0);
  ASSERT_TRUE(resolution.report.estimate.has_value());
  EXPECT_FALSE(resolution.report.estimate->determined);
  EXPECT_DOUBLE_EQ(resolution.report.estimate->range_s, 0.1);
  EXPECT_NE(resolution.report.estimate->message.find("the verdict there is rotation_only"),
            std::string::npos)
      << resolution.report.estimate->message;
  EXPECT_FALSE(resolution.report.total_s().has_value());
  EXPECT_DOUBLE_EQ(resolution.report.applied_s, 0.25);
  EXPECT_EQ(resolution.stations.size(), 4u);
  EXPECT_EQ(resolution.estimate.observability, calib::Observability::kRotationOnly);
  EXPECT_DOUBLE_EQ(resolution.estimate.eMc.translation().z(), 3.0);
}

TEST(CalibrateTimeOffsetTest, AnUndeterminedOffsetKeepsTheStationsAndTheEstimate) {
  // The camera stamps 0.08 s early, beyond the +-0.04 s searched: the best fit is at the edge of
  // the range, which is not reported as found.
  const calib::StationsAtOffset stations_at = ImagesStampedEarlyBy(0.08);
  int solves = 0;
  const HandEyeSolver solve = [&](const std::vector<calib::Station>& stations) {
    ++solves;
    return calib::Calibrate(stations);
  };
  const std::vector<calib::Station> at_applied = stations_at(0.0);
  const calib::HandEyeEstimate before = calib::Calibrate(at_applied);
  ASSERT_EQ(before.observability, calib::Observability::kFull);
  const TimeOffsetResolution resolution =
      ResolveAtEstimatedTimeOffset(stations_at, at_applied, before, solve, 0.0, 0.04, false);
  ASSERT_TRUE(resolution.report.estimate.has_value());
  EXPECT_FALSE(resolution.report.estimate->determined);
  EXPECT_EQ(solves, 0);
  EXPECT_TRUE(resolution.estimate.eMc.isApprox(before.eMc, 0.0));
  EXPECT_TRUE(resolution.stations[7].fMe.isApprox(at_applied[7].fMe, 0.0));
}

TEST(CalibrateTimeOffsetTest, JsonSaysWhatWasAskedAndFound) {
  TimeOffsetReport report;
  report.applied_s = 0.01;
  nlohmann::ordered_json json = TimeOffsetToJson(report);
  EXPECT_EQ(json["applied_s"], 0.01);
  EXPECT_EQ(json["estimated"], false);
  EXPECT_FALSE(json.contains("offset_s"));
  EXPECT_TRUE(json.contains("sign"));

  calib::TimeOffsetEstimate found;
  found.determined = true;
  found.offset_s = 0.002;
  found.sigma_s = 1e-4;
  found.range_s = 0.05;
  found.cost_decrease = 12.5;
  report.estimate = found;
  json = TimeOffsetToJson(report);
  EXPECT_EQ(json["estimated"], true);
  EXPECT_EQ(json["determined"], true);
  EXPECT_DOUBLE_EQ(json["offset_s"].get<double>(), 0.012);  // applied + found
  EXPECT_DOUBLE_EQ(json["sigma_s"].get<double>(), 1e-4);
  EXPECT_DOUBLE_EQ(json["search_range_s"].get<double>(), 0.05);

  calib::TimeOffsetEstimate flat;
  flat.message = "too flat";
  report.estimate = flat;
  json = TimeOffsetToJson(report);
  EXPECT_EQ(json["determined"], false);
  EXPECT_TRUE(json["offset_s"].is_null());
  EXPECT_TRUE(json["sigma_s"].is_null());
  EXPECT_EQ(json["message"], "too flat");
}

}  // namespace
}  // namespace eyeloop::app
