#pragma once
// Stamp-ordered rings of recent messages for pairing topics by sensor time (stiffness: posture
// with coactivation [and robot state]; damping: stiffness with posture and coactivation).
// Header-only, shared by services/stiffness and services/damping. Storage is allocated once at
// construction; Insert/Find allocate nothing.
//
// Pairing rule (docs/services-control.md): a primary sample with stamp t is paired with the
// secondary sample of largest stamp <= t. It is released only when that choice is final — a
// secondary sample with stamp >= t has arrived (DDS delivers one writer's samples in order, so
// nothing at or before t can still come) — or when it has waited too long (newest primary stamp
// beyond t + max_hold, sensor time). So the pairs do not depend on how the topics interleave.
// That is mode: replay; in mode: live the primary is paired at once with Newest().

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace tonus::service {

// The last `capacity` messages of one topic, kept in ascending stamp_ns order. A message with
// a stamp already present replaces it (a re-sent sample); one older than everything kept when
// the ring is full is dropped (it could never be chosen over the kept ones' successors anyway).
template <class Msg>
class StampRing {
 public:
  explicit StampRing(std::size_t capacity) : ring_(capacity) {
    if (capacity == 0) throw std::invalid_argument("StampRing capacity = 0 must be >= 1");
  }

  void Insert(const Msg& m) {
    // Position after the last element with stamp <= m.stamp_ns (usually the end: in order).
    std::size_t pos = size_;
    while (pos > 0 && At(pos - 1).stamp_ns > m.stamp_ns) --pos;
    if (pos > 0 && At(pos - 1).stamp_ns == m.stamp_ns) {
      At(pos - 1) = m;
      return;
    }
    if (size_ == ring_.size()) {
      if (pos == 0) return;                // older than all kept samples of a full ring
      head_ = (head_ + 1) % ring_.size();  // drop the oldest
      --size_;
      --pos;
    }
    for (std::size_t i = size_; i > pos; --i) At(i) = At(i - 1);
    At(pos) = m;
    ++size_;
  }

  // Newest message with stamp_ns <= t, or nullptr.
  const Msg* LatestAtOrBefore(int64_t t) const {
    for (std::size_t i = size_; i > 0; --i)
      if (At(i - 1).stamp_ns <= t) return &At(i - 1);
    return nullptr;
  }
  // Newest message kept (largest stamp), or nullptr (live-mode pairing).
  const Msg* Newest() const { return size_ == 0 ? nullptr : &At(size_ - 1); }
  // Message with stamp_ns == t exactly, or nullptr.
  const Msg* Exact(int64_t t) const {
    const Msg* m = LatestAtOrBefore(t);
    return (m != nullptr && m->stamp_ns == t) ? m : nullptr;
  }
  // Newest stamp seen (kept), or INT64_MIN when empty.
  int64_t newest_stamp() const {
    return size_ == 0 ? std::numeric_limits<int64_t>::min() : At(size_ - 1).stamp_ns;
  }
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return ring_.size(); }
  const Msg& oldest() const { return At(0); }
  void PopOldest() {
    if (size_ == 0) return;
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }
  void Clear() { head_ = size_ = 0; }
  // True when dropping the oldest message loses nothing a primary stamped after `released` (the
  // stamp of the last primary paired) can be paired with: a newer message at or before
  // `released` exists, and every later primary pairs with that one or a newer one.
  bool OldestIsObsolete(int64_t released) const { return size_ >= 2 && At(1).stamp_ns <= released; }

 private:
  Msg& At(std::size_t i) { return ring_[(head_ + i) % ring_.size()]; }
  const Msg& At(std::size_t i) const { return ring_[(head_ + i) % ring_.size()]; }
  std::vector<Msg> ring_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

// The secondary sample paired with a primary stamped t_ns: replay mode the newest at or before
// t_ns, live mode the newest kept (either side of t_ns). nullptr when there is none.
template <class Msg>
const Msg* Paired(const StampRing<Msg>& ring, int64_t t_ns, bool live) {
  return live ? ring.Newest() : ring.LatestAtOrBefore(t_ns);
}

// Whether a paired sample stamped input_ns is close enough to t_ns: replay mode at most
// max_age_ns older; live mode (where the newest may be newer) at most max_age_ns either way.
inline bool PairedAgeWithin(int64_t t_ns, int64_t input_ns, int64_t max_age_ns, bool live) {
  const int64_t age = t_ns - input_ns;
  return (live ? std::llabs(age) : age) <= max_age_ns;
}

// Lossless (mode replay under --lossless): takes messages with `take(Msg*)` into `ring` only
// while that drops nothing a primary still to come may pair with (OldestIsObsolete); the rest
// stays in the middleware's keep-all history, which holds the writer back. A ring that dropped
// instead made the pairs depend on how far this input ran ahead of the primaries (a max-speed
// replay across hosts: 66 impedances without their posture, docs/services-control.md). Returns
// how many were taken.
template <class Msg, class Take>
std::size_t TakeWithoutLoss(StampRing<Msg>* ring, int64_t released, Take&& take) {
  std::size_t n = 0;
  Msg m;
  while ((ring->size() < ring->capacity() || ring->OldestIsObsolete(released)) && take(&m)) {
    ring->Insert(m);
    ++n;
  }
  return n;
}

// What a pairing node does with a secondary input each pass: under --lossless takes it without
// loss (above), live drains everything `sub` (a dds::Subscriber<Msg>) holds into the ring.
template <class Msg, class Subscriber>
void FeedRing(StampRing<Msg>* ring, Subscriber* sub, bool lossless, int64_t released) {
  if (lossless)
    TakeWithoutLoss(ring, released, [sub](Msg* m) { return sub->Take(m); });
  else
    sub->Drain([ring](const Msg& m) { ring->Insert(m); });
}

}  // namespace tonus::service
