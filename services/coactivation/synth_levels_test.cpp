// The co-activation service with the shipped config (deploy/config/coactivation.yaml) on seeded
// synthesised sessions whose repetitions hold one level each for 9 s (issue 13 §1): m = 1 (MVC),
// 0.7, 0.3 and rest, after the synthesiser's calibration hold (rest) and 2 s MVC phase, which
// the service's windows calibrate on.
//
// Asserted: the COC estimator (1 s means, noise-corrected, CocIndexNoiseCorrected) is within 5 %
// of eq. 4.6 on the phase's own means of E_B and E_T (what the published envelopes average to),
// at every level and seed (measured +0.6 .. +4.4 %), and the old estimator (eq. 4.6 over the 0.2 s
// means, computed here from the same envelopes) is more than 5 % low (measured -9 .. -13 %).
// Measured, not asserted: p and COC against the synthesiser's truth 2m / 100 m. Those errors
// (up to +-6 % in p) are the MVC and rest calibrations' own: 1.75 s and 2 s of real EMG, whose
// amplitude differs from the material's overall one by ~4.5 % (1 sigma, per channel) - the
// sampling noise of band-limited EMG over 2 s - and every later level inherits that scale.
// Statistics over each phase's samples from 1.5 s after its start (envelope lag, the 1 s COC
// window). Every seed is a different stretch of the real EMG material.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include "config/yaml_config.hpp"
#include "core/csv.hpp"
#include "dds/in_memory_transport.hpp"
#include "emg/coactivation.hpp"
#include "recording/myo_csv.hpp"
#include "recording/synthesis.hpp"
#include "services/coactivation/coactivation_node.hpp"

namespace tonus::coactivation_service {
namespace {

namespace fs = std::filesystem;

struct LevelStats {
  double sum_p = 0.0, sum_coc = 0.0, sum_b = 0.0, sum_t = 0.0;
  double sum_plain_short = 0.0, sum_plain_long = 0.0;  // eq. 4.6, no correction, 0.2 s / 1 s
  std::size_t n = 0;
  double Mean(double sum) const { return sum / static_cast<double>(n); }
};

// Runs the service node (in-memory transport) over a synthesised session; per truth level
// (0 rest, 1 mid, 2 high, 3 mvc) the statistics and the true p.
std::map<int, LevelStats> RunSession(std::uint64_t seed, std::map<int, double>* true_p) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("tonus_coc_" + std::to_string(::getpid()) + "_" + std::to_string(seed));
  recording::SynthesisOptions o;
  o.output_dir = dir.string();
  o.myo_readings_dir = std::string(TONUS_SOURCE_DIR) + "/deploy/data/myo-readings";
  o.seed = seed;
  o.hold_s = 3.0;
  o.repetitions = 4;
  o.levels = {recording::ActivationLevel::kMvc, recording::ActivationLevel::kHigh,
              recording::ActivationLevel::kMid, recording::ActivationLevel::kRest};
  recording::SynthesizeSession(o);

  auto reader = config::ConfigReader::FromFile(std::string(TONUS_SOURCE_DIR) +
                                               "/deploy/config/coactivation.yaml");
  const CoactivationNodeConfig config = ReadConfig(reader);
  const recording::MyoCsvData emg =
      recording::ReadMyoCsvSet(recording::FindMyoCsvSet((dir / "upper_arm").string()));
  const core::CsvTable truth = core::ReadCsv((dir / "truth.csv").string(), {"t", "p", "level"});
  const std::size_t t_col = truth.Require("t"), level_col = truth.Require("level");
  const std::size_t p_col = truth.Require("p");

  dds::InMemoryTransport transport;
  dds::EndpointOptions big;
  big.queue_capacity = 20000;
  auto publisher = transport.CreatePublisher<msg::EmgSample>();
  auto subscriber = transport.CreateSubscriber<msg::Coactivation>(big);
  CoactivationNode node(config, transport, big);
  std::vector<msg::Coactivation> got;
  for (std::size_t i = 0; i < emg.emg.size(); ++i) {
    msg::EmgSample s;
    s.stamp_ns = s.source_stamp_ns = emg.emg[i].stamp_ns;
    s.armband = 0;
    s.seq = static_cast<uint32_t>(i);
    s.emg = emg.emg[i].emg;
    publisher->Publish(s);
    if (i % 100 == 99) node.ProcessPending();
    subscriber->Drain([&](const msg::Coactivation& m) { got.push_back(m); });
  }
  node.ProcessPending();
  subscriber->Drain([&](const msg::Coactivation& m) { got.push_back(m); });
  EXPECT_EQ(got.size(), emg.emg.size());

