// The measured link delay (issue 9 §3): a windowed maximum of plausible robot-state ages, and the
// retuner's check using the configured delay plus it.
#include "admittance/link_delay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "admittance/retuner.hpp"

namespace tonus::admittance {
namespace {

constexpr int64_t kMs = 1000000;

TEST(LinkDelay, IsTheLargestPlausibleAgeOfTheWindowRoundedUp) {
  LinkDelayConfig c;  // 1 s window, 0.5 ms resolution
  LinkDelayEstimator e(c);
  EXPECT_EQ(e.DelayS(0), 0.0) << "no sample: no measured delay";
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> jitter(0.0, 0.0004);
  // 5 ms link + < 0.4 ms jitter, one robot state every 2 ms for 2 s.
  double largest = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const double age = 0.005 + jitter(rng);
    largest = std::max(largest, age);
    e.Add(i * 2 * kMs, age);
  }
  EXPECT_EQ(e.used(), 1000u);
  const double d = e.DelayS(1998 * kMs);
  EXPECT_GE(d, largest);
  EXPECT_NEAR(d, 0.0055, 1e-12) << "rounded up to the 0.5 ms step above the largest age";
  // A spike is remembered for the window, then forgotten.
  e.Add(2000 * kMs, 0.030);
  EXPECT_NEAR(e.DelayS(2000 * kMs), 0.030, 1e-12);
  EXPECT_NEAR(e.DelayS(2899 * kMs), 0.030, 1e-12);
  EXPECT_EQ(e.DelayS(3200 * kMs), 0.0) << "nothing in the last second";
}

TEST(LinkDelay, RecordedStampsAndClockOffsetsAreNotADelay) {
  LinkDelayConfig c;
  LinkDelayEstimator e(c);
  e.Add(0, 3.1e7);  // a replay of a recording's stamps: a year old
  e.Add(0, -0.5);   // a robot clock half a second ahead
  e.Add(0, std::nan(""));
  EXPECT_EQ(e.rejected(), 3u);
  EXPECT_EQ(e.DelayS(0), 0.0);
  e.Add(0, -0.001);  // within the clock tolerance: counts as 0
  EXPECT_EQ(e.used(), 1u);
  EXPECT_EQ(e.DelayS(0), 0.0);
  c.enabled = false;
  LinkDelayEstimator off(c);
  off.Add(0, 0.005);
  EXPECT_EQ(off.DelayS(0), 0.0);
  EXPECT_EQ(off.rejected(), 1u);
}

TEST(LinkDelay, ConfigNamesTheField) {
  LinkDelayConfig c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.window_s = 0.0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("link_delay.window_s = 0"), std::string::npos) << why;
  c = LinkDelayConfig();
  c.resolution_s = -1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("link_delay.resolution_s = -1"), std::string::npos) << why;
}

// The margin the retuner reports for one set is T*/T - factor: with 5 ms measured on top of the
// configured 30 ms, T* is the same and the ratio shrinks by 30/35.
TEST(LinkDelay, TheRetunersCheckUsesConfiguredPlusMeasuredDelay) {
  RetunerConfig config;
  Retuner r(config);
  const ParamSet conservative = ConservativeSet(config);
  const StabilityReport before = r.CheckSet(conservative);
  ASSERT_TRUE(before.ok) << before.why;
  EXPECT_DOUBLE_EQ(r.loop_delay_s(), config.stability.loop_delay_s);
  r.SetLinkDelay(0.005);
  EXPECT_DOUBLE_EQ(r.loop_delay_s(), config.stability.loop_delay_s + 0.005);
  const StabilityReport after = r.CheckSet(conservative);
  EXPECT_DOUBLE_EQ(after.delay_margin_s, before.delay_margin_s) << "T* is the loop's own";
  EXPECT_NEAR(after.delay_margin_ratio, before.delay_margin_ratio * 0.030 / 0.035, 1e-9);
  // The commands carry it: a startup step reports the ratio for the delay in use.
  const AdmittanceCommand cmd = r.Step(0, std::nullopt);
  EXPECT_NEAR(cmd.delay_margin_ratio, after.delay_margin_ratio, 1e-9);
  r.SetLinkDelay(-1.0);  // nonsense counts as no measured delay
  EXPECT_DOUBLE_EQ(r.loop_delay_s(), config.stability.loop_delay_s);
  EXPECT_NEAR(r.CheckSet(conservative).delay_margin_ratio, before.delay_margin_ratio, 1e-12);
}

}  // namespace
}  // namespace tonus::admittance
