// Lossless means lossless also when a subscriber stalls: the independent subscriber
// (tonus-monitor) is SIGSTOPped for 6 s and then for 25 s in the middle of a max-speed lossless
// replay. The contract (docs/dds.md, "Stalled subscribers"): the stalled reader holds every
// writer of the chain back (reliable keep-all, 60 s max blocking, a 120 s participant lease
// under --lossless), so when it resumes every sample still arrives; every process exits 0. If a
// writer ever gave up, the service would count the refused sample and exit 3, and the replay
// would exit non-zero: never a silent success.

#include <gtest/gtest.h>
#include <signal.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <thread>

#include "pipeline_fixture.hpp"
#include "recording/myo_csv.hpp"

namespace tonus::testing {
namespace {

std::size_t Rows(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n > 0 ? n - 1 : 0;
}

TEST(StalledSubscriber, SigstopOf6And25SecondsLosesNothing) {
  PipelineOptions options;
  PipelineRun run("stall", options);
  // Long enough that both stalls happen while the replay runs: at ~20x real time 3 loops could
  // end before the second stall (the monitor's histories absorb ~2 loops during the first).
  // 8 loops took 249 s of the 300 s ctest timeout at load average 24; 5 leave ~2 loops after
  // the first stall.
  constexpr int kLoops = 5;
  run.StartReplay({"--loops", std::to_string(kLoops)});
  const std::string coactivation = run.MonitorCsv("coactivation");
  for (const int stall_s : {6, 25}) {
    // Event: the monitor is receiving (more than before) when it is stopped.
    const std::size_t before = Rows(coactivation);
    ASSERT_TRUE(launch::WaitUntil([&] { return Rows(coactivation) > before + 500; },
                                  std::chrono::seconds(120)))
        << "monitor not receiving before the " << stall_s << " s stall\n"
        << run.Logs();
    ASSERT_TRUE(run.ReplayProcess()->Running())
        << "the replay ended before the " << stall_s << " s stall: lengthen it\n"
        << run.Logs();
    ASSERT_TRUE(run.Monitor()->Signal(SIGSTOP));
    std::this_thread::sleep_for(std::chrono::seconds(stall_s));  // the stall itself
    const bool resumed = run.Monitor()->Signal(SIGCONT);
    ASSERT_TRUE(resumed) << "the monitor ended during the " << stall_s << " s stall (exit "
                         << run.Monitor()->Wait(std::chrono::milliseconds(0)).value_or(-999)
                         << ")\n"
                         << run.Logs();
  }
  ASSERT_EQ(run.WaitReplay(), 0) << run.Logs();
  ASSERT_EQ(run.StopSubscribers(), 0) << run.Logs();

  const std::string rec = run.options().recording;
  const auto upper = recording::ReadMyoCsvSet(recording::FindMyoCsvSet(rec + "/upper_arm"));
  const std::size_t emg = upper.emg.size() * kLoops, imu = upper.imu.size() * kLoops;
  EXPECT_EQ(Rows(coactivation), emg) << run.Logs();
  EXPECT_EQ(Rows(run.MonitorCsv("posture")), imu) << run.Logs();
  EXPECT_EQ(Rows(run.MonitorCsv("stiffness")), imu) << run.Logs();
  EXPECT_EQ(Rows(run.MonitorCsv("impedance")), imu) << run.Logs();
  const YAML::Node summary = YAML::LoadFile(run.ReplaySummary());
  for (const auto& topic : summary["topics"])
    EXPECT_EQ(topic.second["failed"].as<uint64_t>(), 0u) << topic.first.as<std::string>();
  const std::vector<std::string> bad = run.Finish();
  EXPECT_TRUE(bad.empty()) << ::testing::PrintToString(bad) << "\n" << run.Logs();
}

}  // namespace
}  // namespace tonus::testing
