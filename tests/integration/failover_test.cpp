// Fail-safe of the retuner with real processes: the damping service (the publisher of
// arm/impedance) is killed in the middle of a real-time replay; the retuner must switch to
// fallback within its deadline and publish the reason, and return to adaptive once a restarted
// damping service publishes again. Read from an independent subscriber's arrival times.

#include <gtest/gtest.h>

#include <thread>

#include "pipeline_fixture.hpp"

namespace tonus::testing {
namespace {

int64_t SystemNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

TEST(Failover, KilledImpedancePublisherGivesFallbackThenAdaptiveAfterRestart) {
  PipelineOptions options;
  options.lossless = false;   // live QoS: deadlines and liveliness as deployed
  options.replay_speed = 1.0;  // real time
  PipelineRun run("failover", options);
  run.StartReplay();
  // After the posture calibration hold and the MVC phase the chain is adaptive (real time: this
  // wait is part of the scenario, not a synchronisation guess).
  std::this_thread::sleep_for(std::chrono::seconds(10));
  const int64_t kill_ns = SystemNs();
  run.Service("damping")->Kill();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const int64_t restart_ns = SystemNs();
  run.StartService("damping");
  ASSERT_EQ(run.WaitReplay(), 0) << run.Logs();
  ASSERT_EQ(run.StopSubscribers(), 0) << run.Logs();

  const core::CsvTable a = core::ReadCsv(run.MonitorCsv("admittance"));
  const std::size_t arrival = a.Require("arrival_ns"), mode = a.Require("mode");
  int64_t last_adaptive_before_kill = 0, first_fallback_after_kill = 0,
          first_adaptive_after_restart = 0;
  for (const auto& row : a.rows) {
    const auto t = static_cast<int64_t>(row[arrival]);
    const bool fallback = row[mode] == 1.0;
    if (t < kill_ns && !fallback) last_adaptive_before_kill = t;
    if (t >= kill_ns && t < restart_ns && fallback && !first_fallback_after_kill)
      first_fallback_after_kill = t;
    if (t >= restart_ns && !fallback && !first_adaptive_after_restart)
      first_adaptive_after_restart = t;
  }
  ASSERT_GT(last_adaptive_before_kill, 0) << "the pipeline was adaptive before the kill\n"
                                          << run.Logs();
  ASSERT_GT(first_fallback_after_kill, 0) << "no fallback after the kill\n" << run.Logs();
  // Deadline of arm/impedance (200 ms) or the retuner's own staleness limit (100 ms), plus one
  // publish period and scheduling slack on a loaded 2-core machine.
  const double reaction_s = static_cast<double>(first_fallback_after_kill - kill_ns) / 1e9;
  EXPECT_LT(reaction_s, 1.0) << "fallback took " << reaction_s << " s";
  RecordProperty("fallback_reaction_s", std::to_string(reaction_s));
  ASSERT_GT(first_adaptive_after_restart, 0) << "never adaptive again\n" << run.Logs();
  const double resume_s = static_cast<double>(first_adaptive_after_restart - restart_ns) / 1e9;
  EXPECT_LT(resume_s, 8.0);
  RecordProperty("resume_after_restart_s", std::to_string(resume_s));
  // The reason was published with the fallback.
  const std::string reasons = launch::ReadFile(run.dir() + "/monitor/admittance_reasons.txt");
  EXPECT_NE(reasons.find(" 1 "), std::string::npos) << reasons;
  // Every process but the killed damping service exits 0 when stopped.
  const std::vector<std::string> bad = run.Finish();
  EXPECT_TRUE(bad.empty()) << ::testing::PrintToString(bad) << "\n" << run.Logs();
}

}  // namespace
}  // namespace tonus::testing
