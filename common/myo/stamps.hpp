#pragma once
// Per-sample stamps from burst arrivals (docs/acquisition.md, "Stamps"). BLE delivers a
// sensor's notifications in bursts (one or more per connection event, some held back a few
// events), and the host may read them late when it is busy; it only knows when each
// notification arrived. The reconstructor turns arrival times into stamps at the sensor's rate:
//
//   - sample k (a running index; a gap advances it by the samples lost) gets
//     s(k) = b + T k, T fitted by least squares to (k, arrival) of the last `window`
//     notifications (drift tracking: the sensor clock may run a few 100 ppm off the host's),
//     clamped to +-max_rate_error around the nominal period;
//   - b is the LOWER envelope: the smallest (arrival - T k) in the window, i.e. the least
//     delayed notification, so stamps never run ahead of arrival and the constant part of the
//     latency is taken out; b moves towards a new envelope by at most slew x T per sample, so
//     stamps stay monotonic and evenly spaced to within that slew;
//   - a notification later than gap_periods periods beyond the window's median latency is
//     suspect: a stall with samples lost on the link, or only a late delivery (a busy host reads
//     a backlog). It and the next ones are held (up to `hold` notifications, or until Flush())
//     and then decided on the least late of them: when even that one is beyond gap_periods,
//     samples were lost; their number is estimated from that lateness in whole multiples of
//     `loss_quantum` samples (the index jumps by them, the fit restarts there, T kept); else
//     the backlog caught up and nothing was lost. Samples are never invented.
//   - Discontinuity() (a reconnect) makes the next notifications be decided the same way, with
//     the loss rounded to whole notifications.
// Known losses (e.g. the Myo's EMG characteristic rotation skipped) are passed with each
// notification. Time is int64 ns on a clock that does not jump (the service maps the steady
// clock to the system clock once). Pure; fixed storage, no allocation after construction.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace tonus::myo {

struct StampConfig {
  double nominal_rate_hz = 200.0;  // Hz, the sensor's nominal sample rate (> 0)
  int window = 2000;               // notifications in the fit, 8..kMaxWindow (EMG: 20 s)
  int min_fit_points = 200;        // notifications before T is fitted (nominal before), >= 2
  double max_rate_error = 0.001;   // fitted T within nominal x (1 +- this), 0..0.2 (crystals:
                                   // a few 100 ppm; a tight bound keeps a burst from tilting T)
  double gap_periods = 3.0;        // later than this many periods beyond the median: suspect
  double slew = 0.02;              // envelope change per sample, fraction of T, (0, 1]
  int hold = 16;                   // suspect notifications held before deciding, 1..kMaxHold
  int loss_quantum = 1;            // samples lost come in multiples of this (EMG: 8 = 4 x 2,
                                   // as the 4-characteristic rotation shows smaller losses), >= 1
  bool IsValid(std::string* why) const;
};

struct StampStats {
  uint64_t samples = 0;        // samples stamped
  uint64_t notifications = 0;  // batches stamped
  uint64_t gaps = 0;           // gaps (stretches with samples lost)
  uint64_t missing = 0;        // samples estimated lost in gaps (never published)
  uint64_t late = 0;           // suspect stretches that turned out late, not lost
  double rate_hz = 0.0;        // current fitted rate
  double jitter_ns = 0.0;      // RMS of arrival - stamp - mean, over the window
  double latency_ns = 0.0;     // median (arrival - stamp) over the window
};

// One stamped notification.
struct StampedBatch {
  uint64_t id = 0;              // the id Add() returned for it
  uint64_t first_index = 0;     // index (seq) of its first sample
  uint64_t missing_before = 0;  // samples lost just before it
  int n = 0;
  std::array<int64_t, 4> stamps{};
};

class StampReconstructor {
 public:
  static constexpr int kMaxWindow = 4096;
  static constexpr int kMaxHold = 64;
  static constexpr int kMaxPerNotification = 4;
  explicit StampReconstructor(const StampConfig& config);

  // One notification of n (1..4) consecutive samples, oldest first, arriving at arrival_ns,
  // after known_lost samples that are known to be lost. Returns its id (0, 1, 2, ...). Writes
  // the notifications stamped by this call, in order, to out[0..returned count-1] (at most
  // kMaxHold + 1 entries): usually just this one, none while a suspect stretch is held, or all
  // held ones when it is decided.
  uint64_t Add(int64_t arrival_ns, int n, uint64_t known_lost, StampedBatch* out, int* count);
  // Decides and stamps whatever is held (end of stream, or held for too long). Returns how
  // many were written to out.
  int Flush(StampedBatch* out);
  int held() const { return held_; }
  int64_t held_since_ns() const { return held_ > 0 ? hold_[0].arrival : 0; }
  void Discontinuity() { discontinuity_ = true; }
  const StampStats& stats() const { return stats_; }
  double period_ns() const { return period_ns_; }

 private:
  struct Held {
    int64_t arrival;
    int n;
    uint64_t known_lost;
    uint64_t id;
  };
  void Restart(int64_t arrival_ns, uint64_t last_index, double latency_ns);
  void Fit();
  double MedianResidual() const;
  double Lateness(int64_t arrival_ns, uint64_t last_index) const;
  int Resolve(StampedBatch* out);
  void Stamp(const Held& h, uint64_t missing, bool restart, double lead, StampedBatch* out);
  void UpdateStats();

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
  double floor_ = 0.0;               // envelope bound while held notifications enter
  int floor_left_ = 0;               // held notifications still to enter the window
  uint64_t next_index_ = 0;
  uint64_t next_id_ = 0;
  int64_t last_stamp_ = 0;
  bool started_ = false, discontinuity_ = false;
  std::array<Held, kMaxHold> hold_{};
  int held_ = 0;
  StampStats stats_;
};

}  // namespace tonus::myo
