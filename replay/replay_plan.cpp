#include "replay/replay_plan.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tonus::replay {
namespace {

int64_t SecondsToNs(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

}  // namespace

bool ReplayConfig::IsValid(std::string* why) const {
  std::ostringstream m;
  if (!(std::isfinite(speed) && speed > 0.0))
    m << "speed = " << speed << " must be > 0";
  else if (!(std::isfinite(start_s) && start_s >= 0.0))
    m << "start_s = " << start_s << " must be >= 0";
  else if (!std::isfinite(end_s))
    m << "end_s = " << end_s << " must be finite (< 0 = to the end)";
  else if (end_s >= 0.0 && end_s <= start_s)
    m << "end_s = " << end_s << " must be > start_s = " << start_s << " (or < 0 = to the end)";
  else if (start_s > 1e9 || end_s > 1e9)  // ns must fit int64 after adding the first stamp
    m << "start_s/end_s = " << start_s << "/" << end_s << " must be <= 1e9 s";
  else if (loops < 0)
    m << "loops = " << loops << " must be >= 0 (0 = until SIGINT/SIGTERM)";
  else if (wait_subscribers < 0)
    m << "wait_subscribers = " << wait_subscribers << " must be >= 0";
  else if (!(std::isfinite(wait_timeout_s) && wait_timeout_s > 0.0))
    m << "wait_timeout_s = " << wait_timeout_s << " must be > 0";
  else if (!(std::isfinite(settle_s) && settle_s >= 0.0 && settle_s <= 60.0))
    m << "settle_s = " << settle_s << " must be in [0, 60]";
  else if (!(std::isfinite(ack_timeout_s) && ack_timeout_s > 0.0))
    m << "ack_timeout_s = " << ack_timeout_s << " must be > 0";
  if (m.str().empty()) return true;
  if (why) *why = m.str();
  return false;
}

ReplayPlan::ReplayPlan(const Recording& recording, const ReplayConfig& config)
    : recording_(recording), config_(config) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument("replay: " + why);
  const auto& entries = recording.entries();
  const int64_t first = recording.first_stamp_ns();
  window_start_ns_ = first + SecondsToNs(config.start_s);
  window_end_ns_ =
      config.end_s < 0.0 ? std::numeric_limits<int64_t>::max() : first + SecondsToNs(config.end_s);
  const auto lower = [&](int64_t stamp) {
    return static_cast<std::size_t>(
        std::lower_bound(entries.begin(), entries.end(), stamp,
                         [](const Entry& e, int64_t s) { return e.stamp_ns < s; }) -
        entries.begin());
  };
  begin_ = lower(window_start_ns_);
  end_ = window_end_ns_ == std::numeric_limits<int64_t>::max() ? entries.size()
                                                               : lower(window_end_ns_);
  if (end_ < begin_) end_ = begin_;

  per_stream_.assign(recording.streams.size(), 0);
  per_armband_.assign(recording.streams.size(), std::array<uint32_t, 256>{});
  // Per (stream, armband) first/last stamp and count, for the sample interval dt: the EMG
  // topic carries both armbands, each at 200 Hz.
  struct Span {
    int64_t first = 0, last = 0;
    std::size_t n = 0;
  };
  std::vector<std::array<Span, 256>> spans(recording.streams.size());
  for (std::size_t i = begin_; i < end_; ++i) {
    const Entry& e = entries[i];
    ++per_stream_[e.stream];
    const MsgType type = recording.streams[e.stream].type;
    uint8_t band = 0;
    if (type == MsgType::kEmgSample) {
      band = recording.MessageOf<msg::EmgSample>(e).armband;
      ++per_armband_[e.stream][band];
    } else if (type == MsgType::kImuSample) {
      band = recording.MessageOf<msg::ImuSample>(e).armband;
      ++per_armband_[e.stream][band];
    }
    Span& span = spans[e.stream][band];
    if (span.n++ == 0) span.first = e.stamp_ns;
    span.last = e.stamp_ns;
  }

  if (config.end_s >= 0.0) {
    period_ns_ = window_end_ns_ - window_start_ns_;
  } else {
    int64_t dt = 1000000;  // 1 ms when no stream has two samples
    std::size_t densest = 1;
    for (const auto& stream_spans : spans)
      for (const Span& span : stream_spans)
        if (span.n > densest) {
          densest = span.n;
          dt = std::max<int64_t>(1, (span.last - span.first) / static_cast<int64_t>(span.n - 1));
        }
    const int64_t last = end_ > begin_ ? entries[end_ - 1].stamp_ns : window_start_ns_;
    period_ns_ = last - window_start_ns_ + dt;
  }
}

uint64_t ReplayPlan::total() const {
  if (config_.loops == 0) return 0;
  return static_cast<uint64_t>(size()) * static_cast<uint64_t>(config_.loops);
}

bool ReplayPlan::At(uint64_t k, Step* step) const {
  const std::size_t n = size();
  if (n == 0) return false;
  const uint64_t loop = k / n;
  if (config_.loops > 0 && loop >= static_cast<uint64_t>(config_.loops)) return false;
  step->entry = begin_ + static_cast<std::size_t>(k % n);
  step->loop = static_cast<int64_t>(loop);
  step->shift_ns = step->loop * period_ns_;
  step->offset_ns = recording_.entries()[step->entry].stamp_ns + step->shift_ns - window_start_ns_;
  return true;
}

}  // namespace tonus::replay
