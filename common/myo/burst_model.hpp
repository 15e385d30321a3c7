#pragma once
// A BLE-like delivery pattern (the emulator's, and the stamp tests' and benchmark's): a
// notification that is ready at time t leaves at the next connection event (every
// interval_ns), unless that event is lost (probability skip_probability, seeded; at most
// max_skips in a row, as link-layer retransmission recovers then), in which case it waits for
// the following one. So latency is in [0, (1 + max_skips) x interval) and notifications come
// in bursts of the ones that became ready in between.
#include <cstdint>
#include <random>

namespace tonus::myo {

struct BurstPattern {
  int64_t interval_ns = 7'500'000;  // ns, BLE connection interval (Myo: 7.5 ms)
  double skip_probability = 0.1;    // a connection event carries nothing, [0, 1)
  int max_skips = 1;                // lost events in a row, >= 0
  uint64_t seed = 1;
};

class BurstModel {
 public:
  explicit BurstModel(const BurstPattern& p, int64_t origin_ns = 0)
      : p_(p), origin_ns_(origin_ns), rng_(p.seed) {}
  // When a notification ready at ready_ns is delivered (non-decreasing for non-decreasing
  // ready times).
  int64_t Delivery(int64_t ready_ns) {
    int64_t m = (ready_ns - origin_ns_ + p_.interval_ns - 1) / p_.interval_ns;
    if (m < 0) m = 0;
    if (m <= last_event_) return origin_ns_ + last_event_ * p_.interval_ns;  // same burst
    int skips = 0;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    while (skips < p_.max_skips && u(rng_) < p_.skip_probability) {
      ++m;
      ++skips;
    }
    last_event_ = m;
    return origin_ns_ + m * p_.interval_ns;
  }

 private:
  BurstPattern p_;
  int64_t origin_ns_;
  std::mt19937_64 rng_;
  int64_t last_event_ = -1;
};

}  // namespace tonus::myo
