// Records every message of an LCM instance into an LCM log file (lcm::LogFile), as lcm-logger
// does but in-process: `eyeloop calibrate --lcm-log FILE` reads such a log back.
//
// Event timestamps. lcm-logger stamps each event with its receive time (wall clock, us). In
// eyeloop's lockstep simulated time that clock has nothing to do with the messages' own utimes,
// so the recorder can stamp events with the message's utime instead (kMessageUtime, the
// default): every eyeloop_msgs type (messages/*.lcm) has one; a message of another type keeps
// the previous event's timestamp (its receive time when it is the first). Timestamps are kept
// non-decreasing (an earlier utime gets the previous timestamp), so lcm-logplayer and
// LogFile::seekToTimestamp see a well-ordered log. eyeloop's own log reader
// (servo/log_stations.h) uses the messages' utimes, never the event timestamps, so either
// choice gives the same calibration.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

namespace eyeloop::recording {

enum class RecordTimestamp {
  kReceiveTime,   ///< the receive time, wall clock (lcm-logger's choice)
  kMessageUtime,  ///< the message's own utime (see the header)
};

class LcmRecorder {
 public:
  /// Creates (or truncates) the log at `path` and subscribes every channel (".*") on `lcm`,
  /// which must outlive the recorder. Messages are written in the thread that handles `lcm`.
  /// @throws InputError "<path>: cannot be opened for writing".
  LcmRecorder(lcm::LCM& lcm, const std::string& path,
              RecordTimestamp timestamp = RecordTimestamp::kMessageUtime);
  /// Unsubscribes and closes the log.
  ~LcmRecorder();
  LcmRecorder(const LcmRecorder&) = delete;
  LcmRecorder& operator=(const LcmRecorder&) = delete;

  long events_written() const { return events_written_; }
  /// Events that LogFile::writeEvent refused (disk full, ...): the log misses them.
  long write_failures() const { return write_failures_; }
  /// Flushes the log to the file (it is also flushed when the recorder is destroyed).
  void Flush();

 private:
  void Handle(const lcm::ReceiveBuffer* buffer, const std::string& channel);

  lcm::LCM& lcm_;
  std::unique_ptr<lcm::LogFile> log_;
  RecordTimestamp timestamp_;
  lcm::Subscription* subscription_ = nullptr;
  std::int64_t last_timestamp_ = 0;
  bool any_written_ = false;
  std::atomic<long> events_written_{0};
  std::atomic<long> write_failures_{0};
};

}  // namespace eyeloop::recording
