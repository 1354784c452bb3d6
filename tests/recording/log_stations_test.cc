// ReadLogStations on LCM logs of a simulated mission (test_utilities/sim_log.h): the counts,
// the robot poses interpolated at the images' times and their twists against the simulator's
// truth, eMc from the stations, a known stamp delay recovered as a time offset, a still robot,
// and the files that are not usable logs.
#include "recording/log_stations.h"

#include "calib/linear_system.h"
#include "calib/pipeline.h"
#include "calib/time_offset.h"
#include "core/input_error.h"
#include "core/rotation.h"
#include "sim/target_camera.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/sim_log.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <iterator>
#include <random>
#include <type_traits>
#include <vector>

#include <unistd.h>

namespace eyeloop::recording {
namespace {

using test::PosesNear;

// eMc within 3 of its largest 1-sigma, in rotation and in translation (the pipeline's
// covariance: translation, rotation; end-effector frame).
void ExpectWithinUncertainty(const calib::HandEyeEstimate& estimate,
                             const Eigen::Isometry3d& truth) {
  ASSERT_TRUE(estimate.covariance.has_value()) << estimate.message;
  const double rotation_sigma = calib::LargestSigma(estimate.covariance->bottomRightCorner<3, 3>());
  const double translation_sigma = calib::LargestSigma(estimate.covariance->topLeftCorner<3, 3>());
  EXPECT_LT(RotationAngle(truth.linear().transpose() * estimate.eMc.linear()),
            3.0 * rotation_sigma);
  EXPECT_LT((estimate.eMc.translation() - truth.translation()).norm(), 3.0 * translation_sigma);
  // And small: a milliradian and a millimetre at most for these images.
  EXPECT_LT(rotation_sigma, 1e-3);
  EXPECT_LT(translation_sigma, 1e-3);
}

class LogStationsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = std::filesystem::temp_directory_path() /
                 ("eyeloop_log_stations_test_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(directory_);
  }
  void TearDown() override { std::filesystem::remove_all(directory_); }
  std::string Path(const std::string& name) const { return (directory_ / name).string(); }

  // The simulator's camera and tag.
  static LogStationsOptions SimulatorOptions() {
    const sim::TargetCameraOptions camera;
    LogStationsOptions options;
    options.intrinsics =
        vision::MakeIntrinsicsWithoutDistortion(camera.px, camera.py, camera.u0, camera.v0);
    options.intrinsics.image_width = camera.width;
    options.intrinsics.image_height = camera.height;
    options.tag.tag_size_m = camera.tag_size_m;
    options.tag.tag_id = camera.tag_id;
    return options;
  }

