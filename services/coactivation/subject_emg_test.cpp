// A subject's EMG calibration (issue 14, `tonus mvc` = emg::CalibrateSession):
//   - on the bundled session it picks the synthesiser's channels (session.yaml: 7 / 0) and gives
//     exactly the MVC and rest floor the coactivation service computes live (offline = live);
//   - on synthesised sessions with known answers: a band worn turned by 3 pods moves the channels
//     by 3 with identical values; the MVC scales with the synthesiser's MVC gain and is within
//     5 % of the MVC of a 30 s contraction of the same material; a dead pod and saturation are
//     reported, a dead chosen channel is refused;
//   - the service takes the channels (and, with mvc.mode calibration, MVC and floor) from the
//     calibration, and refuses a config that sets other channels.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "config/yaml_config.hpp"
#include "dds/in_memory_transport.hpp"
#include "emg/session_calibration.hpp"
#include "recording/myo_csv.hpp"
#include "recording/synthesis.hpp"
#include "services/coactivation/coactivation_node.hpp"

namespace tonus::coactivation_service {
namespace {

namespace fs = std::filesystem;

struct Emg {
  std::vector<int64_t> stamps;
  std::vector<emg::RawEmgSample> samples;
};

Emg ReadUpperArm(const std::string& session) {
  const auto set = recording::ReadMyoCsvSet(recording::FindMyoCsvSet(session + "/upper_arm"));
  Emg e;
  for (const auto& r : set.emg) {
    e.stamps.push_back(r.stamp_ns);
    e.samples.push_back(r.emg);
  }
  return e;
}

class Synthesised : public ::testing::Test {
 protected:
  fs::path dir_ = fs::path(::testing::TempDir()) /
                  ("tonus_subject_emg_" + std::to_string(::getpid()) + "_" +
                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // A short session (no repetitions after the calibration phases matter here).
  Emg Make(const std::string& name, double mvc_s, double gain, int pod_shift) {
    recording::SynthesisOptions o;
    o.output_dir = (dir_ / name).string();
    o.myo_readings_dir = std::string(TONUS_SOURCE_DIR) + "/deploy/data/myo-readings";
    o.repetitions = 1;
    o.mvc_s = mvc_s;
    o.mvc_gain = gain;
    o.emg_pod_shift = pod_shift;
    recording::SynthesizeSession(o);
    return ReadUpperArm(o.output_dir);
  }
};

TEST(SubjectEmg, BundledSessionGivesTheServicesNumbers) {
  const std::string session = std::string(TONUS_SOURCE_DIR) + "/replay/data/session-p5p7";
  const Emg e = ReadUpperArm(session);
  const emg::SessionCalibration r = emg::CalibrateSession(e.stamps, e.samples, {});
  EXPECT_EQ(r.biceps_channel, 7);  // session.yaml emg_channels
  EXPECT_EQ(r.triceps_channel, 0);
  EXPECT_TRUE(r.dead.empty());
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  std::printf(
      "bundled: contrast ch7 %.2f ch0 %.2f, margin %.2f; MVC %.4f / %.4f, rest %.4f / %.4f\n",
      r.contrast[7], r.contrast[0], r.pick_margin, r.mvc[7], r.mvc[0], r.rest[7], r.rest[0]);

  auto reader = config::ConfigReader::FromFile(std::string(TONUS_SOURCE_DIR) +
                                               "/deploy/config/coactivation.yaml");
  dds::InMemoryTransport transport;
  dds::EndpointOptions big;
  big.queue_capacity = 20000;
  auto publisher = transport.CreatePublisher<msg::EmgSample>();
  CoactivationNode node(ReadConfig(reader), transport, big);
  for (std::size_t i = 0; i < e.samples.size() && !node.mvc_known(); ++i) {
    msg::EmgSample s;
    s.stamp_ns = s.source_stamp_ns = e.stamps[i];
    s.seq = static_cast<uint32_t>(i);
    s.emg = e.samples[i];
    publisher->Publish(s);
    node.ProcessPending();
  }
  ASSERT_TRUE(node.mvc_known());
  EXPECT_NEAR(node.mvc_biceps(), r.mvc[7], 1e-12 * r.mvc[7]);
  EXPECT_NEAR(node.mvc_triceps(), r.mvc[0], 1e-12 * r.mvc[0]);
  EXPECT_NEAR(node.rest_biceps(), r.rest[7], 1e-12 * r.rest[7]);
  EXPECT_NEAR(node.rest_triceps(), r.rest[0], 1e-12 * r.rest[0]);
}

TEST_F(Synthesised, ChannelsFollowTheBandAndTheMvcItsGain) {
  const Emg base = Make("base", 8.0, 1.0, 0);
  const Emg shifted = Make("shifted", 8.0, 1.0, 3);
  const Emg half = Make("half", 8.0, 0.5, 0);
  const Emg reference = Make("reference", 30.0, 1.0, 0);
  emg::SessionCalibrationOptions o;
  o.mvc_end_s = 3.0 + 8.0;
  const auto rb = emg::CalibrateSession(base.stamps, base.samples, o);
  const auto rs = emg::CalibrateSession(shifted.stamps, shifted.samples, o);
  const auto rh = emg::CalibrateSession(half.stamps, half.samples, o);
  o.mvc_end_s = 3.0 + 30.0;
  const auto rr = emg::CalibrateSession(reference.stamps, reference.samples, o);
  EXPECT_EQ(rb.biceps_channel, 7);
  EXPECT_EQ(rb.triceps_channel, 0);
  EXPECT_EQ(rs.biceps_channel, 2);   // (7 + 3) % 8
  EXPECT_EQ(rs.triceps_channel, 3);  // (0 + 3) % 8
  EXPECT_EQ(rs.mvc[2], rb.mvc[7]);   // the same samples on other pods
  EXPECT_EQ(rs.mvc[3], rb.mvc[0]);
  for (int c : {7, 0}) {
    const auto u = static_cast<std::size_t>(c);
    std::printf("ch %d: MVC 8 s %.4f, 30 s %.4f (%+.2f %%), gain 0.5: ratio %.4f\n", c, rb.mvc[u],
                rr.mvc[u], 100.0 * (rb.mvc[u] / rr.mvc[u] - 1.0), rh.mvc[u] / rb.mvc[u]);
    EXPECT_NEAR(rb.mvc[u] / rr.mvc[u], 1.0, 0.05);
    EXPECT_NEAR(rh.mvc[u] / rb.mvc[u], 0.5, 0.05 * 0.5);
  }
}

TEST_F(Synthesised, DeadPodsAndSaturationAreReported) {
  Emg e = Make("dead", 2.0, 1.0, 0);
  for (auto& s : e.samples) s[7] = 0;  // the biceps pod lifted
  const auto r = emg::CalibrateSession(e.stamps, e.samples, {});
  ASSERT_EQ(r.dead, std::vector<int>{7});
  EXPECT_NE(r.biceps_channel, 7);
  EXPECT_NE(r.triceps_channel, 7);
  EXPECT_FALSE(r.warnings.empty());
  emg::SessionCalibrationOptions forced;
  forced.biceps_channel = 7;
  forced.triceps_channel = 0;
  try {
    emg::CalibrateSession(e.stamps, e.samples, forced);
    FAIL() << "a dead chosen channel was accepted";
  } catch (const std::invalid_argument& x) {
    EXPECT_NE(std::string(x.what()).find("biceps channel 7 is dead"), std::string::npos)
        << x.what();
  }
  // A gain that drives the fist material into the int8 rails: saturation reported and warned.
  const Emg loud = Make("loud", 2.0, 4.0, 0);
  const auto rl = emg::CalibrateSession(loud.stamps, loud.samples, {});
  std::printf("gain 4: saturation ch7 %.3f ch0 %.3f\n", rl.saturation[7], rl.saturation[0]);
  EXPECT_GT(rl.saturation[7], 0.01);
  bool warned = false;
  for (const auto& w : rl.warnings) warned |= w.find("saturated") != std::string::npos;
  EXPECT_TRUE(warned);
  const Emg normal = Make("normal", 2.0, 1.0, 0);
  EXPECT_LT(emg::CalibrateSession(normal.stamps, normal.samples, {}).saturation[7], 0.01);
}

TEST(SubjectEmg, ServiceTakesTheCalibrationsChannels) {
  auto reader = config::ConfigReader::FromFile(std::string(TONUS_SOURCE_DIR) +
                                               "/deploy/config/coactivation.yaml");
  CoactivationNodeConfig c = ReadConfig(reader);
  EXPECT_FALSE(c.channels_from_config);  // the shipped config does not repeat them
  ApplySubjectEmg(2, 3, 25.0, 20.0, 1.5, 1.0, "cal.yaml", &c);
  EXPECT_EQ(c.processor.biceps_channel, 2);
  EXPECT_EQ(c.processor.triceps_channel, 3);
  EXPECT_EQ(c.mvc_mode, MvcMode::kWindow);  // MVC still from the session's window
  CoactivationNodeConfig fixed;
  fixed.mvc_from_calibration = true;
  ApplySubjectEmg(2, 3, 25.0, 20.0, 1.5, 1.0, "cal.yaml", &fixed);
  EXPECT_EQ(fixed.mvc_mode, MvcMode::kFixed);
  EXPECT_FALSE(fixed.rest_from_window);
  EXPECT_EQ(fixed.processor.mvc_biceps, 25.0);
  EXPECT_EQ(fixed.processor.rest_triceps, 1.0);
  CoactivationNodeConfig other;
  other.channels_from_config = true;  // an old config naming 7 / 0
  try {
    ApplySubjectEmg(2, 3, 25.0, 20.0, 1.5, 1.0, "cal.yaml", &other);
    FAIL() << "conflicting channels accepted";
  } catch (const std::invalid_argument& x) {
    EXPECT_NE(std::string(x.what()).find("7 / 0 differ from the calibration's 2 / 3"),
              std::string::npos)
        << x.what();
  }
}

}  // namespace
}  // namespace tonus::coactivation_service
