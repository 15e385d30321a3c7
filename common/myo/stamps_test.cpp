// Stamp reconstruction under a seeded BLE-like burst pattern (burst_model.hpp): stamps against
// the simulated sensor time (the truth), never ahead of arrival, monotonic, evenly spaced,
// rate tracked under clock drift, gaps detected and their samples counted, never invented.
#include "myo/stamps.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "myo/stamp_sim.hpp"

namespace tonus::myo {
namespace {

// Stamps never ahead of arrival, strictly increasing, and evenly spaced once the fit has
// settled (400 samples after the start or a gap): every spacing within (0, 2 T) and all but
// 1 % within 5 % of T (a notification less delayed than any before it moves the envelope
// faster than the slew, and its stamps are then held back by its arrival).
void ExpectWellFormed(const sim::Result& r, double period_ns) {
  ASSERT_FALSE(r.samples.empty());
  uint64_t settled_from = 0;
  std::size_t checked = 0, uneven = 0;
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    const auto& s = r.samples[i];
    ASSERT_LE(s.stamp_ns, s.arrival_ns) << "sample " << i << " ahead of its arrival";
    if (i == 0) continue;
    const auto& p = r.samples[i - 1];
    ASSERT_GT(s.stamp_ns, p.stamp_ns) << "sample " << i << " not after the previous one";
    ASSERT_GT(s.index, p.index);
    if (s.index != p.index + 1) settled_from = s.index;  // a gap restarts the fit
    if (s.true_index == p.true_index + 1 && s.index - settled_from > 400) {
      const double d = static_cast<double>(s.stamp_ns - p.stamp_ns);
      ASSERT_LT(d, 2 * period_ns) << "spacing at sample " << i;
      ++checked;
      if (std::abs(d - period_ns) > 0.05 * period_ns) ++uneven;
    }
  }
  EXPECT_LE(uneven, checked / 100) << uneven << " of " << checked << " spacings off by > 5 %";
}

TEST(MyoStamps, EmgUnderBurstsWithinAFractionOfAPeriod) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    sim::Scenario sc;
    sc.burst.seed = seed;
    const auto r = sim::Run(sc);
    ExpectWellFormed(r, 5e6);
    const auto e = sim::Errors(r, 400);
    // The stamp is the least delayed arrival's line: error = the smallest latency (>= 0) plus
    // the older sample of a pair being 5 ms earlier than its notification.
    EXPECT_LT(e.max_abs, 5e6) << "seed " << seed;
    EXPECT_LT(e.spacing_rms_dev, 0.1e6) << "seed " << seed;
    EXPECT_GT(e.arrival_spacing_rms_dev, 10 * e.spacing_rms_dev);
    EXPECT_EQ(r.stats.gaps, 0u);
    EXPECT_EQ(r.stats.missing, 0u);
    EXPECT_NEAR(r.stats.rate_hz, 200.0, 0.2);
  }
}

TEST(MyoStamps, TracksAClockOffBy300ppm) {
  for (double ppm : {300.0, -300.0}) {
    sim::Scenario sc;
    sc.clock_ppm = ppm;
    sc.seconds = 40;
    const auto r = sim::Run(sc);
    ExpectWellFormed(r, 5e6 * (1 + ppm * 1e-6));
    const auto e = sim::Errors(r, 1000);
    EXPECT_LT(e.max_abs, 5e6) << ppm;
    EXPECT_NEAR(r.stats.rate_hz, 200.0 / (1 + ppm * 1e-6), 0.03) << ppm;
  }
}

TEST(MyoStamps, ImuAt50Hz) {
  sim::Scenario sc;
  sc.rate_hz = 50;
  sc.per_notification = 1;
  sc.stamps.window = 1000;
  sc.stamps.min_fit_points = 100;
  const auto r = sim::Run(sc);
  ExpectWellFormed(r, 20e6);
  EXPECT_LT(sim::Errors(r, 100).max_abs, 20e6);
  EXPECT_EQ(r.stats.gaps, 0u);
}