  std::filesystem::path directory_;
};

std::map<std::int64_t, Eigen::Isometry3d> TruthByUtime(const test::SimLog& sim) {
  std::map<std::int64_t, Eigen::Isometry3d> truth;
  for (const test::SimLogImage& image : sim.images) truth[image.utime] = image.true_fMe;
  return truth;
}

TEST_F(LogStationsTest, MissionLogGivesOneStationPerImageAndEMc) {
  const test::SimLog sim = test::WriteSimLog(Path("mission.lcm"));
  LogStationsOptions options = SimulatorOptions();
  long progress_calls = 0, last_done = -1, total = 0;
  options.progress = [&](const std::string& stage, long done, long of) {
    EXPECT_EQ(stage, "images");
    EXPECT_EQ(done, last_done + 1);
    ++progress_calls;
    last_done = done;
    total = of;
  };
  const LogStations log = ReadLogStations(Path("mission.lcm"), options);
  const LogCounts& counts = log.counts;
  const long images = static_cast<long>(sim.images.size());
  EXPECT_EQ(progress_calls, images) << "one progress call per image";
  EXPECT_EQ(total, images);
  EXPECT_EQ(counts.events, sim.robot_states + images + 1);
  EXPECT_EQ(counts.robot_states, sim.robot_states);
  EXPECT_EQ(counts.robot_states_refused, 0);
  EXPECT_EQ(counts.images, images);
  EXPECT_EQ(counts.other_channel_events, 1);
  EXPECT_EQ(counts.images_undecodable, 0);
  // The last image may come after the last robot state; the tag is always in view.
  EXPECT_LE(counts.images_without_robot_pose, 1);
  EXPECT_EQ(counts.images_without_tag, 0);
  EXPECT_EQ(counts.detected, images - counts.images_without_robot_pose);
  ASSERT_EQ(static_cast<long>(log.stations.size()), counts.detected);

  // Robot poses at the images' times within the encoder noise (1e-5 rad per joint). Twists
  // that carry each pose to the next image's true pose, 1/30 s later, within the trajectory's
  // curvature: the arm's joint velocity limit bends it sharply at times (measured: median
  // 0.47 mrad, at most 4.3 mrad and 1.5 mm), where standing still is off by 9.5 mrad (median).
  const std::map<std::int64_t, Eigen::Isometry3d> truth = TruthByUtime(sim);
  std::vector<double> moved_errors, still_errors;
  for (size_t i = 0; i < log.stations.size(); ++i) {
    const LogStation& station = log.stations[i];
    ASSERT_EQ(truth.count(station.image_utime), 1u);
    EXPECT_TRUE(PosesNear(station.timed.station.fMe, truth.at(station.image_utime), 1e-4, 1e-4))
        << "image " << station.image_seq;
    EXPECT_DOUBLE_EQ(station.timed.time_s, station.image_utime * 1e-6);
    if (i + 1 == log.stations.size()) break;
    const LogStation& next = log.stations[i + 1];
    const Eigen::Isometry3d& next_fMe = truth.at(next.image_utime);
    const double dt = (next.image_utime - station.image_utime) * 1e-6;
    const Eigen::Isometry3d moved =
        calib::MoveByBodyTwist(station.timed.station.fMe, station.timed.e_twist, dt);
    EXPECT_TRUE(PosesNear(moved, next_fMe, 6e-3, 2e-3)) << "image " << station.image_seq;
    moved_errors.push_back(test::RotationErrorRad(moved.linear(), next_fMe.linear()));
    still_errors.push_back(
        test::RotationErrorRad(station.timed.station.fMe.linear(), next_fMe.linear()));
  }
  const auto median = [](std::vector<double> values) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
  };
  EXPECT_LT(median(moved_errors), 0.1 * median(still_errors));

  const calib::HandEyeEstimate estimate = calib::Calibrate(RetimedStations(log, 0.0));
  ASSERT_EQ(estimate.observability, calib::Observability::kFull) << estimate.message;
  // Rendered 640x480 images, 2 grey levels of noise, tilts up to about 20 degrees, 120 images:
  // right within its own uncertainty, whose weakest direction, the rotation about the tool's
  // z axis, has a 1-sigma of 0.84 mrad (measured: 1.16 mrad and 0.06 mm off).
  ExpectWithinUncertainty(estimate, sim.true_eMc);
  // Measured: 2 of 120 (the tag's pose ambiguity at small tilts, or noise tails).
  EXPECT_LE(estimate.outliers.size(), 6u);
}

