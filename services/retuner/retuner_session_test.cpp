// The retuner on the bundled session (issue 12 "the main job's retuner chatters"): the
// arm/impedance stream of replay/data/session-p5p7 through the estimation chain in one process
// (session_stream.hpp, shipped configs, no DDS), then admittance::Retuner stepped at 1 kHz with
// the exact check on every 10th step (the published 100 Hz commands), as tonus-retuner does.
// Figures printed (and asserted): share of published commands in fallback once adaptive, mode
// switches adaptive <-> fallback per second, and every published adaptive set passing its check.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <optional>
#include <string>

#include "admittance/retuner.hpp"
#include "services/retuner/session_stream.hpp"

namespace tonus::retuner_service {
namespace {

using admittance::Mode;
using admittance::Reason;

const std::vector<testing::ArrivedImpedance>& Stream() {
  static const std::vector<testing::ArrivedImpedance> stream =
      testing::RunSessionChain(std::string(TONUS_SOURCE_DIR) + "/replay/data/session-p5p7",
                               std::string(TONUS_SOURCE_DIR) + "/deploy/config");
  return stream;
}

admittance::ArmImpedance ToArm(const msg::ArmImpedance& m, int64_t now_ns) {
  admittance::ArmImpedance a;
  a.stamp_ns = now_ns;  // re-stamped on arrival, as the node does
  a.source_stamp_ns = m.source_stamp_ns;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const std::size_t k = static_cast<std::size_t>(3 * i + j);
      a.k(i, j) = m.k[k];
      a.d(i, j) = m.d[k];
      a.m(i, j) = m.m[k];
    }
  a.valid = m.valid;
  return a;
}

struct SessionFigures {
  int published = 0;         // checked (published) commands from the first adaptive one on
  int fallback = 0;          // of those, mode fallback
  int fallback_invalid = 0;  // of those, because the estimate was rejected or stale
  int adaptive = 0;          // mode adaptive
  int adaptive_not_ok = 0;   // adaptive but stability_ok false (must be 0)
  int switches = 0;          // adaptive <-> fallback changes between published commands
  double seconds = 0.0;      // s, from the first adaptive command to the end
  double sum_d_xx = 0.0, sum_d_yy = 0.0, sum_d_zz = 0.0;  // N s/m, over the published commands
  std::map<std::string, int> reasons;                     // published fallback commands per reason
  int CountOf(const std::string& r) const {
    const auto it = reasons.find(r);
    return it == reasons.end() ? 0 : it->second;
  }
  double FallbackFraction() const { return published ? double(fallback) / published : 1.0; }
  double SwitchesPerSecond() const { return seconds > 0 ? switches / seconds : 0.0; }
};

SessionFigures RunRetuner(const admittance::RetunerConfig& config) {
  const auto& stream = Stream();
  admittance::Retuner retuner(config);
  SessionFigures f;
  std::size_t next = 0;
  const int64_t t0 = stream.front().arrival_ns;
  // Up to the last estimate (after it the stream stops and the retuner goes stale, as it must).
  const int64_t t_end = stream.back().arrival_ns;
  bool adaptive_seen = false;
  int64_t first_adaptive_ns = 0;
  Mode last_mode = Mode::kStartup;
  int step = 0;
  for (int64_t t = t0; t <= t_end; t += 1'000'000, ++step) {
    std::optional<admittance::ArmImpedance> est;
    while (next < stream.size() && stream[next].arrival_ns <= t) {
      est = ToArm(stream[next].impedance, t);  // the newest of those arrived (the node's rule)
      ++next;
    }
    const bool publish = step % 10 == 0;
    const admittance::AdmittanceCommand c =
        retuner.Step(t, est, admittance::LinkStatus::kOk, publish);
    if (!publish) continue;
    if (!adaptive_seen && c.mode == Mode::kAdaptive) {
      adaptive_seen = true;
      first_adaptive_ns = t;
    }
    if (!adaptive_seen) continue;
    ++f.published;
    f.sum_d_xx += c.d_d(0, 0);
    f.sum_d_yy += c.d_d(1, 1);
    f.sum_d_zz += c.d_d(2, 2);
    if (c.mode == Mode::kFallback) {
      ++f.fallback;
      ++f.reasons[admittance::ToString(c.reason)];
      if (c.reason == Reason::kInvalidEstimate || c.reason == Reason::kStale) ++f.fallback_invalid;
    }
    if (c.mode == Mode::kAdaptive) {
      ++f.adaptive;
      if (!c.stability_ok) ++f.adaptive_not_ok;
    }
    if (c.mode != last_mode && c.mode != Mode::kStartup && last_mode != Mode::kStartup)
      ++f.switches;
    last_mode = c.mode;
  }
  f.seconds = static_cast<double>(t_end - first_adaptive_ns) * 1e-9;
  return f;
}

void Print(const char* label, const SessionFigures& f) {
  std::printf(
      "%s: published %d (from the first adaptive, %.1f s), fallback %d (%.1f %%; %d of "
      "them invalid/stale estimates), switches adaptive<->fallback %d (%.2f /s), "
      "adaptive not ok %d; mean D_xx %.1f, D_yy %.1f, D_zz %.1f N s/m\n",
      label, f.published, f.seconds, f.fallback, 100.0 * f.FallbackFraction(), f.fallback_invalid,
      f.switches, f.SwitchesPerSecond(), f.adaptive_not_ok, f.sum_d_xx / f.published,
      f.sum_d_yy / f.published, f.sum_d_zz / f.published);
  for (const auto& [reason, n] : f.reasons)
    std::printf("  fallback reason %s: %d\n", reason.c_str(), n);
}

TEST(RetunerSession, ChainProducesTheSessionsImpedanceStream) {
  const auto& stream = Stream();
  // 23.5 s of 50 Hz postures: one impedance per posture (a few lost at the start to calibration).
  ASSERT_GT(stream.size(), 1000u);
  int valid = 0;
  for (const auto& s : stream) valid += s.impedance.valid ? 1 : 0;
  std::printf("session chain: %zu impedances, %d valid\n", stream.size(), valid);
  EXPECT_GT(valid, 800);
}

// The shipped law does not chatter on the bundled session: once adaptive, the retuner stays
// adaptive except where the estimate itself is rejected, and never flips mode at control rate.
TEST(RetunerSession, ShippedRetunerDoesNotChatter) {
  const SessionFigures f = RunRetuner(admittance::RetunerConfig{});
  Print("shipped", f);
  ASSERT_GT(f.published, 1500);
  EXPECT_EQ(f.adaptive_not_ok, 0);
  EXPECT_EQ(f.CountOf("no_stable_set_reachable"), 0);
  EXPECT_LT(f.FallbackFraction(), 0.01);
  EXPECT_LT(f.SwitchesPerSecond(), 0.2);
}

// The same stream through the law as it was before (the check against the estimate's unmeasured
// K_zz ~ 0, the target on the check's boundary, following every estimate): it chatters. This is
// what the test above guards against, measured on the same input (the test can fail).
TEST(RetunerSession, PreviousLawChatters) {
  admittance::RetunerConfig c;
  c.unmeasured_stiffness_min = 0.0;
  c.k_h_release_rate = 0.0;
  c.design_margin_headroom = 0.0;
  const SessionFigures f = RunRetuner(c);
  Print("previous law", f);
  EXPECT_EQ(f.adaptive_not_ok, 0);
  EXPECT_GT(f.FallbackFraction(), 0.05);
  EXPECT_GT(f.SwitchesPerSecond(), 5.0);
  // With the vertical lower bound alone the spurious crossings go, the marginal target stays:
  // fewer fallbacks, still a few mode switches per second.
  c.unmeasured_stiffness_min = admittance::RetunerConfig{}.unmeasured_stiffness_min;
  const SessionFigures g = RunRetuner(c);
  Print("vertical lower bound only", g);
  EXPECT_GT(g.SwitchesPerSecond(), 0.5);
}

}  // namespace
}  // namespace tonus::retuner_service
