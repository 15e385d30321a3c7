#include "myo/stamps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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
  else if (hold < 1 || hold > StampReconstructor::kMaxHold)
    s << "hold = " << hold << " must be in [1, " << StampReconstructor::kMaxHold << "]";
  else if (loss_quantum < 1)
    s << "loss_quantum = " << loss_quantum << " must be >= 1";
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
  const auto at = [](const std::array<double, kMaxWindow>& v, int i) {
    return v[static_cast<std::size_t>(i)];
  };
  if (count_ >= config_.min_fit_points) {
    double mk = 0, ma = 0;
    for (int i = 0; i < count_; ++i) {
      mk += at(k_, i);
      ma += at(a_, i);
    }
    mk /= count_;
    ma /= count_;
    double skk = 0, ska = 0;
    for (int i = 0; i < count_; ++i) {
      const double dk = at(k_, i) - mk;
      skk += dk * dk;
      ska += dk * (at(a_, i) - ma);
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
  double env = at(a_, 0) - period_ns_ * at(k_, 0);
  for (int i = 1; i < count_; ++i) env = std::min(env, at(a_, i) - period_ns_ * at(k_, i));
  // Right after a restart the few arrivals seen are each later than the least delayed one by
  // about the median latency of before: of k arrivals spread over twice the median, the
  // earliest is expected 2 median / (k + 1) above the envelope.
  b_env_ = env - 2.0 * restart_latency_ns_ / (count_ + 1);
  // After a restart on held notifications, the least delayed of them bounds the envelope
  // until all of them are in the window.
  if (floor_left_ > 0) b_env_ = std::min(b_env_, floor_);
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

double StampReconstructor::Lateness(int64_t arrival_ns, uint64_t last_index) const {
  return static_cast<double>(arrival_ns - origin_ns_) -
         (b_env_ + period_ns_ * static_cast<double>(last_index)) - MedianResidual();
}

void StampReconstructor::UpdateStats() {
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
}

void StampReconstructor::Stamp(const Held& h, uint64_t missing, bool restart, double lead,
                               StampedBatch* out) {
  const uint64_t lost = h.known_lost + missing;
  if (lost > 0) {
    ++stats_.gaps;
    stats_.missing += lost;
    next_index_ += lost;
  }
  const uint64_t n = static_cast<uint64_t>(h.n);
  if (!started_ || restart) {
    // Anchored on this arrival; Resolve() passes how much less delayed the notifications held
    // with it were (lead), so the anchor is the least delayed of them: no median to subtract.
    Restart(h.arrival, next_index_ + n - 1, 0.0);
    started_ = true;
  }
  const uint64_t first = next_index_;
  const std::size_t slot = static_cast<std::size_t>(head_);
  k_[slot] = static_cast<double>(first + n - 1);
  a_[slot] = static_cast<double>(h.arrival - origin_ns_);
  head_ = (head_ + 1) % config_.window;
  count_ = std::min(count_ + 1, config_.window);
  Fit();
  if (restart || count_ == 1) {
    b_ = b_env_ - lead;  // lead: how much less delayed the notifications held with it were
    floor_ = b_;
  } else {
    // Faster while the window fills after a (re)start: the envelope is still being found.
    const double slew = count_ < config_.min_fit_points ? 5 * config_.slew : config_.slew;
    const double step = slew * period_ns_ * h.n;
    b_ += std::clamp(b_env_ - b_, -step, step);
  }
  out->id = h.id;
  out->first_index = first;
  out->missing_before = lost;
  out->n = h.n;
  for (int i = 0; i < h.n; ++i) {
    const double k = static_cast<double>(first + static_cast<uint64_t>(i));
    int64_t s = origin_ns_ + static_cast<int64_t>(std::llround(b_ + period_ns_ * k));
    s = std::min(s, h.arrival);                                // never ahead of arrival
    if (stats_.samples > 0) s = std::max(s, last_stamp_ + 1);  // strictly increasing
    out->stamps[static_cast<std::size_t>(i)] = s;
    last_stamp_ = s;
    ++stats_.samples;
  }
  next_index_ = first + n;
  if (floor_left_ > 0) --floor_left_;
  ++stats_.notifications;
  UpdateStats();
}

int StampReconstructor::Resolve(StampedBatch* out) {
  if (held_ == 0) return 0;
  // Lateness of each held notification if nothing but the known losses happened. A loss
  // before notification j leaves every later one late too, a backlog catches up: so the loss
  // is at the first j whose suffix (j and all after it) is late beyond gap_periods, and its
  // size is that suffix's least lateness.
  std::array<double, kMaxHold> late{};
  uint64_t index = next_index_;
  for (int i = 0; i < held_; ++i) {
    const Held& h = hold_[static_cast<std::size_t>(i)];
    index += h.known_lost;
    late[static_cast<std::size_t>(i)] = Lateness(h.arrival, index + static_cast<uint64_t>(h.n) - 1);
    index += static_cast<uint64_t>(h.n);
  }
  for (int i = held_ - 2; i >= 0; --i)
    late[static_cast<std::size_t>(i)] =
        std::min(late[static_cast<std::size_t>(i)], late[static_cast<std::size_t>(i + 1)]);
  // The very first notifications are held too: the first may come late (a backlog while the
  // armband was being configured), so the start anchors on the least delayed of them.
  const bool first = !started_;
  const bool reconnect = discontinuity_ || first;
  int j = reconnect ? 0 : held_;  // where the loss (or restart) is
  if (!reconnect)
    for (int i = 0; i < held_ && j == held_; ++i)
      if (late[static_cast<std::size_t>(i)] > config_.gap_periods * period_ns_) j = i;
  uint64_t missing = 0;
  if (!first && j < held_) {
    const int q = reconnect ? hold_[0].n : config_.loss_quantum;
    const double batches = std::round(late[static_cast<std::size_t>(j)] / (period_ns_ * q));
    if (batches > 0) missing = static_cast<uint64_t>(batches) * static_cast<uint64_t>(q);
  }
  if (j > 0) ++stats_.late;  // held for lateness, then caught up
  for (int i = 0; i < held_; ++i) {
    const Held& h = hold_[static_cast<std::size_t>(i)];
    double lead = 0.0;
    if (i == j) {
      // A restart anchors on the least delayed of the notifications held from j on.
      uint64_t k = next_index_ + h.known_lost + missing;
      const double ref = -period_ns_ * static_cast<double>(k + static_cast<uint64_t>(h.n) - 1);
      k += static_cast<uint64_t>(h.n);
      for (int m = i + 1; m < held_; ++m) {
        const Held& o = hold_[static_cast<std::size_t>(m)];
        k += o.known_lost;
        const double v = static_cast<double>(o.arrival - h.arrival) -
                         period_ns_ * static_cast<double>(k + static_cast<uint64_t>(o.n) - 1);
        lead = std::max(lead, ref - v);
        k += static_cast<uint64_t>(o.n);
      }
    }
    if (i == j) floor_left_ = held_ - j;
    Stamp(h, i == j ? missing : 0, i == j, lead, &out[i]);
  }
  const int n = held_;
  held_ = 0;
  discontinuity_ = false;
  return n;
}

uint64_t StampReconstructor::Add(int64_t arrival_ns, int n, uint64_t known_lost, StampedBatch* out,
                                 int* count) {
  const Held h{arrival_ns, std::clamp(n, 1, kMaxPerNotification), known_lost, next_id_++};
  *count = 0;
  if (held_ == 0 && started_ && !discontinuity_ &&
      Lateness(arrival_ns, next_index_ + known_lost + static_cast<uint64_t>(h.n) - 1) <=
          config_.gap_periods * period_ns_) {
    Stamp(h, 0, false, 0.0, out);
    *count = 1;
    return h.id;
  }
  hold_[static_cast<std::size_t>(held_++)] = h;
  if (held_ >= config_.hold) *count = Resolve(out);
  return h.id;
}

int StampReconstructor::Flush(StampedBatch* out) { return Resolve(out); }

}  // namespace tonus::myo