// A camera that states its intrinsics in the log (as eyeloop camera and simrobot do) must agree
// with the ones calibration is given: a 10 px focal length error would bias every cMo.
TEST_F(LogStationsTest, TheCamerasStatedIntrinsicsMustBeTheOptions) {
  test::SimLogOptions sim_options;
  sim_options.duration_s = 1.0;
  sim_options.stated_intrinsics = SimulatorOptions().intrinsics;
  test::WriteSimLog(Path("stated.lcm"), sim_options);
  const LogStations log = ReadLogStations(Path("stated.lcm"), SimulatorOptions());
  EXPECT_EQ(log.counts.camera_infos, 1);
  EXPECT_TRUE(log.counts.camera_intrinsics_confirmed);
  EXPECT_GT(log.counts.detected, 20);

  sim_options.stated_intrinsics->px = sim_options.stated_intrinsics->py = 610.0;
  test::WriteSimLog(Path("other.lcm"), sim_options);
  try {
    ReadLogStations(Path("other.lcm"), SimulatorOptions());
    ADD_FAILURE() << "a camera stating other intrinsics was not refused";
  } catch (const InputError& error) {
    EXPECT_THAT(error.what(), testing::HasSubstr("differ by up to 6.6"));
    EXPECT_THAT(error.what(), testing::HasSubstr("give the camera's own --intrinsics"));
  }
  // Without a statement, the options are taken as they are.
  sim_options.stated_intrinsics.reset();
  test::WriteSimLog(Path("unstated.lcm"), sim_options);
  EXPECT_FALSE(
      ReadLogStations(Path("unstated.lcm"), SimulatorOptions()).counts.camera_intrinsics_confirmed);
}

TEST_F(LogStationsTest, StampDelayIsRecoveredAsANegativeTimeOffset) {
  test::SimLogOptions sim_options;
  sim_options.image_stamp_delay_s = 0.020;  // images stamped 20 ms after their instant
  const test::SimLog sim = test::WriteSimLog(Path("late.lcm"), sim_options);
  const LogStations log = ReadLogStations(Path("late.lcm"), SimulatorOptions());
  const calib::HandEyeEstimate at_zero = calib::Calibrate(RetimedStations(log, 0.0));
  ASSERT_EQ(at_zero.observability, calib::Observability::kFull);
  const auto inliers_of = [&](const auto& all) {
    std::decay_t<decltype(all)> inliers;
    for (const int i : at_zero.inliers) inliers.push_back(all[i]);
    return inliers;
  };
  // Re-interpolating the robot's states (what eyeloop calibrate does).
  const calib::TimeOffsetEstimate offset = calib::EstimateTimeOffset(
      [&](double d) { return inliers_of(RetimedStations(log, d)); }, at_zero.eMc);
  ASSERT_TRUE(offset.determined) << offset.message;
  // Measured: -20.008 ms, sigma 0.037 ms. (Along each station's twist instead, calib::Retimed,
  // the estimate is -14.7 ms: the arm's joint velocity limit bends the trajectory too sharply
  // for a first-order re-timing.)
  EXPECT_NEAR(*offset.offset_s, -0.020, 5e-4);
  EXPECT_LT(*offset.sigma_s, 5e-4);
  EXPECT_NEAR(*offset.offset_s, -0.020, 5.0 * *offset.sigma_s);
  // Re-timed at the estimate, the stations give eMc as well as a log without the delay.
  const calib::HandEyeEstimate retimed = calib::Calibrate(RetimedStations(log, *offset.offset_s));
  ASSERT_EQ(retimed.observability, calib::Observability::kFull);
  ExpectWithinUncertainty(retimed, sim.true_eMc);
  // At offset 0, the 20 ms show in the target-pose residuals (measured: 7.4 mrad RMS against
  // 1.25 mrad) and in eMc's rotation (10.9 mrad off against 0.39 mrad).
  EXPECT_GT(*at_zero.station_rotation_rms, 2.0 * *retimed.station_rotation_rms);

  // The known offset applied when reading: robot poses at the images' true instants.
  LogStationsOptions options = SimulatorOptions();
  options.time_offset_s = -0.020;
  const LogStations applied = ReadLogStations(Path("late.lcm"), options);
  const std::map<std::int64_t, Eigen::Isometry3d> truth = TruthByUtime(sim);
  ASSERT_GT(applied.stations.size(), 100u);
  for (const LogStation& station : applied.stations) {
    EXPECT_TRUE(PosesNear(station.timed.station.fMe, truth.at(station.image_utime), 1e-4, 1e-4));
  }
}

