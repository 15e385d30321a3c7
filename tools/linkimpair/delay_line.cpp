#include "tools/linkimpair/delay_line.hpp"

#include <cmath>
#include <sstream>

namespace tonus::linkimpair {

bool ImpairConfig::IsValid(std::string* why) const {
  std::ostringstream m;
  if (!(std::isfinite(delay_s) && delay_s >= 0.0 && delay_s <= 10.0))
    m << "delay = " << delay_s << " s must be in [0, 10] s";
  else if (!(std::isfinite(loss) && loss >= 0.0 && loss < 1.0))
    m << "loss = " << loss << " must be in [0, 1)";
  else if (max_queued < 1)
    m << "max_queued = " << max_queued << " must be >= 1";
  else
    return true;
  if (why != nullptr) *why = m.str();
  return false;
}

DelayLine::DelayLine(const ImpairConfig& config)
    : config_(config),
      delay_ns_(static_cast<int64_t>(std::llround(config.delay_s * 1e9))),
      rng_(config.seed),
      drop_(config.loss) {}

bool DelayLine::Push(int64_t now_ns, const uint8_t* data, std::size_t size) {
  ++counts_.received;
  // Drawn for every packet, so the losses depend on the seed and the packet order only.
  if (drop_(rng_)) {
    ++counts_.dropped;
    return false;
  }
  if (queue_.size() >= config_.max_queued) {
    ++counts_.overflow;
    return false;
  }
  queue_.push_back(Packet{now_ns + delay_ns_, std::vector<uint8_t>(data, data + size)});
  return true;
}

bool DelayLine::PopDue(int64_t now_ns, std::vector<uint8_t>* out) {
  if (queue_.empty() || queue_.front().due_ns > now_ns) return false;
  *out = std::move(queue_.front().bytes);
  queue_.pop_front();
  ++counts_.forwarded;
  return true;
}

int64_t DelayLine::NsUntilNext(int64_t now_ns) const {
  if (queue_.empty()) return -1;
  const int64_t wait = queue_.front().due_ns - now_ns;
  return wait > 0 ? wait : 0;
}

}  // namespace tonus::linkimpair
