// Calibration from two unsynchronized pose streams (app/calibrate_streams.h), on simulated
// streams of a known offset (5 to 200 ms, either sign), 50 Hz robot against 30 Hz camera, with
// gaps in both: the offset found within its 3 sigma (and 1 ms), eMc within 0.05 deg and 0.5 mm;
// eye-to-hand too; streams that do not overlap, or an offset beyond the range searched, refused.
#include "app/calibrate_streams.h"

#include "calib/pipeline.h"
#include "core/input_error.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"
#include "test_utilities/pose_streams.h"
#include "test_utilities/random_poses.h"
#include "test_utilities/test_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace eyeloop::app {
namespace {

using ::testing::HasSubstr;

class CalibrateStreamsTest : public ::testing::TestWithParam<double> {
 protected:
  StreamOptionText Write(const test::SimulatedStreams& streams) {
    StreamOptionText text;
    text.robot_path = (folder_ / "robot.csv").string();
    text.camera_path = (folder_ / "camera.csv").string();
    test::WriteStream(text.robot_path, streams.robot, false);   // ETH's layout
    test::WriteStream(text.camera_path, streams.camera, true);  // eyeloop's
    return text;
  }
  StreamCalibration Calibrate(const test::SimulatedStreams& streams, bool eye_to_hand,
                              double range_s = 1.0) {
    return CalibrateFromStreams(
        Write(streams), 0.0, range_s, eye_to_hand,
        [eye_to_hand](const std::vector<calib::Station>& stations) {
          return calib::Calibrate(eye_to_hand ? calib::ToEyeInHandForm(stations) : stations);
        });
  }
  std::filesystem::path folder_ = test::FreshTestFolder("eyeloop_streams");
  const Eigen::Isometry3d eMc_ = test::Pose(test::Rot(1.3, {0.2, -0.4, 1.0}), {0.04, -0.03, 0.09});
  const Eigen::Isometry3d fMo_ = test::Pose(test::Rot(2.8, {1, 0, 0}), {0.45, 0.0, 0.0});
};

TEST_P(CalibrateStreamsTest, TheOffsetAndEMcAreFound) {
  test::StreamSimulation simulation;
  simulation.offset_s = GetParam();
  simulation.eMc = eMc_;
  simulation.fMo = fMo_;
  const StreamCalibration result = Calibrate(test::SimulateStreams(simulation), false);
  const nlohmann::ordered_json& offset = result.json.at("time_offset");
  ASSERT_TRUE(offset.at("determined").get<bool>()) << result.summary << result.estimate.message;
  const double found = offset.at("offset_s").get<double>();
  const double sigma = offset.at("sigma_s").get<double>();
  std::printf("offset %.1f ms: coarse %.2f ms, found %.3f ms +- %.3f ms\n", 1e3 * GetParam(),
              1e3 * result.json.at("coarse_offset_s").get<double>(), 1e3 * found, 1e3 * sigma);
  EXPECT_LT(std::abs(found - GetParam()), std::max(3.0 * sigma, 2e-4));
  EXPECT_LT(std::abs(found - GetParam()), 1e-3);
  EXPECT_EQ(result.json.at("stations").get<int>(), 60);
  ASSERT_TRUE(result.estimate.IsTranslationUsable()) << result.estimate.message;
  const Eigen::Isometry3d& eMc = result.estimate.eMc;
  EXPECT_LT(Eigen::AngleAxisd(eMc.linear().transpose() * eMc_.linear()).angle(), 0.05 * kDegree);
  EXPECT_LT((eMc.translation() - eMc_.translation()).norm(), 5e-4);
}

INSTANTIATE_TEST_SUITE_P(Offsets, CalibrateStreamsTest, ::testing::Values(0.005, 0.05, 0.2, -0.12));

TEST_F(CalibrateStreamsTest, EyeToHandStreamsGiveFMc) {
  test::StreamSimulation simulation;
  simulation.offset_s = 0.03;
  simulation.eye_to_hand = true;
  simulation.eMc = test::Pose(test::Rot(2.0, {1, 1, 0}), {0.7, -0.2, 0.8});  // fMc
  simulation.fMo = test::Pose(test::Rot(0.3, {0, 1, 0}), {0.0, 0.02, 0.1});  // eMo
  const StreamCalibration result = Calibrate(test::SimulateStreams(simulation), true);
  ASSERT_TRUE(result.json.at("time_offset").at("determined").get<bool>()) << result.summary;
  EXPECT_NEAR(result.json.at("time_offset").at("offset_s").get<double>(), 0.03, 1e-3);
  ASSERT_TRUE(result.estimate.IsTranslationUsable()) << result.estimate.message;
  EXPECT_TRUE(test::PosesNear(result.estimate.eMc, simulation.eMc, 1e-3, 2e-3));
}

TEST_F(CalibrateStreamsTest, StreamsApartInTimeOrAnOffsetBeyondTheRangeAreRefused) {
  test::StreamSimulation simulation;
  simulation.eMc = eMc_;
  simulation.fMo = fMo_;
  test::SimulatedStreams streams = test::SimulateStreams(simulation);
  test::SimulatedStreams apart = streams;
  for (calib::TimedPose& pose : apart.camera) pose.t_s += 1000.0;
  EXPECT_THAT(test::InputErrorMessage([&] { Calibrate(apart, false); }),
              HasSubstr("the streams do not overlap in time"));
  test::SimulatedStreams late = streams;
  for (calib::TimedPose& pose : late.camera) pose.t_s -= 0.7;  // offset 0.75 s
  EXPECT_THAT(test::InputErrorMessage([&] { Calibrate(late, false, 0.3); }),
              HasSubstr("the edge of the offsets searched"));
}

}  // namespace
}  // namespace eyeloop::app
