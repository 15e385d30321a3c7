#include "admittance/link_delay.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tonus::admittance {

bool LinkDelayConfig::IsValid(std::string* why) const {
  std::ostringstream m;
  if (!(std::isfinite(window_s) && window_s >= 0.01 && window_s <= 60.0))
    m << "link_delay.window_s = " << window_s << " must be in [0.01, 60] s";
  else if (!(std::isfinite(max_plausible_s) && max_plausible_s > 0.0 && max_plausible_s <= 10.0))
    m << "link_delay.max_plausible_s = " << max_plausible_s << " must be in (0, 10] s";
  else if (!(std::isfinite(clock_tolerance_s) && clock_tolerance_s >= 0.0 &&
             clock_tolerance_s <= 1.0))
    m << "link_delay.clock_tolerance_s = " << clock_tolerance_s << " must be in [0, 1] s";
  else if (!(std::isfinite(resolution_s) && resolution_s > 0.0 && resolution_s <= 0.1))
    m << "link_delay.resolution_s = " << resolution_s << " must be in (0, 0.1] s";
  else
    return true;
  if (why != nullptr) *why = m.str();
  return false;
}

LinkDelayEstimator::LinkDelayEstimator(const LinkDelayConfig& config) : config_(config) {
  bucket_ns_ = std::max<int64_t>(1, static_cast<int64_t>(config_.window_s * 1e9 / kBuckets));
  bucket_index_.fill(-1);
  bucket_max_.fill(0.0);
}

int64_t LinkDelayEstimator::BucketOf(int64_t now_ns) const {
  // Floor division, so negative clocks (tests) bucket like positive ones.
  return now_ns >= 0 ? now_ns / bucket_ns_ : -((-now_ns + bucket_ns_ - 1) / bucket_ns_);
}

void LinkDelayEstimator::Add(int64_t now_ns, double age_s) {
  if (!config_.enabled || !std::isfinite(age_s) || age_s < -config_.clock_tolerance_s ||
      age_s > config_.max_plausible_s) {
    ++rejected_;
    return;
  }
  ++used_;
  const int64_t b = BucketOf(now_ns);
  const std::size_t slot = static_cast<std::size_t>(((b % kBuckets) + kBuckets) % kBuckets);
  if (bucket_index_[slot] != b) {
    bucket_index_[slot] = b;
    bucket_max_[slot] = 0.0;
  }
  bucket_max_[slot] = std::max(bucket_max_[slot], std::max(age_s, 0.0));
}

double LinkDelayEstimator::DelayS(int64_t now_ns) const {
  const int64_t b = BucketOf(now_ns);
  double worst = 0.0;
  for (std::size_t i = 0; i < kBuckets; ++i)
    if (bucket_index_[i] > b - kBuckets && bucket_index_[i] <= b)
      worst = std::max(worst, bucket_max_[i]);
  if (worst <= 0.0) return 0.0;
  return std::ceil(worst / config_.resolution_s - 1e-9) * config_.resolution_s;
}

}  // namespace tonus::admittance
