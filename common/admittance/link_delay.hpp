#pragma once
// The delay of the robot loop the retuner can measure (issue 9 §3): the age of the robot state
// when it reaches the retuner, on the clock both hosts share (the sensor stamp of robot/state is
// the robot's clock; hosts synchronised by PTP or NTP, or namespaces of one host). The stability
// check then uses T = configured loop delay (the robot's own actuation and measurement delay) +
// the measured link delay, so a slower network shrinks the margin the retuner reports instead of
// being ignored. Ages that cannot be a link delay (negative beyond the clock tolerance, or
// beyond max_plausible_s: a replay of recorded stamps, an unsynchronised clock) are counted and
// not used; with no usable age in the window the measured delay is 0 (the configured one alone).

#include <array>
#include <cstdint>
#include <string>

namespace tonus::admittance {

struct LinkDelayConfig {
  bool enabled = true;               // false: the check uses the configured loop delay only
  double window_s = 1.0;             // s, the delay is the largest usable age seen this long ago
  double max_plausible_s = 0.2;      // s, older ages are not a link delay (recorded stamps)
  double clock_tolerance_s = 0.002;  // s, ages down to -this count as 0 (clock offset)
  double resolution_s = 0.0005;      // s, the delay moves in steps of this (the check is cached)
  bool IsValid(std::string* why) const;
};

class LinkDelayEstimator {
 public:
  explicit LinkDelayEstimator(const LinkDelayConfig& config);
  // One sample's age (s) observed at now_ns (steady or system clock: only differences matter).
  // Never throws, never allocates.
  void Add(int64_t now_ns, double age_s);
  // s, the largest usable age of the last window_s, rounded up to resolution_s; 0 when none.
  double DelayS(int64_t now_ns) const;
  uint64_t used() const { return used_; }
  uint64_t rejected() const { return rejected_; }

 private:
  static constexpr int kBuckets = 10;  // the window in tenths: the max forgets within 10 %
  int64_t BucketOf(int64_t now_ns) const;
  LinkDelayConfig config_;
  int64_t bucket_ns_ = 1;
  std::array<int64_t, kBuckets> bucket_index_{};  // which tenth each slot holds (-1: none)
  std::array<double, kBuckets> bucket_max_{};     // s
  uint64_t used_ = 0;
  uint64_t rejected_ = 0;
};

}  // namespace tonus::admittance