TEST(MyoStamps, AStallIsAGapWithItsSamplesCountedNotInvented) {
  sim::Scenario sc;
  sc.stamps.loss_quantum = 2;           // whole notifications
  sc.lost = {{5.0, 5.3}, {9.0, 9.02}};  // 300 ms and 20 ms (4 samples > 3 periods)
  const auto r = sim::Run(sc);
  ExpectWellFormed(r, 5e6);
  EXPECT_EQ(r.stats.gaps, 2u);
  EXPECT_EQ(r.stats.missing, r.lost_samples);
  EXPECT_EQ(r.samples.size() + r.lost_samples, static_cast<std::size_t>(20 * 200));
  // The index continues across the gap by the lost count: index == true index throughout.
  for (const auto& s : r.samples) ASSERT_EQ(s.index, s.true_index);
  EXPECT_LT(sim::Errors(r, 400).max_abs, 5e6);
}

TEST(MyoStamps, ABacklogIsLateNotLost) {
  // The host reads nothing for 80 ms, then the backlog: held, decided on the least late one.
  sim::Scenario sc;
  sc.stamps.loss_quantum = 2;
  sc.late = {{5.0, 5.08}, {11.0, 11.05}};
  const auto r = sim::Run(sc);
  ExpectWellFormed(r, 5e6);
  EXPECT_EQ(r.stats.gaps, 0u);
  EXPECT_EQ(r.stats.missing, 0u);
  EXPECT_EQ(r.stats.late, 2u);
  for (const auto& s : r.samples) ASSERT_EQ(s.index, s.true_index);
  EXPECT_LT(sim::Errors(r, 400).max_abs, 5e6);
}

TEST(MyoStamps, ABacklogThenALossInOneHold) {
  // Late notifications, then a 300 ms loss while they are still held: the loss is placed
  // where every later notification stays late, not where the least late one is.
  sim::Scenario sc;
  sc.stamps.loss_quantum = 2;
  sc.late = {{5.0, 5.05}};
  sc.lost = {{5.05, 5.35}};
  const auto r = sim::Run(sc);
  ExpectWellFormed(r, 5e6);
  EXPECT_EQ(r.stats.gaps, 1u);
  EXPECT_EQ(r.stats.missing, r.lost_samples);
  for (const auto& s : r.samples) ASSERT_EQ(s.index, s.true_index);
  EXPECT_LT(sim::Errors(r, 400).max_abs, 5e6);
}

TEST(MyoStamps, KnownLossesAndQuantisedStalls) {
  // EMG as tonus-myo feeds it: single lost notifications are known from the characteristic
  // rotation; a stall of 32 notifications (a multiple of the rotation) from timing, in 8s.
  sim::Scenario sc;
  sc.stamps.loss_quantum = 8;
  sc.known_lost_notifications = {700, 1201, 1202};
  sc.lost = {{8.0, 8.32}};
  const auto r = sim::Run(sc);
  ExpectWellFormed(r, 5e6);
  EXPECT_EQ(r.stats.missing, r.lost_samples);
  EXPECT_EQ(r.stats.gaps, 3u);
  for (const auto& s : r.samples) ASSERT_EQ(s.index, s.true_index);
}

TEST(MyoStamps, ReconnectDiscontinuity) {
  sim::Scenario sc;
  sc.lost = {{6.0, 7.5}};
  sc.discontinuity_after_loss = true;
  const auto r = sim::Run(sc);
  ExpectWellFormed(r, 5e6);
  EXPECT_EQ(r.stats.gaps, 1u);
  EXPECT_NEAR(static_cast<double>(r.stats.missing), static_cast<double>(r.lost_samples), 2.0);
}

TEST(MyoStamps, ConfigValidation) {
  StampConfig c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.window = 4;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("window = 4"), std::string::npos) << why;
  c = StampConfig();
  c.nominal_rate_hz = 0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("nominal_rate_hz = 0"), std::string::npos) << why;
}

}  // namespace
}  // namespace tonus::myo
