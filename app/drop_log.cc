#include "app/drop_log.h"

#include <iomanip>

namespace eyeloop::app {

nlohmann::ordered_json DropCountsToJson(const messages::DropCounts& drops) {
  nlohmann::ordered_json by_channel = nlohmann::ordered_json::object();
  for (const auto& [channel, counts] : drops.by_channel()) {
    nlohmann::ordered_json kinds = nlohmann::ordered_json::object();
    for (int k = 0; k < messages::kRejectionKindCount; ++k) {
      if (counts[k] > 0)
        kinds[messages::ToString(static_cast<messages::RejectionKind>(k))] = counts[k];
    }
    by_channel[channel] = kinds;
  }
  return {{"total", drops.total()}, {"by_channel", by_channel}};
}

void DropLog::Add(const std::string& channel, const messages::Rejection& rejection,
                  Clock::time_point now) {
  last_channel_ = channel;
  last_rejection_ = rejection;
  if (!any_line_) {
    out_ << "eyeloop " << command_ << ": dropped a message on " << channel << " ("
         << messages::ToString(rejection.kind) << "): " << rejection.reason << "\n";
    any_line_ = true;
    last_line_ = now;
    return;
  }
  ++pending_;
  if (now - last_line_ < std::chrono::seconds(1)) return;
  const double seconds = std::chrono::duration<double>(now - last_line_).count();
  out_ << "eyeloop " << command_ << ": dropped " << pending_ << " more message"
       << (pending_ == 1 ? "" : "s") << " in " << std::fixed << std::setprecision(1) << seconds
       << " s, the last on " << channel << " (" << messages::ToString(rejection.kind)
       << "): " << rejection.reason << "\n";
  out_ << std::defaultfloat;
  pending_ = 0;
  last_line_ = now;
}

void DropLog::Flush() {
  if (pending_ == 0) return;
  out_ << "eyeloop " << command_ << ": dropped " << pending_ << " more message"
       << (pending_ == 1 ? "" : "s") << ", the last on " << last_channel_ << " ("
       << messages::ToString(last_rejection_.kind) << "): " << last_rejection_.reason << "\n";
  pending_ = 0;
}

}  // namespace eyeloop::app
