// The servo's --report: target losses and gaps in the image stream (StreamEvents), the result
// names, and the JSON's goals and recalibration sections.
#include "app/servo_report.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace eyeloop::app {
namespace {

constexpr double kRobotTimeoutS = 0.5;

servo::ServoIteration Image(std::int64_t utime, bool detected,
                            servo::ServoState state = servo::ServoState::kServoing) {
  servo::ServoIteration iteration;
  iteration.image_utime = utime;
  iteration.detected = detected;
  iteration.state = state;
  return iteration;
}

nlohmann::ordered_json EventsJson(const StreamEvents& events) {
  nlohmann::ordered_json json;
  events.AddTo(json);
  return json;
}

TEST(ServoReportTest, NoImagesGiveZeroCountsAndNoGaps) {
  const nlohmann::ordered_json json = EventsJson(StreamEvents());
  EXPECT_EQ(json["target_lost_images"], 0);
  EXPECT_EQ(json["last_image_utime"], 0);
  EXPECT_TRUE(json["image_gaps"].is_array());
  EXPECT_TRUE(json["image_gaps"].empty());
}

TEST(ServoReportTest, AGapLongerThanTheRobotTimeoutIsReported) {
  StreamEvents events;
  // 30 Hz, then 0.8 s without images, then 30 Hz again: one gap.
  std::int64_t utime = 1'000'000;
  for (int i = 0; i < 10; ++i, utime += 33'333) events.Add(Image(utime, true), kRobotTimeoutS);
  const std::int64_t before_gap = utime - 33'333;
  utime = before_gap + 800'000;
  const std::int64_t after_gap = utime;
  for (int i = 0; i < 4; ++i, utime += 33'333) events.Add(Image(utime, i > 0), kRobotTimeoutS);

  const nlohmann::ordered_json json = EventsJson(events);
  ASSERT_EQ(json["image_gaps"].size(), 1u) << json.dump(2);
  EXPECT_EQ(json["image_gaps"][0]["after_image_utime"], before_gap);
  EXPECT_EQ(json["image_gaps"][0]["before_image_utime"], after_gap);
  EXPECT_DOUBLE_EQ(json["image_gaps"][0]["gap_s"].get<double>(), 0.8);
  // Detected since the gap: the first image after it was not, the three next were.
  EXPECT_EQ(json["detected_after_last_gap"], 3);
  EXPECT_EQ(json["last_image_utime"], utime - 33'333);
}

TEST(ServoReportTest, GapsWithinTheTimeoutAndImagesOutOfOrderAreNotGaps) {
  StreamEvents events;
  events.Add(Image(1'000'000, true), kRobotTimeoutS);
  events.Add(Image(1'500'000, true), kRobotTimeoutS);  // exactly the timeout: not longer
  events.Add(Image(1'400'000, true), kRobotTimeoutS);  // out of order: ignored
  events.Add(Image(1'900'000, true), kRobotTimeoutS);
  const nlohmann::ordered_json json = EventsJson(events);
  EXPECT_TRUE(json["image_gaps"].empty()) << json.dump(2);
  EXPECT_EQ(json["detected_after_last_gap"], 3);
  EXPECT_EQ(json["last_image_utime"], 1'900'000);
}

TEST(ServoReportTest, TargetLossesAreCountedWithTheDetectionsAfterTheLast) {
  StreamEvents events;
  events.Add(Image(100, true), kRobotTimeoutS);
  events.Add(Image(200, false, servo::ServoState::kTargetLost), kRobotTimeoutS);
  events.Add(Image(300, true), kRobotTimeoutS);
  events.Add(Image(400, false, servo::ServoState::kTargetLost), kRobotTimeoutS);
  events.Add(Image(500, true), kRobotTimeoutS);
  events.Add(Image(600, true), kRobotTimeoutS);
  const nlohmann::ordered_json json = EventsJson(events);
  EXPECT_EQ(json["target_lost_images"], 2);
  EXPECT_EQ(json["first_target_lost_image_utime"], 200);
  EXPECT_EQ(json["last_target_lost_image_utime"], 400);
  EXPECT_EQ(json["detected_after_last_target_lost"], 2);
}

TEST(ServoReportTest, ResultNames) {
  using Result = servo::ServoNode::RunResult;
  EXPECT_STREQ(RunResultName(Result::kMissionComplete), "mission_complete");
  EXPECT_STREQ(RunResultName(Result::kStopped), "stopped");
  EXPECT_STREQ(RunResultName(Result::kTimedOut), "timed_out");
  EXPECT_STREQ(RunResultName(Result::kLcmFailed), "lcm_failed");
}

TEST(ServoReportTest, GoalsReachedAreAllWhenCompleteElseTheCurrentIndex) {
  ServoReport report;
  report.goal_count = 3;
  report.goal_index = 1;
  report.counters.images = 42;
  report.result = servo::ServoNode::RunResult::kTimedOut;
  nlohmann::ordered_json json = ServoReportToJson(report);
  EXPECT_EQ(json["result"], "timed_out");
  EXPECT_EQ(json["mission_complete"], false);
  EXPECT_EQ(json["goals_reached"], 1);
  EXPECT_EQ(json["images"], 42);

  report.mission_complete = true;
  report.goal_index = 2;
  report.result = servo::ServoNode::RunResult::kMissionComplete;
  json = ServoReportToJson(report);
  EXPECT_EQ(json["goals_reached"], 3);
  EXPECT_EQ(json["result"], "mission_complete");
}

// The messages the node dropped, by channel and kind; none is a zero total (the control).
TEST(ServoReportTest, DroppedMessagesAreReportedByChannelAndKind) {
  ServoReport report;
  EXPECT_EQ(ServoReportToJson(report)["messages_dropped"]["total"], 0);
  report.drops.Add("EYELOOP_ROBOT_STATE", messages::RejectionKind::kTooLarge);
  report.drops.Add("EYELOOP_ROBOT_STATE", messages::RejectionKind::kTooLarge);
  report.drops.Add("EYELOOP_CAMERA_IMAGE", messages::RejectionKind::kTooSmall);
  const nlohmann::ordered_json dropped = ServoReportToJson(report)["messages_dropped"];
  EXPECT_EQ(dropped["total"], 3);
  EXPECT_EQ(dropped["by_channel"]["EYELOOP_ROBOT_STATE"]["too_large"], 2);
  EXPECT_EQ(dropped["by_channel"]["EYELOOP_CAMERA_IMAGE"]["too_small"], 1);
  EXPECT_FALSE(dropped["by_channel"]["EYELOOP_CAMERA_IMAGE"].contains("too_large"));
}

TEST(ServoReportTest, RecalibrationSectionOnlyWhenItRan) {
  ServoReport report;
  report.initial_eMc.translation() << 0.01, 0.02, 0.03;
  nlohmann::ordered_json json = ServoReportToJson(report);
  EXPECT_EQ(json["recalibration"], nlohmann::ordered_json({{"enabled", false}}));
  EXPECT_DOUBLE_EQ(json["initial_eMc"]["translation"][2].get<double>(), 0.03);
  // The stream events come before the hand-eye transforms, in the order scripts read them.
  const std::vector<std::string> keys = [&] {
    std::vector<std::string> names;
    for (const auto& item : json.items()) names.push_back(item.key());
    return names;
  }();
  ASSERT_GE(keys.size(), 3u);
  EXPECT_EQ(keys.back(), "recalibration");
  EXPECT_EQ(keys[keys.size() - 2], "eMc");

  RecalibrationReport& recalibration = report.recalibration.emplace();
  recalibration.state_path = "state.json";
  recalibration.motions_at_start = 4;
  recalibration.motions_accepted = 9;
  report.counters.motions_accepted = 5;
  report.counters.handeye_updates = 2;
  json = ServoReportToJson(report);
  const nlohmann::ordered_json& section = json["recalibration"];
  EXPECT_EQ(section["enabled"], true);
  EXPECT_EQ(section["state_path"], "state.json");
  EXPECT_EQ(section["motions_at_start"], 4);
  EXPECT_EQ(section["motions_accepted"], 9);
  EXPECT_EQ(section["motions_accepted_this_run"], 5);
  EXPECT_EQ(section["handeye_updates"], 2);
  // A default verdict is not usable: no eMc to take.
  EXPECT_EQ(section["verdict"]["usable"], false);
  EXPECT_TRUE(section["verdict"]["eMc"].is_null());
  EXPECT_EQ(section["verdict"]["from"], "none");
}

}  // namespace
}  // namespace eyeloop::app
