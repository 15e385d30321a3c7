#include "tools/linkimpair/delay_line.hpp"

#include <gtest/gtest.h>

namespace tonus::linkimpair {
namespace {

constexpr int64_t kMs = 1000000;

TEST(DelayLine, HoldsEveryPacketForTheDelayInOrder) {
  ImpairConfig c;
  c.loss = 0.0;
  c.delay_s = 0.005;
  DelayLine line(c);
  EXPECT_EQ(line.NsUntilNext(0), -1);
  for (uint8_t i = 0; i < 3; ++i) ASSERT_TRUE(line.Push(i * kMs, &i, 1));
  std::vector<uint8_t> out;
  EXPECT_FALSE(line.PopDue(5 * kMs - 1, &out)) << "not before 5 ms";
  EXPECT_EQ(line.NsUntilNext(4 * kMs), kMs);
  ASSERT_TRUE(line.PopDue(5 * kMs, &out));
  EXPECT_EQ(out, std::vector<uint8_t>{0});
  EXPECT_FALSE(line.PopDue(5 * kMs, &out));
  ASSERT_TRUE(line.PopDue(20 * kMs, &out));
  EXPECT_EQ(out, std::vector<uint8_t>{1});
  ASSERT_TRUE(line.PopDue(20 * kMs, &out));
  EXPECT_EQ(out, std::vector<uint8_t>{2});
  EXPECT_EQ(line.counts().forwarded, 3u);
  EXPECT_EQ(line.counts().dropped, 0u);
}

TEST(DelayLine, LosesTheSeededShareAndTheSamePacketsForTheSameSeed) {
  ImpairConfig c;
  c.loss = 0.01;
  c.delay_s = 0.0;
  DelayLine a(c), b(c);
  c.seed = 99;
  DelayLine other(c);
  const uint8_t byte = 7;
  int differ = 0;
  for (int i = 0; i < 100000; ++i) {
    const bool kept = a.Push(i, &byte, 1);
    EXPECT_EQ(kept, b.Push(i, &byte, 1)) << "packet " << i;
    differ += kept != other.Push(i, &byte, 1);
    std::vector<uint8_t> out;
    a.PopDue(i, &out);
    b.PopDue(i, &out);
    other.PopDue(i, &out);
  }
  // 1 % of 1e5: 1000 +- 3 sigma (sigma ~ 31.5).
  EXPECT_NEAR(static_cast<double>(a.counts().dropped), 1000.0, 95.0);
  EXPECT_GT(differ, 0) << "another seed loses other packets";
}

TEST(DelayLine, ConfigNamesTheValue) {
  ImpairConfig c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.loss = 1.0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("loss = 1"), std::string::npos) << why;
  c = ImpairConfig();
  c.delay_s = -0.001;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("delay = -0.001"), std::string::npos) << why;
}

}  // namespace
}  // namespace tonus::linkimpair
