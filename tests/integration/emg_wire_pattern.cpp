#include "emg_wire_pattern.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

namespace tonus::testing {
namespace {

// x86 and the wire are both little endian (the IDL's note): memcpy is the decoding.
int64_t ReadLe64(const uint8_t* p) {
  int64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

EmgWirePattern::EmgWirePattern(const std::vector<EmgWireSample>& samples) {
  min_stamp_ = std::numeric_limits<int64_t>::max();
  max_stamp_ = std::numeric_limits<int64_t>::min();
  for (const auto& s : samples) {
    if (std::all_of(s.emg.begin(), s.emg.end(), [](int8_t v) { return v == 0; })) continue;
    by_stamp_.emplace(s.stamp_ns, samples_.size());
    samples_.push_back(s);
    min_stamp_ = std::min(min_stamp_, s.stamp_ns);
    max_stamp_ = std::max(max_stamp_, s.stamp_ns);
  }
  found_.assign(samples_.size(), false);
}

std::size_t EmgWirePattern::Scan(const uint8_t* data, std::size_t size) {
  std::size_t hits = 0;
  for (std::size_t o = 0; o + 32 <= size; ++o) {
    const int64_t stamp = ReadLe64(data + o);
    // Cheap range test first: almost no 8-byte window of a datagram is a stamp of the recording.
    if (stamp < min_stamp_ || stamp > max_stamp_) continue;
    if (ReadLe64(data + o + 8) != stamp) continue;  // source_stamp_ns = stamp_ns
    const auto range = by_stamp_.equal_range(stamp);
    for (auto it = range.first; it != range.second; ++it) {
      const EmgWireSample& s = samples_[it->second];
      if (data[o + 16] != s.armband || std::memcmp(data + o + 24, s.emg.data(), 8) != 0) continue;
      ++hits;
      if (!found_[it->second]) {
        found_[it->second] = true;
        ++distinct_found_;
      }
    }
  }
  occurrences_ += hits;
  return hits;
}

std::array<uint8_t, 32> EmgWirePattern::Encode(const EmgWireSample& s, uint32_t seq) {
  std::array<uint8_t, 32> b{};
  std::memcpy(b.data(), &s.stamp_ns, 8);
  std::memcpy(b.data() + 8, &s.stamp_ns, 8);
  b[16] = s.armband;
  std::memcpy(b.data() + 20, &seq, 4);
  std::memcpy(b.data() + 24, s.emg.data(), 8);
  return b;
}

}  // namespace tonus::testing
