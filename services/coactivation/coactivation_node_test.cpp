// Unit tests of the coactivation node over InMemoryTransport with real Myo EMG
// (deploy/data/myo-readings): the published messages must be exactly what the library gives
// when run directly on the same samples (fixed MVC, and the MVC window of the session layout).
#include "services/coactivation/coactivation_node.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "dds/in_memory_transport.hpp"
#include "emg/calibration.hpp"
#include "emg/coactivation.hpp"
#include "emg/myo_readings.hpp"

namespace tonus::coactivation_service {
namespace {

constexpr int64_t kStart = 1'700'000'000'000'000'000;  // ns, as the synthesiser's recordings
constexpr int64_t kPeriod = 5'000'000;                 // ns, 200 Hz

const std::string kFist = std::string(TONUS_DATA_DIR) + "/myo-readings/right-10000-1/7.txt";

std::vector<msg::EmgSample> Samples(const emg::MyoRecording& rec, std::size_t n, uint8_t armband) {
  std::vector<msg::EmgSample> out;
  for (std::size_t i = 0; i < n && i < rec.samples.size(); ++i) {
    msg::EmgSample s;
    s.stamp_ns = s.source_stamp_ns = kStart + static_cast<int64_t>(i) * kPeriod;
    s.armband = armband;
    s.seq = static_cast<uint32_t>(i);
    s.emg = rec.samples[i];
    out.push_back(s);
  }
  return out;
}

struct Harness {
  dds::InMemoryTransport transport;
  std::unique_ptr<dds::Publisher<msg::EmgSample>> emg;
  std::unique_ptr<dds::Subscriber<msg::Coactivation>> out;
  std::unique_ptr<CoactivationNode> node;
  std::vector<msg::Coactivation> got;

