// Several cells on one DDS domain (docs/dds.md, "Cells"): two pipelines in the cells "a" and
// "b" replay two disjoint windows of the bundled recording at the same time on one domain,
// beside a third pipeline in the default cell replaying cell a's window. A fourth pipeline, in
// the default cell on a domain of its own, replays cell b's window alone. Every service
// runs lossless, so the estimates are deterministic: each cell's monitor rows must equal, row
// for row and value for value, those of the pipeline without a cell that replayed the same
// input (no cross-talk: a sample of another cell would be an extra or a different row). One
// `tonus-monitor --cells a,b` beside them must write the same rows into DIR/a/ and DIR/b/.

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "pipeline_fixture.hpp"

namespace tonus::testing {
namespace {

// The replayed windows, s after the recording's first stamp: disjoint, so a row of the other
// cell cannot look like one of this cell's.
// 6 s each (~300 postures, ~1200 coactivations): enough rows, short on a loaded machine.
const std::vector<std::string> kWindowA = {"--start", "0", "--end", "6"};
const std::vector<std::string> kWindowB = {"--start", "6", "--end", "12"};
const char* const kReplayTopics[] = {"posture", "coactivation", "stiffness", "impedance"};

PipelineOptions Options(const std::string& cell, int domain) {
  PipelineOptions o;
  o.cell = cell;
  o.domain = domain;
  return o;
}

class Cells : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cell_a_ = new PipelineRun("cells_a", Options("a", -1));
    const int domain = cell_a_->domain();
    cell_b_ = new PipelineRun("cells_b", Options("b", domain));
    default_a_ = new PipelineRun("cells_default_a", Options("", domain));
    alone_b_ = new PipelineRun("cells_alone_b", Options("", -1));
    ASSERT_NE(alone_b_->domain(), domain);
    multi_dir_ = cell_a_->dir() + "/multi";
    multi_ = new launch::ChildProcess(
        {launch::Bin("tonus-monitor"), "--cells", "a,b", "--output", multi_dir_, "--domain",
         std::to_string(domain), "--lossless", "--ready-file", cell_a_->dir() + "/multi_ready"},
        cell_a_->dir() + "/multi_monitor.log");
    ASSERT_TRUE(launch::WaitUntil(
        [] { return std::ifstream(cell_a_->dir() + "/multi_ready").good() || !multi_->Running(); },
        std::chrono::seconds(90)))
        << "tonus-monitor --cells did not report matched writers:\n"
        << multi_->Log();
    ASSERT_TRUE(multi_->Running()) << multi_->Log();
    cell_a_->StartReplay(kWindowA);
    cell_b_->StartReplay(kWindowB);
    default_a_->StartReplay(kWindowA);
    alone_b_->StartReplay(kWindowB);
    for (PipelineRun* run : Runs()) replay_codes_.push_back(run->WaitReplay());
    for (PipelineRun* run : Runs()) run->StopSubscribers();
    // The multi-cell monitor stops once it holds what the per-cell monitors got (or after 60 s).
    launch::WaitUntil(
        [] {
          for (const char* topic : kReplayTopics)
            for (const auto& [cell, run] : {std::pair{"a", cell_a_}, std::pair{"b", cell_b_}})
              if (Lines(multi_dir_ + "/" + cell + "/" + topic + ".csv") <
                  Lines(run->MonitorCsv(topic)))
                return false;
          return true;
        },
        std::chrono::seconds(60));
    multi_code_ = multi_->Stop(std::chrono::seconds(10));
  }
  static void TearDownTestSuite() {
    delete multi_;
    for (PipelineRun* run : Runs()) delete run;
    cell_a_ = cell_b_ = default_a_ = alone_b_ = nullptr;
  }
  static std::vector<PipelineRun*> Runs() { return {cell_a_, cell_b_, default_a_, alone_b_}; }
  static std::string AllLogs() {
    std::string all;
    for (PipelineRun* run : Runs()) all += "==== " + run->dir() + "\n" + run->Logs();
    return all + "==== multi monitor\n" + (multi_ ? multi_->Log() : "");
  }
  static PipelineRun *cell_a_, *cell_b_, *default_a_, *alone_b_;
  static launch::ChildProcess* multi_;
  static std::string multi_dir_;
  static std::vector<int> replay_codes_;
  static int multi_code_;
};
PipelineRun* Cells::cell_a_ = nullptr;
PipelineRun* Cells::cell_b_ = nullptr;
PipelineRun* Cells::default_a_ = nullptr;
PipelineRun* Cells::alone_b_ = nullptr;
launch::ChildProcess* Cells::multi_ = nullptr;
std::string Cells::multi_dir_;
std::vector<int> Cells::replay_codes_;
int Cells::multi_code_ = -1;

TEST_F(Cells, EveryReplayAndTheMultiCellMonitorExitCleanly) {
  ASSERT_EQ(replay_codes_, (std::vector<int>{0, 0, 0, 0})) << AllLogs();
  EXPECT_EQ(multi_code_, 0) << multi_->Log();
}

