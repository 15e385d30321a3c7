#pragma once
// How much the estimates of two runs of the same recording differ (tonus-bench pipeline: replay
// mode against live mode; integration_live_mode_test). Estimates are matched by a per-sample
// key: the stamp (both runs stamp a stiffness with its upper-arm IMU sample's stamp) when
// neither run restamps; under --restamp (stamps shifted by one constant per run, and the IMU
// stamps too regular to find that shift) the upper-arm IMU sample's seq, which the replay takes
// from the recording. Header-only; plain structs.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "messages/messages.hpp"

namespace tonus::bench {

struct EstimatePoint {
  int64_t stamp_ns = 0;       // the matching key (see above)
  std::array<double, 9> k{};  // N/m, row-major 3x3
  double p = 0.0;             // co-activation index used
  bool valid = false;
};

inline EstimatePoint ToPoint(const msg::ArmStiffness& s) {
  return EstimatePoint{s.stamp_ns, s.k, s.p, s.valid};
}

struct EstimateComparison {
  std::size_t a_count = 0, b_count = 0;          // estimates of each run
  std::size_t a_valid = 0, b_valid = 0;          // ... valid
  std::size_t matched = 0;                       // stamps present in both runs
  std::size_t both_valid = 0;                    // matched and valid in both
  std::size_t validity_differs = 0;              // matched, valid in one run only
  int64_t shift_ns = 0;                          // b stamp - a stamp of the same sample
  double dk_median = NAN, dk_max = NAN;          // N/m, ||K_b - K_a||_F over both_valid
  double dk_rel_median = NAN, dk_rel_max = NAN;  // 1, ||K_b - K_a||_F / ||K_a||_F
  double dp_median = NAN, dp_max = NAN;          // 1, |p_b - p_a| over both_valid

  std::string Summary(const char* a = "replay", const char* b = "live") const {
    std::ostringstream s;
    s << "estimates " << a << " vs " << b << " mode: " << a_count << " / " << b_count << " ("
      << a_valid << " / " << b_valid << " valid), " << matched << " matched stamps, " << both_valid
      << " valid in both, " << validity_differs << " valid in one only | |dK|_F N/m: "
      << "median " << dk_median << " max " << dk_max << " | |dK|_F/|K|_F: median " << dk_rel_median
      << " max " << dk_rel_max << " | |dp|: median " << dp_median << " max " << dp_max;
    return s.str();
  }
};

namespace detail {
inline double MedianOf(std::vector<double> v) {
  if (v.empty()) return NAN;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
inline double MaxOf(const std::vector<double>& v) {
  return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}
}  // namespace detail

// Matches b's estimates to a's by key (EstimatePoint::stamp_ns: the sensor stamp when both runs
// share it, else another per-sample key such as the IMU sample's seq).
inline EstimateComparison CompareEstimates(const std::vector<EstimatePoint>& a,
                                           const std::vector<EstimatePoint>& b) {
  EstimateComparison c;
  c.a_count = a.size();
  c.b_count = b.size();
  for (const auto& e : a) c.a_valid += e.valid;
  for (const auto& e : b) c.b_valid += e.valid;
  std::unordered_map<int64_t, const EstimatePoint*> by_stamp;
  for (const auto& e : a) by_stamp[e.stamp_ns] = &e;  // a re-sent stamp: the last one
  std::vector<double> dk, dk_rel, dp;
  for (const auto& e : b) {
    const auto it = by_stamp.find(e.stamp_ns);
    if (it == by_stamp.end()) continue;
    ++c.matched;
    const EstimatePoint& r = *it->second;
    if (r.valid != e.valid) ++c.validity_differs;
    if (!(r.valid && e.valid)) continue;
    ++c.both_valid;
    double d2 = 0.0, n2 = 0.0;
    for (std::size_t i = 0; i < 9; ++i) {
      d2 += (e.k[i] - r.k[i]) * (e.k[i] - r.k[i]);
      n2 += r.k[i] * r.k[i];
    }
    dk.push_back(std::sqrt(d2));
    dk_rel.push_back(n2 > 0.0 ? std::sqrt(d2 / n2) : 0.0);
    dp.push_back(std::abs(e.p - r.p));
  }
  c.dk_median = detail::MedianOf(dk);
  c.dk_max = detail::MaxOf(dk);
  c.dk_rel_median = detail::MedianOf(dk_rel);
  c.dk_rel_max = detail::MaxOf(dk_rel);
  c.dp_median = detail::MedianOf(dp);
  c.dp_max = detail::MaxOf(dp);
  return c;
}

}  // namespace tonus::bench
