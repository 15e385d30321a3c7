#include "myo/stamps.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tonus::myo {

bool StampConfig::IsValid(std::string* why) const {
  std::ostringstream s;
  if (!(nominal_rate_hz > 0.0))
    s << "nominal_rate_hz = " << nominal_rate_hz << " must be > 0";
  else if (window < 8 || window > StampReconstructor::kMaxWindow)
    s << "window = " << window << " must be in [8, " << StampReconstructor::kMaxWindow << "]";
  else if (min_fit_points < 2 || min_fit_points > window)
    s << "min_fit_points = " << min_fit_points << " must be in [2, window = " << window << "]";
  else if (!(max_rate_error >= 0.0 && max_rate_error <= 0.2))
    s << "max_rate_error = " << max_rate_error << " must be in [0, 0.2]";
  else if (!(gap_periods > 0.0))
    s << "gap_periods = " << gap_periods << " must be > 0";
  else if (!(slew > 0.0 && slew <= 1.0))
    s << "slew = " << slew << " must be in (0, 1]";
  if (why != nullptr) *why = s.str();
  return s.str().empty();
}

StampReconstructor::StampReconstructor(const StampConfig& config)
    : config_(config), nominal_ns_(1e9 / config.nominal_rate_hz), period_ns_(nominal_ns_) {}

void StampReconstructor::Restart(int64_t arrival_ns, uint64_t last_index, double latency_ns) {
  origin_ns_ = arrival_ns;
  count_ = 0;
  head_ = 0;
  restart_latency_ns_ = latency_ns;
  b_env_ = -period_ns_ * static_cast<double>(last_index) - latency_ns;
  b_ = b_env_;
}

void StampReconstructor::Fit() {
  if (count_ >= config_.min_fit_points) {
    double mk = 0, ma = 0;
    for (int i = 0; i < count_; ++i) {
      mk += k_[static_cast<std::size_t>(i)];
      ma += a_[static_cast<std::size_t>(i)];
    }
    mk /= count_;
    ma /= count_;
    double skk = 0, ska = 0;
    for (int i = 0; i < count_; ++i) {
      const double dk = k_[static_cast<std::size_t>(i)] - mk;
      skk += dk * dk;
      ska += dk * (a_[static_cast<std::size_t>(i)] - ma);
    }
    if (skk > 0) {
      const double lo = nominal_ns_ * (1.0 - config_.max_rate_error);
      const double hi = nominal_ns_ * (1.0 + config_.max_rate_error);
      const double t = std::clamp(ska / skk, lo, hi);
      // Keep the stamp of the next sample continuous across the change of slope.
      b_ += (period_ns_ - t) * static_cast<double>(next_index_);
      period_ns_ = t;
    }
  }
  double env = a_[0] - period_ns_ * k_[0];
  for (int i = 1; i < count_; ++i)
    env = std::min(env,
                   a_[static_cast<std::size_t>(i)] - period_ns_ * k_[static_cast<std::size_t>(i)]);
  // Right after a restart the few arrivals seen are each later than the least delayed one by
  // about the median latency of before: of k arrivals spread over twice the median, the
  // earliest is expected 2 median / (k + 1) above the envelope.
  b_env_ = env - 2.0 * restart_latency_ns_ / (count_ + 1);
}

double StampReconstructor::MedianResidual() const {
  if (count_ == 0) return 0.0;
  for (int i = 0; i < count_; ++i)
    scratch_[static_cast<std::size_t>(i)] =
        a_[static_cast<std::size_t>(i)] - b_env_ - period_ns_ * k_[static_cast<std::size_t>(i)];
  auto* mid = scratch_.begin() + count_ / 2;
  std::nth_element(scratch_.begin(), mid, scratch_.begin() + count_);
  return *mid;
}

uint64_t StampReconstructor::Add(int64_t arrival_ns, int n, int64_t* stamps,
                                 uint64_t* missing_before) {
  if (n < 1) n = 1;
  uint64_t missing = 0;
  bool restarted = false;
  if (!started_) {
    started_ = true;
    discontinuity_ = false;
    Restart(arrival_ns, next_index_ + static_cast<uint64_t>(n) - 1, 0.0);
    restarted = true;
  } else {
    const double a = static_cast<double>(arrival_ns - origin_ns_);
    const double last_k = static_cast<double>(next_index_ + static_cast<uint64_t>(n) - 1);
    const double median = MedianResidual();
    const double excess = a - (b_env_ + period_ns_ * last_k) - median;
    if (discontinuity_ || excess > config_.gap_periods * period_ns_) {
      // Whole notifications are lost on a link, so the estimate is a multiple of n.
      const double batches = std::round(excess / (period_ns_ * n));
      missing = batches > 0 ? static_cast<uint64_t>(batches) * static_cast<uint64_t>(n) : 0;
      if (missing > 0) {
        ++stats_.gaps;
        stats_.missing += missing;
      }
      next_index_ += missing;
      discontinuity_ = false;
      Restart(arrival_ns, next_index_ + static_cast<uint64_t>(n) - 1, median);
      restarted = true;
    }
  }
  const uint64_t first = next_index_;
  const double a = static_cast<double>(arrival_ns - origin_ns_);
  const std::size_t slot = static_cast<std::size_t>(head_);
  k_[slot] = static_cast<double>(first + static_cast<uint64_t>(n) - 1);
  a_[slot] = a;
  head_ = (head_ + 1) % config_.window;
  count_ = std::min(count_ + 1, config_.window);
  Fit();
  if (restarted) {
    b_ = b_env_;
  } else {
    const double step = config_.slew * period_ns_ * n;
    b_ += std::clamp(b_env_ - b_, -step, step);
  }
  for (int i = 0; i < n; ++i) {
    const double k = static_cast<double>(first + static_cast<uint64_t>(i));
    int64_t s = origin_ns_ + static_cast<int64_t>(std::llround(b_ + period_ns_ * k));
    s = std::min(s, arrival_ns);                               // never ahead of arrival
    if (stats_.samples > 0) s = std::max(s, last_stamp_ + 1);  // strictly increasing
    stamps[i] = s;
    last_stamp_ = s;
    ++stats_.samples;
  }
  next_index_ = first + static_cast<uint64_t>(n);
  ++stats_.notifications;
  // Statistics over the window.
  double mean = 0, sq = 0;
  for (int i = 0; i < count_; ++i) {
    const double r =
        a_[static_cast<std::size_t>(i)] - b_env_ - period_ns_ * k_[static_cast<std::size_t>(i)];
    mean += r;
    sq += r * r;
  }
  mean /= count_;
  stats_.jitter_ns = std::sqrt(std::max(0.0, sq / count_ - mean * mean));
  stats_.latency_ns = MedianResidual();
  stats_.rate_hz = 1e9 / period_ns_;
  if (missing_before != nullptr) *missing_before = missing;
  return first;
}

}  // namespace tonus::myo
