// EmgWirePattern finds a known EMG sample's XCDR1 bytes anywhere in a datagram, and nothing else:
// the encryption test's "0 found" is only worth something if the search finds what is there.

#include "emg_wire_pattern.hpp"

#include <gtest/gtest.h>

#include <random>

namespace tonus::testing {
namespace {

const EmgWireSample kA{1700000000005000000, 0, {-1, -3, -6, -19, -5, -2, -3, -1}};
const EmgWireSample kB{1700000000005000000, 1, {4, 0, 2, 7, -8, 1, 1, 3}};  // same stamp

std::vector<uint8_t> Noise(std::size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<uint8_t> b(n);
  for (auto& v : b) v = static_cast<uint8_t>(rng());
  return b;
}

TEST(EmgWirePattern, FindsASampleAtAnyOffsetWhateverItsSeqAndPadding) {
  for (std::size_t offset : {0u, 1u, 13u, 467u}) {
    EmgWirePattern p({kA, kB});
    std::vector<uint8_t> buf = Noise(500, 7);
    auto bytes = EmgWirePattern::Encode(kA, 4242);
    bytes[17] = 0xaa;  // padding content is not specified
    std::copy(bytes.begin(), bytes.end(), buf.begin() + static_cast<std::ptrdiff_t>(offset));
    EXPECT_EQ(p.Scan(buf.data(), buf.size()), 1u) << offset;
    EXPECT_EQ(p.distinct_found(), 1u);
  }
}

TEST(EmgWirePattern, TellsSamplesApartAndIgnoresNearMisses) {
  EmgWirePattern p({kA, kB});
  std::vector<uint8_t> buf;
  auto a = EmgWirePattern::Encode(kA), b = EmgWirePattern::Encode(kB);
  buf.insert(buf.end(), a.begin(), a.end());
  buf.insert(buf.end(), b.begin(), b.end());
  buf.insert(buf.end(), a.begin(), a.end());
  EXPECT_EQ(p.Scan(buf.data(), buf.size()), 3u);
  EXPECT_EQ(p.distinct_found(), 2u);
  EXPECT_EQ(p.occurrences(), 3u);

  EmgWirePattern q({kA});
  for (std::size_t byte : {0u, 7u, 8u, 16u, 24u, 31u}) {  // each compared field matters
    auto x = EmgWirePattern::Encode(kA);
    x[byte] ^= 0x01;
    EXPECT_EQ(q.Scan(x.data(), x.size()), 0u) << "byte " << byte;
  }
  auto cut = EmgWirePattern::Encode(kA);
  EXPECT_EQ(q.Scan(cut.data(), 31), 0u) << "a truncated sample is no match";
  EXPECT_EQ(q.distinct_found(), 0u);
}

TEST(EmgWirePattern, LeavesOutAllZeroSamples) {
  const EmgWireSample zero{1700000000010000000, 0, {}};
  EmgWirePattern p({kA, zero});
  EXPECT_EQ(p.samples(), 1u);
  auto z = EmgWirePattern::Encode(zero);
  EXPECT_EQ(p.Scan(z.data(), z.size()), 0u);
}

}  // namespace
}  // namespace tonus::testing