  explicit Harness(const CoactivationNodeConfig& config) {
    dds::EndpointOptions big;
    big.queue_capacity = 20000;
    emg = transport.CreatePublisher<msg::EmgSample>();
    out = transport.CreateSubscriber<msg::Coactivation>(big);
    node = std::make_unique<CoactivationNode>(config, transport, big);
  }
  // Publishes upper-arm samples interleaved with forearm samples (which must be ignored),
  // running the node every `chunk` samples.
  void Feed(const std::vector<msg::EmgSample>& upper, const std::vector<msg::EmgSample>& fore,
            std::size_t chunk) {
    for (std::size_t i = 0; i < upper.size(); ++i) {
      emg->Publish(upper[i]);
      if (i < fore.size()) emg->Publish(fore[i]);
      if ((i + 1) % chunk == 0) Step();
    }
    Step();
  }
  void Step() {
    node->ProcessPending();
    out->Drain([this](const msg::Coactivation& m) { got.push_back(m); });
  }
};

// The library run directly, converted the way the node documents (invalid: p = coc = 0).
void ExpectIdentical(const std::vector<msg::Coactivation>& got,
                     const std::vector<msg::EmgSample>& samples,
                     const emg::CoactivationConfig& config) {
  emg::CoactivationProcessor direct(config);
  ASSERT_EQ(got.size(), samples.size());
  std::size_t valid = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const emg::CoactivationResult r = direct.Step(samples[i].emg, samples[i].stamp_ns);
    const msg::Coactivation& m = got[i];
    ASSERT_EQ(m.stamp_ns, samples[i].stamp_ns) << i;
    ASSERT_EQ(m.source_stamp_ns, samples[i].source_stamp_ns) << i;
    ASSERT_EQ(m.valid, r.valid) << i;
    if (r.valid) {
      ++valid;
      ASSERT_EQ(m.p, r.p) << i;  // exact: same code, same inputs
      ASSERT_EQ(m.coc, r.coc) << i;
      ASSERT_EQ(m.level, static_cast<uint8_t>(r.level)) << i;
    } else {
      ASSERT_EQ(m.p, 0.0) << i;
      ASSERT_EQ(m.level, 0) << i;
    }
    ASSERT_EQ(m.envelope_biceps, std::isfinite(r.envelope_biceps) ? r.envelope_biceps : 0.0) << i;
    ASSERT_EQ(m.envelope_triceps, std::isfinite(r.envelope_triceps) ? r.envelope_triceps : 0.0)
        << i;
  }
  // 0.5 s settling + the 40-sample window: everything after ~0.7 s is valid (no gaps here).
  EXPECT_EQ(valid, samples.size() - 139);
}

TEST(CoactivationNode, FixedMvcPublishesExactlyTheLibrarysValues) {
  const emg::MyoRecording rec = emg::ReadMyoReadings(kFist);
  const auto upper = Samples(rec, 6000, 0);  // 30 s with fist / rest blocks
  const auto fore = Samples(emg::ReadMyoReadings(kFist), 6000, 1);
  CoactivationNodeConfig config;
  config.mvc_mode = MvcMode::kFixed;
  config.processor.mvc_biceps = 25.0;
  config.processor.mvc_triceps = 35.0;
  Harness h(config);
  h.Feed(upper, fore, 37);
  EXPECT_EQ(h.node->counters().ignored_armband, fore.size());
  ExpectIdentical(h.got, upper, config.processor);
  // The data are not trivial: p reaches well above the mid threshold during fists.
  double max_p = 0.0;
  for (const auto& m : h.got) max_p = std::max(max_p, m.p);
  EXPECT_GT(max_p, 1.0);
}

TEST(CoactivationNode, MvcWindowThenEverySampleFromTheStart) {
  // The session layout (rest, then MVC from 3 s): 7.txt from sample 368 is at rest for 3 s
  // (its first fist starts at sample 968), then a fist.
  emg::MyoRecording rec = emg::ReadMyoReadings(kFist);
  rec.samples.erase(rec.samples.begin(), rec.samples.begin() + 368);
  const auto upper = Samples(rec, 4000, 0);  // 20 s
  CoactivationNodeConfig config;             // window mode: [3, 5] s, lead 1 s, channels 7 / 0
  ASSERT_EQ(config.mvc_mode, MvcMode::kWindow);
  Harness h(config);
  // Nothing before the first sample at 5 s (index 1000).
  h.Feed(std::vector<msg::EmgSample>(upper.begin(), upper.begin() + 1000), {}, 50);
  EXPECT_TRUE(h.got.empty());
  EXPECT_FALSE(h.node->mvc_known());
  h.Feed(std::vector<msg::EmgSample>(upper.begin() + 1000, upper.end()), {}, 50);
  ASSERT_TRUE(h.node->mvc_known());

  // Independent MVC: samples at 2.0 <= t < 5.0 s (indices 400..999), the first 1 s (lead) and
  // the 0.25 s edge skipped.
  std::vector<emg::RawEmgSample> window(rec.samples.begin() + 400, rec.samples.begin() + 1000);
  emg::MvcConfig mvc;
  ASSERT_EQ(config.mvc_edge_s, 0.25);
  mvc.skip_s = 1.25;
  const emg::ChannelValues expected = emg::ComputeMvc(window, config.processor.envelope, mvc);
  EXPECT_EQ(h.node->mvc_biceps(), expected[7]);
  EXPECT_EQ(h.node->mvc_triceps(), expected[0]);
  EXPECT_NE(expected[7], expected[0]);
  // Independent rest floor: 0.95 quantile (rank floor(0.95 * 399) of the sorted values) of the
  // envelope over 1.0 <= t < 3.0 s, filtered from sample 0.
  ASSERT_TRUE(config.rest_from_window);
  ASSERT_EQ(config.rest_quantile, 0.95);
  const std::vector<emg::RawEmgSample> head(rec.samples.begin(), rec.samples.begin() + 600);
  const auto envelopes = emg::ComputeEnvelopes(head, config.processor.envelope);
  std::vector<double> col_b, col_t;
  for (std::size_t i = 200; i < 600; ++i) {
    col_b.push_back(envelopes[i][7]);
    col_t.push_back(envelopes[i][0]);
  }
  std::sort(col_b.begin(), col_b.end());
  std::sort(col_t.begin(), col_t.end());
  const double rest_b = std::max(0.0, col_b[379]), rest_t = std::max(0.0, col_t[379]);

  emg::CoactivationConfig used = config.processor;
  used.mvc_biceps = expected[7];
  used.mvc_triceps = expected[0];
  used.rest_biceps = rest_b;
  used.rest_triceps = rest_t;
  ExpectIdentical(h.got, upper, used);  // from sample 0: nothing lost
}

TEST(CoactivationNode, LiveMvcWindowPublishesEverySampleAsItArrives) {
  // Live QoS (publish_during_mvc): one message per sample at once, invalid until the window
  // ends, then exactly what the held mode publishes for the same stamps (the buffer warmed the
  // processor up). The held mode released 1000 messages in one call here.
  emg::MyoRecording rec = emg::ReadMyoReadings(kFist);
  rec.samples.erase(rec.samples.begin(), rec.samples.begin() + 368);
  const auto upper = Samples(rec, 2000, 0);  // 10 s
  CoactivationNodeConfig held_config;
  Harness held(held_config);
  held.Feed(upper, {}, 10);
  CoactivationNodeConfig live_config;
  live_config.publish_during_mvc = true;
  Harness live(live_config);
  std::size_t most_per_call = 0;
  for (const auto& s : upper) {
    live.emg->Publish(s);
    most_per_call = std::max(most_per_call, live.node->ProcessPending());
    live.out->Drain([&](const msg::Coactivation& m) { live.got.push_back(m); });
  }
  EXPECT_EQ(most_per_call, 1u);
  ASSERT_TRUE(live.node->mvc_known());
  EXPECT_EQ(live.node->mvc_biceps(), held.node->mvc_biceps());
  ASSERT_EQ(live.got.size(), upper.size());
  ASSERT_EQ(held.got.size(), upper.size());
  std::size_t valid = 0;
  for (std::size_t i = 0; i < upper.size(); ++i) {
    const msg::Coactivation &a = live.got[i], &b = held.got[i];
    ASSERT_EQ(a.stamp_ns, upper[i].stamp_ns) << i;
    if (i <= 1000) {  // up to the sample at 5 s, which completed the window
      ASSERT_FALSE(a.valid) << i;
      continue;
    }
    ASSERT_EQ(a.valid, b.valid) << i;
    ASSERT_EQ(a.p, b.p) << i;
    ASSERT_EQ(a.coc, b.coc) << i;
    ASSERT_EQ(a.level, b.level) << i;
    ASSERT_EQ(a.envelope_biceps, b.envelope_biceps) << i;
    valid += a.valid ? 1 : 0;
  }
  EXPECT_EQ(valid, 999u);  // the filters were warm: valid from the first published sample on
}

TEST(CoactivationNode, DeadChannelInTheMvcWindowPublishesInvalid) {
  const emg::MyoRecording rec = emg::ReadMyoReadings(kFist);
  auto upper = Samples(rec, 1500, 0);
  for (auto& s : upper) s.emg[7] = 0;  // biceps pod dead: MVC 0
  CoactivationNodeConfig config;
  Harness h(config);
  h.Feed(upper, {}, 100);
  EXPECT_TRUE(h.node->mvc_failed());
  ASSERT_EQ(h.got.size(), upper.size());
  for (const auto& m : h.got) ASSERT_FALSE(m.valid);
}

TEST(CoactivationNode, ConfigErrorsNameTheField) {
  std::string why;
  CoactivationNodeConfig c;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.mvc_end_s = 3.5;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why.rfind("mvc.end_s = 3.5", 0), 0u) << why;
  c = CoactivationNodeConfig();
  c.processor.biceps_channel = 9;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why.rfind("emg.biceps_channel = 9", 0), 0u) << why;
  c = CoactivationNodeConfig();
  c.mvc_mode = MvcMode::kFixed;
  c.processor.mvc_triceps = 0.0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why.rfind("emg.mvc_triceps", 0), 0u) << why;
  c.mvc_mode = MvcMode::kWindow;  // the window computes it: the fixed value is not used
  EXPECT_TRUE(c.IsValid(&why)) << why;
}

}  // namespace
}  // namespace tonus::coactivation_service

