#pragma once
// Per-sample stamps from burst arrivals (docs/acquisition.md, "Stamps"). BLE delivers a
// sensor's notifications in bursts (one or more per connection event, some held back a few
// events); the host only knows when each notification arrived. The reconstructor turns
// arrival times into stamps at the sensor's own rate:
//
//   - sample k (a running index; a gap advances it by the samples lost) gets
//     s(k) = b + T k, T fitted by least squares to (k, arrival) of the last `window`
//     notifications (drift tracking: the sensor clock may run a few 100 ppm off the host's),
//     clamped to +-max_rate_error around the nominal period;
//   - b is the LOWER envelope: the smallest (arrival - T k) in the window, i.e. the least
//     delayed notification, so stamps never run ahead of arrival and the constant part of the
//     latency is taken out; b moves towards a new envelope by at most slew x T per sample, so
//     stamps stay monotonic and evenly spaced to within that slew;
//   - a notification arriving more than gap_periods periods later than the window's median
//     latency predicts is a gap (a stall: the sensor's samples in between were lost on the link);
//     the samples lost are estimated from the delay, the index jumps by them (no sample is
//     invented) and the fit restarts from this arrival, keeping T. Discontinuity() forces
//     that for the next notification (a reconnect).
// Time is int64 ns on any clock that does not jump (the service maps the steady clock to the
// system clock once at start). Pure; fixed storage, no allocation after construction.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace tonus::myo {

struct StampConfig {
  double nominal_rate_hz = 200.0;  // Hz, the sensor's nominal sample rate (> 0)
  int window = 2000;               // notifications in the fit, 8..kMaxWindow (EMG: 20 s)
  int min_fit_points = 100;        // notifications before T is fitted (nominal before), >= 2
  double max_rate_error = 0.02;    // fitted T within nominal x (1 +- this), 0..0.2
  double gap_periods = 3.0;        // a notification later than this many periods is a gap, > 0
  double slew = 0.02;              // envelope change per sample, fraction of T, (0, 1]
  bool IsValid(std::string* why) const;
};

struct StampStats {
  uint64_t samples = 0;        // samples stamped
  uint64_t notifications = 0;  // batches seen
  uint64_t gaps = 0;           // gaps detected (incl. discontinuities with samples lost)
  uint64_t missing = 0;        // samples estimated lost in gaps (never published)
  double rate_hz = 0.0;        // current fitted rate
  double jitter_ns = 0.0;      // RMS of arrival - stamp - mean, over the window
  double latency_ns = 0.0;     // median (arrival - stamp) over the window
};

class StampReconstructor {
 public:
  static constexpr int kMaxWindow = 4096;
  explicit StampReconstructor(const StampConfig& config);

  // One notification of n >= 1 consecutive samples (oldest first), arriving at arrival_ns.
  // Writes n stamps to stamps[0..n-1] and returns the index of the first sample (the caller's
  // seq); *missing_before = samples lost just before it (0 normally).
  uint64_t Add(int64_t arrival_ns, int n, int64_t* stamps, uint64_t* missing_before);
  // The next notification starts a new segment (after a reconnect): samples lost are
  // estimated from the time since the last one.
  void Discontinuity() { discontinuity_ = true; }
  // `samples` are known lost just before the next notification (e.g. the Myo's EMG
  // characteristic rotation skipped one): the index jumps by them, the fit is kept.
  void Skip(uint64_t samples) {
    if (samples == 0) return;
    next_index_ += samples;
    ++stats_.gaps;
    stats_.missing += samples;
  }
  const StampStats& stats() const { return stats_; }
  double period_ns() const { return period_ns_; }

 private:
  void Restart(int64_t arrival_ns, uint64_t last_index, double latency_ns);
  void Fit();
  double MedianResidual() const;

  StampConfig config_;
  double nominal_ns_;
  double period_ns_;
  // Ring of (index of the notification's last sample, arrival), relative to origin_ns_.
  std::array<double, kMaxWindow> k_{}, a_{};
  mutable std::array<double, kMaxWindow> scratch_{};
  int count_ = 0, head_ = 0;
  int64_t origin_ns_ = 0;
  double b_ = 0.0;                   // offset in use (ns, relative to origin)
  double b_env_ = 0.0;               // lower envelope of the window
  double restart_latency_ns_ = 0.0;  // median latency before the last restart
  uint64_t next_index_ = 0;
  int64_t last_stamp_ = 0;
  bool started_ = false, discontinuity_ = false;
  StampStats stats_;
};

}  // namespace tonus::myo
