#include "viz/stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace tonus::viz {
namespace {

TEST(VizRate, CountsArrivalsInTheWindow) {
  RateMeter m(1'000'000'000);
  for (int i = 0; i < 400; ++i) m.Add(int64_t{i} * 5'000'000);  // 200 Hz for 2 s
  EXPECT_NEAR(m.RateHz(2'000'000'000), 200.0, 1.0);
  EXPECT_NEAR(m.RateHz(2'500'000'000), 100.0, 1.0);  // half the window empty
  EXPECT_DOUBLE_EQ(m.RateHz(10'000'000'000), 0.0);
  EXPECT_EQ(m.total(), 400u);
}

// Percentiles within one bin (9 %) of the exact order statistics of a seeded sample.
TEST(VizLatency, PercentilesWithinOneBinOfTheExactOnes) {
  std::mt19937_64 rng(12345);
  std::lognormal_distribution<double> d(std::log(200e3), 0.8);  // ~200 us median
  std::vector<int64_t> all;
  LatencyHistogram h;
  for (int i = 0; i < 20000; ++i) {
    const auto ns = static_cast<int64_t>(d(rng));
    all.push_back(ns);
    h.Add(ns);
  }
  std::sort(all.begin(), all.end());
  for (double q : {0.5, 0.9, 0.99}) {
    const double exact =
        static_cast<double>(all[static_cast<std::size_t>(q * static_cast<double>(all.size())) - 1]);
    const double got = static_cast<double>(h.Percentile(q));
    EXPECT_GE(got, exact * 0.999) << q;
    EXPECT_LE(got, exact * 1.10) << q;
  }
  EXPECT_EQ(h.count(), 20000u);
  EXPECT_EQ(LatencyHistogram().Percentile(0.5), 0);
}

}  // namespace
}  // namespace tonus::viz