// Cell a beside two other pipelines on its domain = the default cell beside them with the same
// input; cell b = the same input replayed on a domain of its own.
TEST_F(Cells, EachCellsRowsEqualASingleCellRunOfItsInput) {
  ASSERT_EQ(replay_codes_, (std::vector<int>{0, 0, 0, 0})) << AllLogs();
  for (const auto& [cell, reference] :
       {std::pair{cell_a_, default_a_}, std::pair{cell_b_, alone_b_}})
    for (const char* topic : kReplayTopics) {
      const auto got = MonitorRowsWithoutArrival(cell->MonitorCsv(topic));
      const auto want = MonitorRowsWithoutArrival(reference->MonitorCsv(topic));
      ASSERT_GT(want.size(), 100u) << reference->MonitorCsv(topic);
      ASSERT_EQ(got.size(), want.size()) << cell->options().cell << " " << topic;
      for (std::size_t i = 0; i < got.size(); ++i)
        ASSERT_EQ(got[i], want[i])
            << "cell " << cell->options().cell << " " << topic << " row " << i;
    }
}

// The two windows are disjoint: no row of one cell derives from a sensor sample of the other
// (source_stamp_ns, the second column).
TEST_F(Cells, NoStampOfOneCellArrivesInTheOther) {
  ASSERT_EQ(replay_codes_, (std::vector<int>{0, 0, 0, 0})) << AllLogs();
  const auto source_stamps = [](const std::string& path) {
    std::vector<std::string> stamps;
    const auto rows = MonitorRowsWithoutArrival(path);
    for (const std::string& row : rows) {  // data rows only
      const std::size_t a = row.find(',') + 1;
      const std::string stamp = row.substr(a, row.find(',', a) - a);
      if (stamp != "0") stamps.push_back(stamp);
    }
    return stamps;
  };
  for (const char* topic : kReplayTopics) {
    const auto a = source_stamps(cell_a_->MonitorCsv(topic));
    const auto b = source_stamps(cell_b_->MonitorCsv(topic));
    ASSERT_GT(a.size(), 100u) << topic;
    ASSERT_GT(b.size(), 100u) << topic;
    const std::set<std::string> in_a(a.begin(), a.end());
    for (const auto& stamp : b) EXPECT_EQ(in_a.count(stamp), 0u) << topic << " " << stamp;
  }
  // The admittance is the retuner's, on its own clock: its source stamp is that of the last
  // valid impedance it used (0 before one; the bundled recording's first 12 s have few valid
  // estimates, none after 6 s), and which one depends on timing. Every one it names must be
  // one of its own cell's impedances.
  for (PipelineRun* run : {cell_a_, cell_b_}) {
    const auto impedance = source_stamps(run->MonitorCsv("impedance"));
    const std::set<std::string> own(impedance.begin(), impedance.end());
    for (const auto& stamp : source_stamps(run->MonitorCsv("admittance")))
      EXPECT_EQ(own.count(stamp), 1u) << "cell " << run->options().cell << " admittance " << stamp;
  }
}

TEST_F(Cells, OneMonitorOfAllCellsWritesEachCellsRows) {
  ASSERT_EQ(replay_codes_, (std::vector<int>{0, 0, 0, 0})) << AllLogs();
  for (const auto& [cell, run] : {std::pair{"a", cell_a_}, std::pair{"b", cell_b_}})
    for (const char* topic : kReplayTopics) {
      const auto got = MonitorRowsWithoutArrival(multi_dir_ + "/" + cell + "/" + topic + ".csv");
      EXPECT_EQ(got, MonitorRowsWithoutArrival(run->MonitorCsv(topic))) << cell << " " << topic;
    }
  std::ifstream summary(multi_dir_ + "/a/summary.yaml");
  EXPECT_TRUE(summary.good()) << "no summary.yaml per cell";
}

// The status topic is per cell too: a cell's own subscriber hears only that cell's processes.
TEST_F(Cells, StatusTopicIsPerCellAndEveryProcessExitsCleanly) {
  for (PipelineRun* run : {cell_a_, cell_b_}) {
    const std::vector<std::string> bad = run->Finish();
    EXPECT_TRUE(bad.empty()) << ::testing::PrintToString(bad) << "\n" << run->Logs();
    std::set<uint32_t> pids = {static_cast<uint32_t>(run->Monitor()->pid()),
                               static_cast<uint32_t>(run->ReplayProcess()->pid())};
    for (const auto& s : run->options().services)
      pids.insert(static_cast<uint32_t>(run->Service(s)->pid()));
    std::set<std::string> processes;
    for (const auto& st : run->Statuses(false)) {
      EXPECT_EQ(pids.count(st.pid), 1u)
          << "cell " << run->options().cell << " heard " << st.process.Str() << " pid " << st.pid;
      processes.insert(st.process.Str());
    }
    EXPECT_EQ(processes.size(), run->options().services.size() + 2) << run->options().cell;
  }
  for (PipelineRun* run : {default_a_, alone_b_}) {
    const std::vector<std::string> bad = run->Finish();
    EXPECT_TRUE(bad.empty()) << ::testing::PrintToString(bad) << "\n" << run->Logs();
  }
}

}  // namespace
}  // namespace tonus::testing
