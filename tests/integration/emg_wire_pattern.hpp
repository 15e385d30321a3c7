#pragma once
// The bytes a known EMG sample has on the wire when nothing protects it, and a search for them in
// captured datagrams. rt/tonus/myo/emg is @final XCDR1, little endian (idl/EmgSample.idl):
//   offset 0 stamp_ns (int64), 8 source_stamp_ns (int64), 16 armband (uint8), 17-19 padding,
//   20 seq (uint32), 24 emg[8] (int8), 32 end.
// A match needs bytes 0-16 and 24-31 equal (25 bytes); padding and seq are not compared (the
// padding's content is not specified, seq is the replay's counter). The stamps alone would not
// do: the coactivation estimate repeats them in plain (signed, not encrypted) submessages.

#include <array>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace tonus::testing {

struct EmgWireSample {
  int64_t stamp_ns = 0;  // = source_stamp_ns for a raw sample
  uint8_t armband = 0;   // 0 upper arm, 1 forearm
  std::array<int8_t, 8> emg{};
};

class EmgWirePattern {
 public:
  // Samples whose 8 channels are all 0 are left out: their bytes are too common to prove much.
  explicit EmgWirePattern(const std::vector<EmgWireSample>& samples);

  // Looks for every sample at every offset of `data`; returns the occurrences found and marks
  // each sample found. Not thread-safe (one capture thread).
  std::size_t Scan(const uint8_t* data, std::size_t size);

  std::size_t samples() const { return samples_.size(); }
  std::size_t distinct_found() const { return distinct_found_; }
  std::size_t occurrences() const { return occurrences_; }

  // The 32 bytes of `s` as written by an unprotected XCDR1 writer (padding and seq zero), for
  // tests.
  static std::array<uint8_t, 32> Encode(const EmgWireSample& s, uint32_t seq = 0);

 private:
  std::vector<EmgWireSample> samples_;
  std::vector<bool> found_;
  std::unordered_multimap<int64_t, std::size_t> by_stamp_;
  int64_t min_stamp_ = 0, max_stamp_ = 0;
  std::size_t distinct_found_ = 0, occurrences_ = 0;
};

}  // namespace tonus::testing