  // Trailing means of the published envelopes over W samples, ending at sample i.
  const auto trailing = [&](std::size_t i, std::size_t w, double* b, double* t) {
    *b = *t = 0.0;
    for (std::size_t j = i + 1 - w; j <= i; ++j) {
      *b += got[j].envelope_biceps / static_cast<double>(w);
      *t += got[j].envelope_triceps / static_cast<double>(w);
    }
  };
  const auto short_w = static_cast<std::size_t>(config.processor.window_samples);
  const auto long_w = static_cast<std::size_t>(config.processor.coc_window_samples);
  std::map<int, LevelStats> by_level;
  std::size_t row = 0;
  double phase_start_s = 0.0;
  const int64_t t0 = o.start_stamp_ns;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const msg::Coactivation& m = got[i];
    const double t_s = static_cast<double>(m.stamp_ns - t0) * 1e-9;
    while (row + 1 < truth.rows.size() && truth.rows[row + 1][t_col] <= t_s) {
      if (truth.rows[row + 1][p_col] != truth.rows[row][p_col])
        phase_start_s = truth.rows[row + 1][t_col];
      ++row;
    }
    // The MVC calibration phase (3..5 s) is not a test phase: from the repetitions on only.
    if (!m.valid || t_s < o.calibration_hold_s + o.mvc_s + o.settle_s || t_s - phase_start_s < 1.5)
      continue;
    const int level = static_cast<int>(truth.rows[row][level_col]);
    (*true_p)[level] = truth.rows[row][p_col];
    LevelStats& s = by_level[level];
    s.sum_p += m.p;
    s.sum_coc += m.coc;
    s.sum_b += m.envelope_biceps;
    s.sum_t += m.envelope_triceps;
    double b = 0.0, t = 0.0;
    trailing(i, short_w, &b, &t);
    s.sum_plain_short += emg::CocIndex(b, t);
    trailing(i, long_w, &b, &t);
    s.sum_plain_long += emg::CocIndex(b, t);
    ++s.n;
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
  return by_level;
}

TEST(CoactivationSynthesised, CocEstimatorWithinFivePercentOfEq46OnThePhaseMeans) {
  const char* names[] = {"rest", "mid", "high", "mvc"};
  for (const std::uint64_t seed : {12345u, 7u, 2026u}) {
    std::map<int, double> true_p;
    const std::map<int, LevelStats> stats = RunSession(seed, &true_p);
    ASSERT_EQ(stats.size(), 4u) << "seed " << seed;
    for (const auto& [level, s] : stats) {
      const double truth_p = true_p[level], truth_coc = 50.0 * truth_p;
      const double ref = emg::CocIndex(s.Mean(s.sum_b), s.Mean(s.sum_t));
      const auto pct = [&](double v, double of) { return of > 0 ? 100.0 * (v / of - 1.0) : 0.0; };
      std::printf(
          "seed %5llu %-4s truth p %.2f COC %5.1f | p %.4f (%+5.2f %%) COC %7.3f (%+5.2f %%) | "
          "eq. 4.6 on the phase means %7.3f: estimator %+5.2f %%, plain 1 s %+6.2f %%, plain "
          "0.2 s %+6.2f %%\n",
          static_cast<unsigned long long>(seed), names[level], truth_p, truth_coc, s.Mean(s.sum_p),
          pct(s.Mean(s.sum_p), truth_p), s.Mean(s.sum_coc), pct(s.Mean(s.sum_coc), truth_coc), ref,
          pct(s.Mean(s.sum_coc), ref), pct(s.Mean(s.sum_plain_long), ref),
          pct(s.Mean(s.sum_plain_short), ref));
      if (level == 0) continue;
      // Measured: +0.6 .. +4.4 % (the correction also removes slow real variation of E_B - E_T
      // within the window); 5 % is the bar, the old estimator misses it at every level.
      EXPECT_NEAR(s.Mean(s.sum_coc), ref, 0.05 * ref) << names[level] << " seed " << seed;
      EXPECT_LT(s.Mean(s.sum_plain_short), 0.95 * ref) << names[level] << " seed " << seed;
    }
  }
}

}  // namespace
}  // namespace tonus::coactivation_service
