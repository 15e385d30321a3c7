#pragma once
// Small counters tonus-viz reports: arrival rates per stream and latency percentiles. Times are
// int64 ns of one monotonic clock (the caller's steady clock).

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>

namespace tonus::viz {

// Samples per second over the last `window_ns` of arrivals (count in the window / window).
class RateMeter {
 public:
  explicit RateMeter(int64_t window_ns = 1'000'000'000) : window_ns_(window_ns) {}
  void Add(int64_t now_ns);
  double RateHz(int64_t now_ns);  // drops arrivals older than the window
  int64_t last_ns() const { return last_ns_; }
  uint64_t total() const { return total_; }

 private:
  int64_t window_ns_;
  std::deque<int64_t> arrivals_;
  int64_t last_ns_ = -1;
  uint64_t total_ = 0;
};

// Latency histogram with fixed logarithmic bins (8 per factor of 2, from 1 us to ~67 s):
// a percentile is the upper edge of its bin, so it is at most 9 % above the true value.
class LatencyHistogram {
 public:
  static constexpr int kBinsPerOctave = 8;
  static constexpr int kOctaves = 26;  // 1 us * 2^26 = 67 s
  static constexpr int kBins = kBinsPerOctave * kOctaves + 1;
  void Add(int64_t latency_ns);
  uint64_t count() const { return count_; }
  // q in [0, 1]; ns; 0 when empty.
  int64_t Percentile(double q) const;
  int64_t max_ns() const { return max_ns_; }

 private:
  static int Bin(int64_t ns);
  static int64_t UpperEdge(int bin);
  std::array<uint64_t, kBins> bins_{};
  uint64_t count_ = 0;
  int64_t max_ns_ = 0;
};

}  // namespace tonus::viz