namespace tonus::coactivation_service {
namespace {

TEST(CoactivationServiceConfig, ShippedFileIsTheDefaults) {
  auto r = config::ConfigReader::FromFile(std::string(TONUS_SOURCE_DIR) +
                                          "/deploy/config/coactivation.yaml");
  const CoactivationNodeConfig c = ReadConfig(r);
  const CoactivationNodeConfig d;
  const auto& p = c.processor;
  const auto& q = d.processor;
  EXPECT_EQ(p.envelope.sample_rate_hz, q.envelope.sample_rate_hz);
  EXPECT_EQ(p.envelope.highpass_hz, q.envelope.highpass_hz);
  EXPECT_EQ(p.envelope.lowpass_hz, q.envelope.lowpass_hz);
  EXPECT_EQ(p.biceps_channel, 7);
  EXPECT_EQ(p.triceps_channel, 0);
  EXPECT_EQ(p.mvc_biceps, q.mvc_biceps);
  EXPECT_EQ(p.mvc_triceps, q.mvc_triceps);
  EXPECT_EQ(p.window_samples, q.window_samples);
  EXPECT_EQ(p.settle_s, q.settle_s);
  EXPECT_EQ(p.max_gap_s, q.max_gap_s);
  EXPECT_EQ(p.level.low_mid_p, q.level.low_mid_p);
  EXPECT_EQ(p.level.mid_high_p, q.level.mid_high_p);
  EXPECT_EQ(p.level.hysteresis_p, q.level.hysteresis_p);
  EXPECT_EQ(c.mvc_mode, d.mvc_mode);
  EXPECT_EQ(c.mvc_start_s, d.mvc_start_s);
  EXPECT_EQ(c.mvc_end_s, d.mvc_end_s);
  EXPECT_EQ(c.mvc_lead_s, d.mvc_lead_s);
  EXPECT_EQ(p.rest_biceps, q.rest_biceps);
  EXPECT_EQ(p.rest_triceps, q.rest_triceps);
  EXPECT_EQ(p.coc_window_samples, q.coc_window_samples);
  EXPECT_EQ(c.rest_from_window, d.rest_from_window);
  EXPECT_EQ(c.rest_start_s, d.rest_start_s);
  EXPECT_EQ(c.rest_end_s, d.rest_end_s);
  EXPECT_EQ(c.rest_quantile, d.rest_quantile);
  EXPECT_EQ(c.mvc_edge_s, d.mvc_edge_s);
  EXPECT_EQ(c.armband, d.armband);
  auto bad = config::ConfigReader::FromText("emg:\n  lowpass_hz: 3\n", "t.yaml");  // misplaced
  EXPECT_THROW(ReadConfig(bad), config::ConfigError);
  auto invalid =
      config::ConfigReader::FromText("mvc:\n  mode: fixed\nemg:\n  mvc_biceps: 0\n", "t.yaml");
  try {
    ReadConfig(invalid);
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("t.yaml:4: field 'emg.mvc_biceps'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tonus::coactivation_service
