// Live mode (issue 9 §2) on the bundled recording, against replay mode: the pipeline run once in
// replay mode (lossless, as fast as it takes it: the deterministic reference) and once in live
// mode at real time on live QoS. What arrives at the independent subscriber (tonus-monitor):
// one posture, stiffness and impedance per upper-arm IMU sample in both; live-mode estimates
// within the documented bounds of the replay-mode ones at the same stamps
// (docs/services-control.md "Replay and live mode"); every live command within the bounds and
// passive, and more commands than postures (each impedance published, plus the 100 Hz ones).

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <vector>

#include "core/csv.hpp"
#include "pipeline_fixture.hpp"
#include "tools/bench/pipeline_compare.hpp"

namespace tonus::testing {
namespace {

struct ModeRun {
  int replay_code = -1;
  std::vector<std::string> unclean;  // processes that did not exit 0
  std::string logs;
  core::CsvTable posture, stiffness, impedance, admittance;
  std::size_t upper_imu_sent = 0;
};

ModeRun RunMode(const std::string& mode) {
  PipelineOptions options;
  options.mode = mode;
  if (mode == "live") {  // live QoS, real time: what a live mode is for
    options.lossless = false;
    options.replay_speed = 1.0;
    options.wait_wired = true;  // nothing lost to discovery between the services
  }
  PipelineRun run("live_mode_" + mode, options);
  ModeRun r;
  r.replay_code = run.Replay();
  run.StopSubscribers();
  r.unclean = run.Finish();
  r.logs = run.Logs();
  r.posture = core::ReadCsv(run.MonitorCsv("posture"));
  r.stiffness = core::ReadCsv(run.MonitorCsv("stiffness"));
  r.impedance = core::ReadCsv(run.MonitorCsv("impedance"));
  r.admittance = core::ReadCsv(run.MonitorCsv("admittance"));
  const YAML::Node summary = YAML::LoadFile(run.ReplaySummary());
  if (summary["sent"] && summary["sent"]["rt/tonus/myo/imu/upper_arm"])
    r.upper_imu_sent = summary["sent"]["rt/tonus/myo/imu/upper_arm"].as<std::size_t>();
  return r;
}

std::vector<bench::EstimatePoint> Points(const core::CsvTable& t) {
  const std::size_t k0 = t.Require("kxx"), p = t.Require("p"), valid = t.Require("valid");
  std::vector<bench::EstimatePoint> out;
  for (const auto& row : t.rows) {
    bench::EstimatePoint e;
    e.stamp_ns = static_cast<int64_t>(row[0]);  // the key: neither run restamps
    for (std::size_t j = 0; j < 9; ++j) e.k[j] = row[k0 + j];
    e.p = row[p];
    e.valid = row[valid] != 0.0;
    out.push_back(e);
  }
  return out;
}

class LiveMode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    replay_ = new ModeRun(RunMode("replay"));
    live_ = new ModeRun(RunMode("live"));
  }
  static void TearDownTestSuite() {
    delete replay_;
    delete live_;
  }
  static ModeRun* replay_;
  static ModeRun* live_;
};
ModeRun* LiveMode::replay_ = nullptr;
ModeRun* LiveMode::live_ = nullptr;

TEST_F(LiveMode, BothRunsExitCleanly) {
  EXPECT_EQ(replay_->replay_code, 0) << replay_->logs;
  EXPECT_TRUE(replay_->unclean.empty()) << ::testing::PrintToString(replay_->unclean);
  EXPECT_EQ(live_->replay_code, 0) << live_->logs;
  EXPECT_TRUE(live_->unclean.empty()) << ::testing::PrintToString(live_->unclean);
}

// Live mode never drops a sample for want of a pairing partner: one message per upper-arm IMU
// sample at every stage (live QoS at real time on one host: at most 1 % lost on the wire).
TEST_F(LiveMode, OnePostureStiffnessAndImpedancePerUpperArmSample) {
  ASSERT_GT(replay_->upper_imu_sent, 1000u);
  EXPECT_EQ(live_->upper_imu_sent, replay_->upper_imu_sent);
  EXPECT_EQ(replay_->posture.rows.size(), replay_->upper_imu_sent);
  const std::size_t n = live_->upper_imu_sent;
  for (const auto* t : {&live_->posture, &live_->stiffness, &live_->impedance}) {
    EXPECT_LE(t->rows.size(), n) << t->file;
    EXPECT_GE(t->rows.size(), n - n / 100) << t->file << "\n" << live_->logs;
  }
}

// The bounds docs/services-control.md states for the bundled recording: live-mode stiffness at a
// stamp within 5 % (median) of replay mode's, p within 0.01 (median); the same validity for at
// least 95 % of the stamps.
TEST_F(LiveMode, EstimatesWithinTheDocumentedBoundsOfReplayMode) {
  const bench::EstimateComparison c =
      bench::CompareEstimates(Points(replay_->stiffness), Points(live_->stiffness));
  RecordProperty("comparison", c.Summary());
  std::printf("%s\n", c.Summary().c_str());
  EXPECT_GE(c.matched, live_->stiffness.rows.size() - 2) << c.Summary();
  ASSERT_GT(c.both_valid, replay_->stiffness.rows.size() / 2) << c.Summary();
  EXPECT_LE(c.validity_differs, c.matched * 5 / 100) << c.Summary();
  EXPECT_LE(c.dk_rel_median, 0.05) << c.Summary();
  EXPECT_LE(c.dp_median, 0.01) << c.Summary();
}

TEST_F(LiveMode, EveryLiveCommandWithinBoundsAndPassive) {
  const core::CsvTable& a = live_->admittance;
  // Each impedance is published when it arrives, and the 100 Hz command goes on besides.
  EXPECT_GT(a.rows.size(), live_->impedance.rows.size()) << live_->logs;
  const std::size_t dd = a.Require("ddxx"), pm = a.Require("passivity_margin");
  for (const auto& row : a.rows) {
    for (int j : {0, 4, 8}) {
      EXPECT_GE(row[dd + j], 10.0 - 1e-9);
      EXPECT_LE(row[dd + j], 200.0 + 1e-9);
    }
    EXPECT_GE(row[pm], -1e-9);
  }
}

}  // namespace
}  // namespace tonus::testing
