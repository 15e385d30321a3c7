#pragma once
// Simulation of a Myo stream through BurstModel into StampReconstructor, for the stamp tests
// and the benchmark (tests/benchmarks only). The truth is each sample's sensor time.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "myo/burst_model.hpp"
#include "myo/stamps.hpp"

namespace tonus::myo::sim {

struct Scenario {
  double rate_hz = 200.0;            // nominal
  double clock_ppm = 0.0;            // sensor clock error (+: samples come slower)
  int per_notification = 2;          // samples per notification (EMG 2, IMU 1)
  double seconds = 20.0;             // s of stream
  int64_t host_jitter_ns = 200'000;  // uniform [0, this) scheduling delay on the host
  BurstPattern burst;
  // Lost stretches [from_s, to_s): notifications whose last sample falls inside are dropped.
  std::vector<std::pair<double, double>> lost;
  bool discontinuity_after_loss = false;  // call Discontinuity() (a reconnect) after each
  // Busy host [from_s, to_s): notifications ready inside arrive at to_s (a backlog, no loss).
  std::vector<std::pair<double, double>> late;
  // Single notifications lost and known to be (as the EMG characteristic rotation shows).
  std::vector<uint64_t> known_lost_notifications;
  StampConfig stamps;
};

struct SampleOut {
  uint64_t true_index = 0;  // index of the sample at the sensor
  int64_t true_ns = 0;      // sensor time
  int64_t arrival_ns = 0;
  int64_t stamp_ns = 0;
  uint64_t index = 0;  // the reconstructor's index (seq)
};

struct Result {
  std::vector<SampleOut> samples;
  StampStats stats;
  uint64_t lost_samples = 0;  // truly lost
};

inline Result Run(const Scenario& sc) {
  Result r;
  StampConfig cfg = sc.stamps;
  cfg.nominal_rate_hz = sc.rate_hz;
  StampReconstructor rec(cfg);
  BurstModel burst(sc.burst);
  std::mt19937_64 rng(sc.burst.seed * 7919 + 1);
  std::uniform_int_distribution<int64_t> jitter(0, std::max<int64_t>(0, sc.host_jitter_ns - 1));
  const double period = 1e9 / sc.rate_hz * (1.0 + sc.clock_ppm * 1e-6);
  const int n = sc.per_notification;
  const int64_t t0 = 1'700'000'000'000'000'000;
  const auto notifications = static_cast<uint64_t>(sc.seconds * sc.rate_hz / n);
  bool was_lost = false;
  int64_t last_arrival = 0;
  uint64_t known = 0;
  struct Pending {
    uint64_t j;
    int64_t arrival;
  };
  std::vector<Pending> pending;  // by reconstructor id
  StampedBatch out[StampReconstructor::kMaxHold + 1];
  const auto take = [&](int count) {
    for (int c = 0; c < count; ++c) {
      const Pending& p = pending.at(out[c].id);
      for (int i = 0; i < out[c].n; ++i) {
        SampleOut so;
        so.true_index = p.j * n + static_cast<uint64_t>(i);
        so.true_ns =
            t0 + static_cast<int64_t>(std::llround(static_cast<double>(so.true_index) * period));
        so.arrival_ns = p.arrival;
        so.stamp_ns = out[c].stamps[static_cast<std::size_t>(i)];
        so.index = out[c].first_index + static_cast<uint64_t>(i);
        r.samples.push_back(so);
      }
    }
  };
  for (uint64_t j = 0; j < notifications; ++j) {
    const uint64_t last = j * n + n - 1;
    const double t_last_s = static_cast<double>(last) * period * 1e-9;
    bool lost = false;
    for (const auto& l : sc.lost) lost = lost || (t_last_s >= l.first && t_last_s < l.second);
    const int64_t ready =
        t0 + static_cast<int64_t>(std::llround(static_cast<double>(last) * period));
    bool known_lost = false;
    for (uint64_t k : sc.known_lost_notifications) known_lost = known_lost || k == j;
    if (lost || known_lost) {
      r.lost_samples += n;
      if (known_lost) known += n;
      was_lost = was_lost || lost;
      continue;
    }
    if (was_lost && sc.discontinuity_after_loss) rec.Discontinuity();
    was_lost = false;
    int64_t arrival = burst.Delivery(ready - t0) + t0 + jitter(rng);
    for (const auto& l : sc.late)
      if (t_last_s >= l.first && t_last_s < l.second)
        arrival = std::max(arrival, t0 + static_cast<int64_t>(l.second * 1e9) + jitter(rng));
    arrival = std::max(arrival, last_arrival);  // one serial line: in order
    last_arrival = arrival;
    pending.push_back({j, arrival});
    int count = 0;
    rec.Add(arrival, n, known, out, &count);
    known = 0;
    take(count);
  }
  take(rec.Flush(out));
  r.stats = rec.stats();
  return r;
}

// Error statistics of stamps against the truth (ns), skipping the first `skip` samples.
struct ErrorStats {
  double mean = 0, rms_dev = 0, max_abs = 0;  // stamp - true
  double spacing_rms_dev = 0;                 // RMS of (stamp spacing - mean spacing)
  double arrival_spacing_rms_dev = 0;         // the same for raw arrivals (per sample)
};
inline ErrorStats Errors(const Result& r, std::size_t skip) {
  ErrorStats e;
  std::size_t n = 0;
  for (std::size_t i = skip; i < r.samples.size(); ++i) {
    const double d = static_cast<double>(r.samples[i].stamp_ns - r.samples[i].true_ns);
    e.mean += d;
    e.max_abs = std::max(e.max_abs, std::abs(d));
    ++n;
  }
  if (n == 0) return e;
  e.mean /= static_cast<double>(n);
  double sp = 0, sa = 0, msp = 0, msa = 0;
  std::size_t m = 0;
  for (std::size_t i = skip; i < r.samples.size(); ++i) {
    const double d = static_cast<double>(r.samples[i].stamp_ns - r.samples[i].true_ns);
    e.rms_dev += (d - e.mean) * (d - e.mean);
    if (i > skip && r.samples[i].true_index == r.samples[i - 1].true_index + 1) {
      msp += static_cast<double>(r.samples[i].stamp_ns - r.samples[i - 1].stamp_ns);
      msa += static_cast<double>(r.samples[i].arrival_ns - r.samples[i - 1].arrival_ns);
      ++m;
    }
  }
  e.rms_dev = std::sqrt(e.rms_dev / static_cast<double>(n));
  if (m == 0) return e;
  msp /= static_cast<double>(m);
  msa /= static_cast<double>(m);
  for (std::size_t i = skip + 1; i < r.samples.size(); ++i) {
    if (r.samples[i].true_index != r.samples[i - 1].true_index + 1) continue;
    const double ds = static_cast<double>(r.samples[i].stamp_ns - r.samples[i - 1].stamp_ns);
    const double da = static_cast<double>(r.samples[i].arrival_ns - r.samples[i - 1].arrival_ns);
    sp += (ds - msp) * (ds - msp);
    sa += (da - msa) * (da - msa);
  }
  e.spacing_rms_dev = std::sqrt(sp / static_cast<double>(m));
  e.arrival_spacing_rms_dev = std::sqrt(sa / static_cast<double>(m));
  return e;
}

}  // namespace tonus::myo::sim
