// LcmRecorder on memq://: every channel written as an lcm::LogFile event with the message's
// bytes, stamped with the message's utime (kept non-decreasing) or the receive time; a recorded
// stream read back as calibration stations; an unwritable path refused.
#include "recording/lcm_recorder.h"

#include "core/input_error.h"
#include "messages/channels.h"
#include "recording/log_stations.h"
#include "sim/sim_robot.h"

#include <eyeloop_msgs/servo_status_t.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <vector>

#include <unistd.h>

namespace eyeloop::recording {
namespace {

class LcmRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("eyeloop_lcm_recorder_test_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".lcm"))
                .string();
    ASSERT_TRUE(lcm_.good());
  }
  void TearDown() override { std::filesystem::remove(path_); }

  void Drain() {
    while (lcm_.handleTimeout(0) > 0) {
    }
  }

  struct Event {
    std::int64_t timestamp;
    std::string channel;
    std::vector<std::uint8_t> data;
  };
  std::vector<Event> ReadBack() const {
    lcm::LogFile log(path_, "r");
    EXPECT_TRUE(log.good());
    std::vector<Event> events;
    while (const lcm::LogEvent* event = log.readNextEvent()) {
      const auto* bytes = static_cast<const std::uint8_t*>(event->data);
      events.push_back({event->timestamp, event->channel,
                        std::vector<std::uint8_t>(bytes, bytes + event->datalen)});
    }
    return events;
  }

  lcm::LCM lcm_{"memq://"};
  std::string path_;
};

template <typename Message>
std::vector<std::uint8_t> Encoded(const Message& message) {
  std::vector<std::uint8_t> data(message.getEncodedSize());
  message.encode(data.data(), 0, static_cast<int>(data.size()));
  return data;
}

TEST_F(LcmRecorderTest, EveryChannelIsWrittenStampedWithTheMessageUtime) {
  sim::SimRobot robot;
  const eyeloop_msgs::robot_state_t state = robot.State();  // utime 1 s
  eyeloop_msgs::servo_status_t status{};
  status.version = eyeloop_msgs::servo_status_t::CURRENT_VERSION;
  status.utime = state.utime - 1'000;  // earlier than the state before it
  status.goal_name = "goal";
  const std::uint8_t raw[] = {9, 8, 7, 6, 5};
  {
    LcmRecorder recorder(lcm_, path_);
    lcm_.publish(messages::kRobotStateChannel, &state);
    lcm_.publish(messages::kServoStatusChannel, &status);
    lcm_.publish("SOMEONE_ELSE", raw, sizeof(raw));
    Drain();
    EXPECT_EQ(recorder.events_written(), 3);
    EXPECT_EQ(recorder.write_failures(), 0);
  }
  const std::vector<Event> events = ReadBack();
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].channel, messages::kRobotStateChannel);
  EXPECT_EQ(events[0].data, Encoded(state));
  EXPECT_EQ(events[0].timestamp, state.utime);
  EXPECT_EQ(events[1].channel, messages::kServoStatusChannel);
  EXPECT_EQ(events[1].data, Encoded(status));
  EXPECT_EQ(events[1].timestamp, state.utime);  // kept non-decreasing
  EXPECT_EQ(events[2].channel, "SOMEONE_ELSE");
  EXPECT_EQ(events[2].data, std::vector<std::uint8_t>(raw, raw + sizeof(raw)));
  EXPECT_EQ(events[2].timestamp, state.utime);  // no utime of its own: the previous one
}

TEST_F(LcmRecorderTest, ReceiveTimeStampsWithTheWallClock) {
  sim::SimRobot robot;
  const auto wall_utime = [] {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  const std::int64_t before = wall_utime();
  {
    LcmRecorder recorder(lcm_, path_, RecordTimestamp::kReceiveTime);
    const eyeloop_msgs::robot_state_t state = robot.State();
    lcm_.publish(messages::kRobotStateChannel, &state);
    Drain();
  }
  const std::int64_t after = wall_utime();
  const std::vector<Event> events = ReadBack();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_GE(events[0].timestamp, before);
  EXPECT_LE(events[0].timestamp, after);
}

TEST_F(LcmRecorderTest, ARecordedStreamIsReadBackAsStations) {
  sim::SimRobot robot;
  {
    LcmRecorder recorder(lcm_, path_);
    for (int i = 0; i < 20; ++i) {
      const eyeloop_msgs::robot_state_t state = robot.State();
      lcm_.publish(messages::kRobotStateChannel, &state);
      if (i % 4 == 1) {
        const eyeloop_msgs::camera_image_t image = robot.Image();
        lcm_.publish(messages::kCameraImageChannel, &image);
      }
      Drain();
      robot.StepUntil(robot.now_utime() + 5'000);
    }
  }
  const sim::TargetCameraOptions camera;
  recording::LogStationsOptions options;
  options.intrinsics =
      vision::MakeIntrinsicsWithoutDistortion(camera.px, camera.py, camera.u0, camera.v0);
  options.tag.tag_size_m = camera.tag_size_m;
  options.tag.tag_id = camera.tag_id;
  const recording::LogStations log = recording::ReadLogStations(path_, options);
  EXPECT_EQ(log.counts.robot_states, 20);
  EXPECT_EQ(log.counts.images, 5);
  EXPECT_EQ(log.counts.detected, 5);
}

TEST_F(LcmRecorderTest, UnwritablePathIsRefused) {
  try {
    LcmRecorder recorder(lcm_, "/nonexistent-folder/x.lcm");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent-folder/x.lcm: cannot be opened"),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace eyeloop::recording
