// Reading an LCM log file (lcm-logger's format, lcm/eventlog.c) without trusting it. LCM's own
// reader (lcm::LogFile) allocates whatever an event's data length says (up to 2 GiB) and stops,
// silently, at the first event header it cannot read: a log with garbage in the middle is
// used up to the garbage. This reader bounds every length by the limits below and by the bytes
// left in the file before allocating, and after garbage resynchronises on the next event's sync
// word, counting what it skipped.
//
// An event, big-endian: the sync word 0xEDA1DA01 (int32), eventnum (int64, numbered from 0 by
// the writer), timestamp (int64, us), channel length (int32), data length (int32), the channel's
// bytes (no NUL), the data's bytes.
#pragma once

#include <cstdint>
#include <fstream>
#include <istream>
#include <memory>
#include <string>
#include <vector>

namespace eyeloop::recording {

/// The largest channel name an event may have, bytes (LCM's own limit is 63).
inline constexpr std::int32_t kMaxLogChannelBytes = 256;
/// The largest event data, bytes: a 4096 x 4096 RGB8 image (messages/validated_decode.h) and
/// its header fit.
inline constexpr std::int32_t kMaxLogEventBytes = 64 << 20;

/// One event of the log.
struct LogEvent {
  std::int64_t eventnum = 0;
  std::int64_t timestamp = 0;  ///< the writer's timestamp, us
  std::string channel;
  std::vector<unsigned char> data;
  std::int64_t offset = 0;  ///< of its sync word in the file, bytes
};

/// What the reader met: the events read and the parts of the file it could not read.
struct LogReadCounts {
  long events = 0;                 ///< readable events returned
  std::int64_t bytes_skipped = 0;  ///< bytes in no readable event
  long unreadable_regions = 0;     ///< runs of such bytes (garbage, a cut last event)
  /// Events missing in the numbering across the skipped regions (eventnum after a region minus
  /// eventnum before it, minus one): how many events the garbage cost, when the writer numbered
  /// them (lcm-logger, lcm::LogFile do).
  std::int64_t events_lost = 0;
  bool any_skipped() const { return bytes_skipped > 0; }
};

class LcmLogReader {
 public:
  /// Opens the file at `path`.
  /// @throws InputError "<path>: cannot be read" when it cannot be opened.
  explicit LcmLogReader(const std::string& path);
  /// Reads from `in`, which must be seekable and outlive the reader (tests, the fuzzer).
  explicit LcmLogReader(std::istream& in);

  /// The next readable event (valid until the next call), or nullptr at the end of the file.
  const LogEvent* Next();
  const LogReadCounts& counts() const { return counts_; }

 private:
  void Skip(std::int64_t from, std::int64_t to);
  // Finds the next sync word at or after `from`; its offset, or the file size when none.
  std::int64_t FindSync(std::int64_t from);
  // Reads an event whose sync word is at `at`; false when its header or its bytes are not an
  // event's.
  bool ReadEventAt(std::int64_t at);

  std::unique_ptr<std::ifstream> file_;
  std::istream& in_;
  std::int64_t size_ = 0;
  std::int64_t position_ = 0;
  LogEvent event_;
  bool skipped_since_last_event_ = false;
  std::int64_t last_skip_end_ = 0;
  bool any_event_ = false;
  std::int64_t last_eventnum_ = 0;
  LogReadCounts counts_;
};

/// "2 unreadable regions, 1234 bytes (about 1101 events lost)": the counts in words; empty when
/// nothing was skipped.
std::string DescribeSkipped(const LogReadCounts& counts);

}  // namespace eyeloop::recording
