// The LCM log reader: a log with garbage in the middle is read past it, and says what it
// skipped; lengths that claim more than the file holds allocate nothing. The controls: the
// whole of a clean log is read with nothing skipped, and LCM's own reader (lcm::LogFile) stops
// at the garbage (the fault this reader fixes).
#include "recording/lcm_log_reader.h"

#include "test_utilities/test_folder.h"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace eyeloop::recording {
namespace {

using Bytes = std::vector<unsigned char>;

// A log of `count` events written by lcm::LogFile, as bytes; `offsets` gets each event's start.
Bytes MakeLog(int count, std::vector<std::size_t>* offsets) {
  // The test's own folder: ctest runs this file's tests in parallel.
  const std::string path = (test::FreshTestFolder("eyeloop_lcm_log_reader") / "test.log").string();
  {
    lcm::LogFile log(path, "w");
    std::size_t next_offset = 0;  // of the event being written: 28 header bytes, channel, data
    for (int k = 0; k < count; ++k) {
      std::vector<unsigned char> data(20 + k % 7, static_cast<unsigned char>(k));
      lcm::LogEvent event;
      event.eventnum = 0;
      event.timestamp = 1000 * k;
      event.channel = k % 2 == 0 ? "EYELOOP_ROBOT_STATE" : "EYELOOP_CAMERA_IMAGE";
      event.datalen = static_cast<std::int32_t>(data.size());
      event.data = data.data();
      EXPECT_EQ(log.writeEvent(&event), 0);
      if (offsets) offsets->push_back(next_offset);
      next_offset += 28 + event.channel.size() + static_cast<std::size_t>(event.datalen);
    }
  }
  std::ifstream in(path, std::ios::binary);
  Bytes bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::remove(path.c_str());
  return bytes;
}

struct ReadOutcome {
  std::vector<std::int64_t> timestamps;
  LogReadCounts counts;
};

ReadOutcome ReadAll(const Bytes& bytes) {
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  LcmLogReader reader(in);
  ReadOutcome outcome;
  while (const LogEvent* event = reader.Next()) outcome.timestamps.push_back(event->timestamp);
  outcome.counts = reader.counts();
  return outcome;
}

// Events read by LCM's own reader.
long ReadWithLogFile(const Bytes& bytes) {
  const std::string path =
      (test::FreshTestFolder("eyeloop_lcm_log_reader") / "logfile.log").string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  lcm::LogFile log(path, "r");
  long events = 0;
  while (log.readNextEvent() != nullptr) ++events;
  std::remove(path.c_str());
  return events;
}

Bytes Garbage(std::size_t size, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  Bytes garbage(size);
  for (unsigned char& b : garbage) b = static_cast<unsigned char>(byte(random));
  // A sync word with an impossible header in it, as garbage may hold.
  const unsigned char fake[] = {0xED, 0xA1, 0xDA, 0x01, 0, 0, 0, 0, 0,    0,    0,    0,
                                0,    0,    0,    0,    0, 0, 0, 0, 0x7f, 0xff, 0xff, 0xff};
  std::copy(std::begin(fake), std::end(fake), garbage.begin() + 10);
  return garbage;
}

TEST(LcmLogReaderTest, ReadsEveryEventOfACleanLog) {
  const Bytes log = MakeLog(1200, nullptr);
  const ReadOutcome outcome = ReadAll(log);
  ASSERT_EQ(outcome.timestamps.size(), 1200u);
  EXPECT_EQ(outcome.timestamps.back(), 1000 * 1199);
  EXPECT_EQ(outcome.counts.events, 1200);
  EXPECT_FALSE(outcome.counts.any_skipped());
  EXPECT_EQ(ReadWithLogFile(log), 1200);
  EXPECT_EQ(DescribeSkipped(outcome.counts), "");
}

TEST(LcmLogReaderTest, GarbageInTheMiddleIsSkippedAndCounted) {
  std::vector<std::size_t> offsets;
  Bytes log = MakeLog(1200, &offsets);
  const Bytes garbage = Garbage(500, 1);
  log.insert(log.begin() + static_cast<std::ptrdiff_t>(offsets[99]), garbage.begin(),
             garbage.end());
  EXPECT_LT(ReadWithLogFile(log), 1200) << "the control: LCM's reader stops at the garbage";
  const ReadOutcome outcome = ReadAll(log);
  EXPECT_EQ(outcome.counts.events, 1200);
  EXPECT_EQ(outcome.counts.bytes_skipped, 500);
  EXPECT_EQ(outcome.counts.unreadable_regions, 1);
  EXPECT_EQ(outcome.counts.events_lost, 0);  // inserted, nothing overwritten
  EXPECT_NE(DescribeSkipped(outcome.counts).find("500 bytes skipped"), std::string::npos);
}

TEST(LcmLogReaderTest, EventsOverwrittenByGarbageAreCountedAsLost) {
  std::vector<std::size_t> offsets;
  Bytes log = MakeLog(1200, &offsets);
  const std::size_t start = offsets[99] + 3, end = offsets[110] + 5;  // events 99 to 110 hit
  const Bytes garbage = Garbage(end - start, 2);
  std::copy(garbage.begin(), garbage.end(), log.begin() + static_cast<std::ptrdiff_t>(start));
  const ReadOutcome outcome = ReadAll(log);
  EXPECT_EQ(outcome.counts.events, 1200 - 12);
  EXPECT_EQ(outcome.counts.events_lost, 12);
  EXPECT_EQ(outcome.counts.unreadable_regions, 1);
  EXPECT_EQ(outcome.counts.bytes_skipped, static_cast<std::int64_t>(offsets[111] - offsets[99]));
  EXPECT_EQ(outcome.timestamps[99], 1000 * 111);
}

// An event claiming 2^31-1 bytes of data in a small file: refused without reading (or
// allocating) them; the reader goes on from the next sync word.
TEST(LcmLogReaderTest, ALengthBeyondTheFileIsSkipped) {
  std::vector<std::size_t> offsets;
  Bytes log = MakeLog(10, &offsets);
  const std::size_t data_length = offsets[4] + 24;
  log[data_length] = 0x7f;
  log[data_length + 1] = 0xff;
  log[data_length + 2] = 0xff;
  log[data_length + 3] = 0xff;
  const ReadOutcome outcome = ReadAll(log);
  EXPECT_EQ(outcome.counts.events, 9);
  EXPECT_EQ(outcome.counts.events_lost, 1);
  EXPECT_EQ(outcome.counts.bytes_skipped, static_cast<std::int64_t>(offsets[5] - offsets[4]));
}

TEST(LcmLogReaderTest, ACutLastEventIsSkipped) {
  Bytes log = MakeLog(10, nullptr);
  log.resize(log.size() - 5);
  const ReadOutcome outcome = ReadAll(log);
  EXPECT_EQ(outcome.counts.events, 9);
  EXPECT_EQ(outcome.counts.unreadable_regions, 1);
  EXPECT_GT(outcome.counts.bytes_skipped, 28);
}

TEST(LcmLogReaderTest, AnEmptyOrAllGarbageStreamHasNoEvent) {
  EXPECT_EQ(ReadAll({}).counts.events, 0);
  EXPECT_FALSE(ReadAll({}).counts.any_skipped());
  const ReadOutcome garbage = ReadAll(Garbage(300, 3));
  EXPECT_EQ(garbage.counts.events, 0);
  EXPECT_EQ(garbage.counts.bytes_skipped, 300);
}

TEST(LcmLogReaderTest, AMissingFileIsAnInputError) {
  EXPECT_ANY_THROW(LcmLogReader(::testing::TempDir() + "/no_such_log.lcm"));
}

}  // namespace
}  // namespace eyeloop::recording
