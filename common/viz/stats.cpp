#include "viz/stats.hpp"

#include <algorithm>
#include <cmath>

namespace tonus::viz {

void RateMeter::Add(int64_t now_ns) {
  arrivals_.push_back(now_ns);
  last_ns_ = now_ns;
  ++total_;
  // Bounded memory even when nobody asks for the rate.
  while (!arrivals_.empty() && arrivals_.front() <= now_ns - window_ns_) arrivals_.pop_front();
}

double RateMeter::RateHz(int64_t now_ns) {
  while (!arrivals_.empty() && arrivals_.front() <= now_ns - window_ns_) arrivals_.pop_front();
  return static_cast<double>(arrivals_.size()) * 1e9 / static_cast<double>(window_ns_);
}

int LatencyHistogram::Bin(int64_t ns) {
  if (ns <= 1000) return 0;
  const double octaves = std::log2(static_cast<double>(ns) / 1000.0);
  const int bin = static_cast<int>(std::ceil(octaves * kBinsPerOctave));
  return std::clamp(bin, 0, kBins - 1);
}

int64_t LatencyHistogram::UpperEdge(int bin) {
  return static_cast<int64_t>(
      std::llround(1000.0 * std::exp2(static_cast<double>(bin) / kBinsPerOctave)));
}

void LatencyHistogram::Add(int64_t latency_ns) {
  latency_ns = std::max<int64_t>(latency_ns, 0);
  ++bins_[static_cast<std::size_t>(Bin(latency_ns))];
  ++count_;
  max_ns_ = std::max(max_ns_, latency_ns);
}

int64_t LatencyHistogram::Percentile(double q) const {
  if (count_ == 0) return 0;
  const double target = std::clamp(q, 0.0, 1.0) * static_cast<double>(count_);
  uint64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[static_cast<std::size_t>(b)];
    if (static_cast<double>(seen) >= target && seen > 0) return std::min(UpperEdge(b), max_ns_);
  }
  return max_ns_;
}

}  // namespace tonus::viz
