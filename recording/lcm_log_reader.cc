#include "recording/lcm_log_reader.h"

#include "core/input_error.h"

#include <array>
#include <cctype>

namespace eyeloop::recording {
namespace {

constexpr std::array<unsigned char, 4> kSyncWord = {0xED, 0xA1, 0xDA, 0x01};
constexpr std::int64_t kHeaderBytes = 4 + 8 + 8 + 4 + 4;
constexpr std::int64_t kMaxLostEvents = std::int64_t{1} << 32;

std::int64_t BigEndian(const unsigned char* bytes, int count) {
  std::uint64_t value = 0;
  for (int i = 0; i < count; ++i) value = (value << 8) | bytes[i];
  const int shift = 64 - 8 * count;
  return static_cast<std::int64_t>(value << shift) >> shift;
}

}  // namespace

LcmLogReader::LcmLogReader(const std::string& path)
    : file_(std::make_unique<std::ifstream>(path, std::ios::binary)), in_(*file_) {
  if (!*file_) throw InputError(path + ": cannot be read");
  in_.seekg(0, std::ios::end);
  size_ = static_cast<std::int64_t>(in_.tellg());
  if (size_ < 0) throw InputError(path + ": cannot be read (no size)");
  in_.seekg(0);
}

LcmLogReader::LcmLogReader(std::istream& in) : in_(in) {
  in_.seekg(0, std::ios::end);
  size_ = std::max<std::int64_t>(0, static_cast<std::int64_t>(in_.tellg()));
  in_.clear();
  in_.seekg(0);
}

void LcmLogReader::Skip(std::int64_t from, std::int64_t to) {
  if (to <= from) return;
  counts_.bytes_skipped += to - from;
  if (!skipped_since_last_event_ || from != last_skip_end_) ++counts_.unreadable_regions;
  last_skip_end_ = to;
  skipped_since_last_event_ = true;
}

std::int64_t LcmLogReader::FindSync(std::int64_t from) {
  in_.clear();
  in_.seekg(from);
  std::uint32_t window = 0;
  std::int64_t read = 0;
  const std::uint32_t sync = static_cast<std::uint32_t>(BigEndian(kSyncWord.data(), 4));
  for (int c; (c = in_.get()) != std::char_traits<char>::eof();) {
    window = (window << 8) | static_cast<unsigned char>(c);
    ++read;
    if (read >= 4 && window == sync) return from + read - 4;
  }
  return size_;
}

bool LcmLogReader::ReadEventAt(std::int64_t at) {
  if (size_ - at < kHeaderBytes) return false;
  std::array<unsigned char, kHeaderBytes> header{};
  in_.clear();
  in_.seekg(at);
  if (!in_.read(reinterpret_cast<char*>(header.data()), kHeaderBytes)) return false;
  const std::int64_t channel_bytes = BigEndian(&header[20], 4);
  const std::int64_t data_bytes = BigEndian(&header[24], 4);
  if (channel_bytes < 1 || channel_bytes > kMaxLogChannelBytes || data_bytes < 0 ||
      data_bytes > kMaxLogEventBytes || channel_bytes + data_bytes > size_ - at - kHeaderBytes) {
    return false;
  }
  event_.channel.resize(static_cast<std::size_t>(channel_bytes));
  if (!in_.read(event_.channel.data(), channel_bytes)) return false;
  for (const char c : event_.channel) {
    if (!std::isgraph(static_cast<unsigned char>(c))) return false;  // not a channel name
  }
  event_.data.resize(static_cast<std::size_t>(data_bytes));
  if (!in_.read(reinterpret_cast<char*>(event_.data.data()), data_bytes)) return false;
  event_.eventnum = BigEndian(&header[4], 8);
  event_.timestamp = BigEndian(&header[12], 8);
  event_.offset = at;
  position_ = at + kHeaderBytes + channel_bytes + data_bytes;
  return true;
}

const LogEvent* LcmLogReader::Next() {
  while (position_ < size_) {
    const std::int64_t sync = FindSync(position_);
    Skip(position_, sync);
    if (sync >= size_) {
      position_ = size_;
      break;
    }
    if (!ReadEventAt(sync)) {
      // Not an event after all (garbage that holds a sync word, or a cut last event): look for
      // the next sync word after this one, the bytes until it skipped.
      const std::int64_t next = FindSync(sync + 1);
      Skip(sync, next);
      position_ = next;
      continue;
    }
    // A writer numbers its events from 0; a gap beyond kMaxLostEvents is not a numbering.
    if (skipped_since_last_event_ && any_event_ && last_eventnum_ >= 0 &&
        event_.eventnum > last_eventnum_ && event_.eventnum - last_eventnum_ <= kMaxLostEvents) {
      counts_.events_lost += event_.eventnum - last_eventnum_ - 1;
    }
    skipped_since_last_event_ = false;
    any_event_ = true;
    last_eventnum_ = event_.eventnum;
    ++counts_.events;
    return &event_;
  }
  return nullptr;
}

std::string DescribeSkipped(const LogReadCounts& counts) {
  if (!counts.any_skipped()) return "";
  std::string text = std::to_string(counts.unreadable_regions) + " unreadable region" +
                     (counts.unreadable_regions == 1 ? "" : "s") + ", " +
                     std::to_string(counts.bytes_skipped) + " bytes skipped";
  if (counts.events_lost > 0) {
    text += " (about " + std::to_string(counts.events_lost) + " events lost)";
  }
  return text;
}

}  // namespace eyeloop::recording
