#pragma once
// What tonus-linkimpair does to each packet, without the device (unit-tested): drop it with a
// seeded probability, else hold it for a fixed delay. The kernel of this machine has no netem
// qdisc (issue 9 §3), so a link is impaired in user space.

#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

namespace tonus::linkimpair {

struct ImpairConfig {
  double delay_s = 0.005;  // s, added to every packet that is not dropped, >= 0
  double loss = 0.01;      // 1, probability that a packet is dropped, [0, 1)
  uint64_t seed = 12345;   // of the loss draws: the same packet sequence loses the same packets
  std::size_t max_queued = 65536;  // packets held at once; beyond, a packet is dropped (counted)
  bool IsValid(std::string* why) const;
};

struct ImpairCounts {
  uint64_t received = 0;
  uint64_t dropped = 0;   // by the loss draw
  uint64_t overflow = 0;  // the queue was full
  uint64_t forwarded = 0;
};

class DelayLine {
 public:
  explicit DelayLine(const ImpairConfig& config);
  // A packet read at now_ns (steady clock): dropped (false) or queued until now_ns + delay.
  bool Push(int64_t now_ns, const uint8_t* data, std::size_t size);
  // The oldest queued packet if it is due at now_ns (moved into *out), else false.
  bool PopDue(int64_t now_ns, std::vector<uint8_t>* out);
  // ns until the oldest queued packet is due (0 if due), or -1 when nothing is queued.
  int64_t NsUntilNext(int64_t now_ns) const;
  const ImpairCounts& counts() const { return counts_; }

 private:
  struct Packet {
    int64_t due_ns;
    std::vector<uint8_t> bytes;
  };
  ImpairConfig config_;
  int64_t delay_ns_;
  std::mt19937_64 rng_;
  std::bernoulli_distribution drop_;
  std::deque<Packet> queue_;  // FIFO: one fixed delay keeps arrival order
  ImpairCounts counts_;
};

}  // namespace tonus::linkimpair
