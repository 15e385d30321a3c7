#include "dds/fastdds_log.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/log/Log.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace tonus::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

// Categories whose warnings are worth a line: the shared-memory transport says when it gives a
// port up (watchdog) and regenerates it.
// Not "Buffer is being invalidated, segment_size may be insufficient": every process logs it at
// startup and during bursts (the transport recycling its own buffers), and it says nothing lost.
bool WarningWanted(const char* category, const std::string& message) {
  return category != nullptr && std::strncmp(category, "RTPS_TRANSPORT_SHM", 18) == 0 &&
         message.rfind("Buffer is being invalidated", 0) != 0;
}

// One line per distinct message per 10 s at most: a stalled reader makes the transport repeat
// the same warning for every recycled buffer; the line that follows a quiet spell says how many
// were held back.
class StderrConsumer final : public fdds::LogConsumer {
 public:
  void Consume(const fdds::Log::Entry& entry) override {
    const char* category = entry.context.category != nullptr ? entry.context.category : "?";
    if (entry.kind == fdds::Log::Kind::Warning && !WarningWanted(category, entry.message)) return;
    const char* kind = entry.kind == fdds::Log::Kind::Error     ? "error"
                       : entry.kind == fdds::Log::Kind::Warning ? "warning"
                                                                : "info";
    const std::string key = std::string(kind) + category + entry.message;
    const auto now = std::chrono::steady_clock::now();
    Seen& seen = seen_[key];
    if (seen.printed_once && now - seen.last_printed < std::chrono::seconds(10)) {
      ++seen.held_back;
      return;
    }
    if (seen.held_back > 0)
      std::fprintf(stderr, "[fastdds] %s %s: %s (and %llu more like it)\n", kind, category,
                   entry.message.c_str(), static_cast<unsigned long long>(seen.held_back));
    else
      std::fprintf(stderr, "[fastdds] %s %s: %s\n", kind, category, entry.message.c_str());
    seen = Seen{true, now, 0};
  }

 private:
  struct Seen {
    bool printed_once = false;
    std::chrono::steady_clock::time_point last_printed;
    uint64_t held_back = 0;
  };
  std::map<std::string, Seen> seen_;  // Fast DDS's log thread only
};

}  // namespace

void InstallFastDdsLogOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    fdds::Log::ClearConsumers();
    fdds::Log::RegisterConsumer(std::make_unique<StderrConsumer>());
    fdds::Log::SetVerbosity(fdds::Log::Kind::Warning);
  });
}

}  // namespace tonus::dds