TEST_F(LogStationsTest, StillRobotDeterminesNothing) {
  test::SimLogOptions sim_options;
  sim_options.duration_s = 1.0;
  sim_options.peak_angular_velocity.setZero();
  test::WriteSimLog(Path("still.lcm"), sim_options);
  const LogStations log = ReadLogStations(Path("still.lcm"), SimulatorOptions());
  ASSERT_GE(log.stations.size(), 25u);
  for (const LogStation& station : log.stations) {
    EXPECT_LT(station.timed.e_twist.norm(), 5e-3);  // encoder noise only
  }
  const calib::HandEyeEstimate estimate = calib::Calibrate(RetimedStations(log, 0.0));
  EXPECT_EQ(estimate.observability, calib::Observability::kUnobservable) << estimate.message;
}

// A log written by hand: one message of each kind that the reader must refuse or skip.
TEST_F(LogStationsTest, BadEventsAreCountedAndImagesOfAnotherSizeNamed) {
  sim::SimRobot robot;
  {
    lcm::LogFile log(Path("odd.lcm"), "w");
    for (int i = 0; i < 5; ++i) {
      test::WriteLogEvent(log, messages::kRobotStateChannel, robot.State(), robot.now_utime());
      robot.StepUntil(robot.now_utime() + 5'000);
    }
    eyeloop_msgs::robot_state_t stale = robot.State();
    stale.utime -= 100'000;  // before the previous state
    test::WriteLogEvent(log, messages::kRobotStateChannel, stale, robot.now_utime());
    std::uint8_t garbage[16] = {1, 2, 3};
    lcm::LogEvent event{};
    event.channel = messages::kRobotStateChannel;
    event.datalen = sizeof(garbage);
    event.data = garbage;
    log.writeEvent(&event);
    event.channel = messages::kCameraImageChannel;
    log.writeEvent(&event);
    eyeloop_msgs::camera_image_t early = robot.Image();
    early.utime = 0;  // before every robot state
    test::WriteLogEvent(log, messages::kCameraImageChannel, early, 0);
  }
  const LogStations log = ReadLogStations(Path("odd.lcm"), SimulatorOptions());
  EXPECT_EQ(log.counts.events, 9);
  EXPECT_EQ(log.counts.robot_states, 5);
  EXPECT_EQ(log.counts.robot_states_refused, 2);
  EXPECT_EQ(log.counts.images, 2);
  EXPECT_EQ(log.counts.images_undecodable, 1);
  EXPECT_EQ(log.counts.images_without_robot_pose, 1);
  EXPECT_EQ(log.counts.rejected.count(messages::kRobotStateChannel,
                                      messages::RejectionKind::kFingerprint),
            1);
  EXPECT_EQ(log.counts.rejected.count(messages::kCameraImageChannel,
                                      messages::RejectionKind::kFingerprint),
            1);
  EXPECT_FALSE(log.read.any_skipped());
  EXPECT_TRUE(log.stations.empty());

  // An image of another size than the intrinsics' one is a wrong camera, not a bad frame.
  {
    lcm::LogFile log(Path("small.lcm"), "w");
    const std::int64_t t0 = robot.now_utime();
    test::WriteLogEvent(log, messages::kRobotStateChannel, robot.State(), t0);
    robot.StepUntil(t0 + 5'000);
    test::WriteLogEvent(log, messages::kRobotStateChannel, robot.State(), t0 + 5'000);
    vision::GrayImage small;
    small.width = 320;
    small.height = 240;
    small.pixels.assign(320 * 240, 128);
    test::WriteLogEvent(log, messages::kCameraImageChannel,
                        sim::ToCameraImage(small, t0 + 2'000, 7, robot.session_id()), t0 + 2'000);
  }
  try {
    ReadLogStations(Path("small.lcm"), SimulatorOptions());
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("small.lcm: event 3: "), std::string::npos)
        << error.what();
    EXPECT_NE(std::string(error.what()).find("320x240"), std::string::npos) << error.what();
  }
}

// Garbage in the middle of a mission's log: the reader skips it (and the event it cut) and
// goes on, and the log says how much it skipped. The control: the clean log, nothing skipped.
TEST_F(LogStationsTest, GarbageInTheMiddleIsSkippedAndReported) {
  test::WriteSimLog(Path("clean.lcm"));
  const LogStations clean = ReadLogStations(Path("clean.lcm"), SimulatorOptions());
  EXPECT_FALSE(clean.read.any_skipped());
  std::string bytes;
  {
    std::ifstream in(Path("clean.lcm"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::mt19937 random(7);
  std::string garbage(1000, '\0');
  for (char& c : garbage) c = static_cast<char>(random() & 0xff);
  // Before the middle event (the tester's log was used up to such garbage, silently).
  std::vector<std::int64_t> offsets;
  {
    LcmLogReader reader(Path("clean.lcm"));
    while (const LogEvent* event = reader.Next()) offsets.push_back(event->offset);
  }
  bytes.insert(static_cast<std::size_t>(offsets[offsets.size() / 2]), garbage);
  std::ofstream(Path("garbage.lcm"), std::ios::binary) << bytes;
  const LogStations log = ReadLogStations(Path("garbage.lcm"), SimulatorOptions());
  EXPECT_EQ(log.read.unreadable_regions, 1);
  EXPECT_EQ(log.read.bytes_skipped, 1000);
  EXPECT_EQ(log.counts.events, clean.counts.events);
  EXPECT_EQ(log.stations.size(), clean.stations.size());
  EXPECT_NE(DescribeSkipped(log.read).find("1 unreadable region, 1000 bytes skipped"),
            std::string::npos);
}

TEST_F(LogStationsTest, FilesThatAreNotUsableLogsGiveClearErrors) {
  const auto message_of = [&](const std::string& path) -> std::string {
    try {
      ReadLogStations(path, SimulatorOptions());
    } catch (const InputError& error) {
      return error.what();
    }
    return "no error";
  };
  const auto contains = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos ? ::testing::AssertionSuccess()
                                                : ::testing::AssertionFailure() << text;
  };
  EXPECT_TRUE(contains(message_of(Path("missing.lcm")), "missing.lcm: no such file"));
  EXPECT_TRUE(contains(message_of(directory_.string()), "not a regular file"));
  std::ofstream(Path("empty.lcm")).close();
  EXPECT_TRUE(contains(message_of(Path("empty.lcm")), "empty.lcm: empty file"));
  std::ofstream(Path("text.lcm")) << "fMe_tx,fMe_ty\n1,2\n";
  EXPECT_TRUE(contains(message_of(Path("text.lcm")), "text.lcm: not an LCM log"));

  sim::SimRobot robot;
  {
    lcm::LogFile log(Path("images_only.lcm"), "w");
    test::WriteLogEvent(log, messages::kCameraImageChannel, robot.Image(), robot.now_utime());
  }
  EXPECT_TRUE(contains(message_of(Path("images_only.lcm")),
                       "no robot state on channel EYELOOP_ROBOT_STATE (1 events read)"));
  {
    lcm::LogFile log(Path("robot_only.lcm"), "w");
    test::WriteLogEvent(log, messages::kRobotStateChannel, robot.State(), robot.now_utime());
  }
  EXPECT_TRUE(contains(message_of(Path("robot_only.lcm")), "no image on channel"));

  LogStationsOptions no_tag_size = SimulatorOptions();
  no_tag_size.tag.tag_size_m = 0.0;
  EXPECT_THROW(ReadLogStations(Path("robot_only.lcm"), no_tag_size), InputError);
}

}  // namespace
}  // namespace eyeloop::recording
