// The whole pipeline on the bundled recording, replayed as fast as the pipeline takes it without
// loss (every endpoint reliable keep-all with backpressure): every input sample is accounted for,
// and the stiffness the service published equals `tonus estimate` on the same inputs, value for
// value. Real processes on a private DDS domain; what arrives is read from an independent
// subscriber's CSV files, never from logs.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "core/csv.hpp"
#include "pipeline_fixture.hpp"
#include "recording/myo_csv.hpp"
#include "recording/robot_state_csv.hpp"

namespace tonus::testing {
namespace {

class PipelineReplay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    PipelineOptions options;
    run_ = new PipelineRun("pipeline_replay", options);
    replay_code_ = run_->Replay();
    run_->StopSubscribers();
  }
  static void TearDownTestSuite() {
    delete run_;
    run_ = nullptr;
  }
  static PipelineRun* run_;
  static int replay_code_;
};
PipelineRun* PipelineReplay::run_ = nullptr;
int PipelineReplay::replay_code_ = -1;

struct RecordingCounts {
  std::size_t upper_emg = 0, upper_imu = 0, fore_emg = 0, fore_imu = 0, robot = 0;
};

RecordingCounts CountRecording(const std::string& dir) {
  RecordingCounts c;
  const auto upper = recording::ReadMyoCsvSet(recording::FindMyoCsvSet(dir + "/upper_arm"));
  const auto fore = recording::ReadMyoCsvSet(recording::FindMyoCsvSet(dir + "/forearm"));
  c.upper_emg = upper.emg.size();
  c.upper_imu = upper.imu.size();
  c.fore_emg = fore.emg.size();
  c.fore_imu = fore.imu.size();
  c.robot = recording::ReadRobotStateCsv(dir + "/robot_state.csv").states.size();
  return c;
}

TEST_F(PipelineReplay, ReplayExitsCleanlyAndSendsEveryRow) {
  ASSERT_EQ(replay_code_, 0) << run_->Logs();
  const RecordingCounts rec = CountRecording(run_->options().recording);
  const YAML::Node summary = YAML::LoadFile(run_->ReplaySummary());
  const YAML::Node sent = summary["sent"];
  ASSERT_TRUE(sent) << "summary has no 'sent' map: " << run_->ReplaySummary();
  EXPECT_EQ(sent["rt/tonus/myo/emg"].as<std::size_t>(), rec.upper_emg + rec.fore_emg);
  EXPECT_EQ(sent["rt/tonus/myo/imu"].as<std::size_t>(), rec.upper_imu + rec.fore_imu);
  EXPECT_EQ(sent["rt/tonus/robot/state"].as<std::size_t>(), rec.robot);
}

// One arm/coactivation per upper-arm EMG sample, one arm/posture per upper-arm IMU sample, one
// arm/stiffness per posture (invalid ones flagged, not dropped), one arm/impedance per
// stiffness: nothing lost on the way.
TEST_F(PipelineReplay, EveryInputSampleIsAccountedFor) {
  ASSERT_EQ(replay_code_, 0) << run_->Logs();
  const RecordingCounts rec = CountRecording(run_->options().recording);
  const core::CsvTable posture = core::ReadCsv(run_->MonitorCsv("posture"));
  const core::CsvTable coactivation = core::ReadCsv(run_->MonitorCsv("coactivation"));
  const core::CsvTable stiffness = core::ReadCsv(run_->MonitorCsv("stiffness"));
  const core::CsvTable impedance = core::ReadCsv(run_->MonitorCsv("impedance"));
  EXPECT_EQ(coactivation.rows.size(), rec.upper_emg) << run_->Logs();
  EXPECT_EQ(posture.rows.size(), rec.upper_imu) << run_->Logs();
  std::size_t valid_postures = 0;
  const std::size_t valid_col = posture.Require("valid");
  for (const auto& row : posture.rows) valid_postures += row[valid_col] != 0.0;
  EXPECT_GT(valid_postures, rec.upper_imu / 2) << "most postures valid after calibration";
  EXPECT_EQ(stiffness.rows.size(), posture.rows.size());
  std::size_t valid_stiffness = 0;
  const std::size_t sv = stiffness.Require("valid"), sd = stiffness.Require("degraded");
  for (const auto& row : stiffness.rows) valid_stiffness += row[sv] != 0.0 || row[sd] != 0.0;
  EXPECT_EQ(valid_stiffness, valid_postures) << "every valid posture gives an estimate";
  EXPECT_EQ(impedance.rows.size(), stiffness.rows.size());
  // Stamps: every stiffness derives from a posture with the same stamps.
  std::map<long long, std::size_t> posture_by_stamp;
  for (std::size_t i = 0; i < posture.rows.size(); ++i)
    posture_by_stamp[static_cast<long long>(posture.rows[i][0])] = i;
  for (const auto& row : stiffness.rows)
    EXPECT_TRUE(posture_by_stamp.count(static_cast<long long>(row[0])))
        << "stiffness stamp " << static_cast<long long>(row[0]) << " has no posture";
}

TEST_F(PipelineReplay, StiffnessEqualsTonusEstimateValueForValue) {
  ASSERT_EQ(replay_code_, 0) << run_->Logs();
  const core::CsvTable posture = core::ReadCsv(run_->MonitorCsv("posture"));
  const core::CsvTable stiffness = core::ReadCsv(run_->MonitorCsv("stiffness"));
  ASSERT_GT(stiffness.rows.size(), 100u);
  std::map<long long, const std::vector<double>*> posture_by_stamp;
  for (const auto& row : posture.rows) posture_by_stamp[static_cast<long long>(row[0])] = &row;
  // The input of `tonus estimate`: t = the stamp, q from the posture, p the one the service used.
  const std::string input = run_->dir() + "/estimate_in.csv";
  const std::string output = run_->dir() + "/estimate_out.csv";
  {
    std::ofstream in(input);
    in << "t,q1,q2,q3,q4,q5,q6,q7,p\n";
    const std::size_t p_col = stiffness.Require("p"), q1 = posture.Require("q1");
    for (const auto& row : stiffness.rows) {
      const auto* q = posture_by_stamp.at(static_cast<long long>(row[0]));
      in << core::FormatDouble(row[0] * 1e-9);
      for (int j = 0; j < 7; ++j) in << ',' << core::FormatDouble((*q)[q1 + j]);
      in << ',' << core::FormatDouble(row[p_col]) << '\n';
    }
  }
  const std::string cmd = launch::Bin("tonus") + " estimate --calibration " + TONUS_SOURCE_DIR +
                          "/deploy/config/calibration.yaml --input " + input + " --output " +
                          output;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const core::CsvTable offline = core::ReadCsv(output);
  ASSERT_EQ(offline.rows.size(), stiffness.rows.size());
  const std::size_t k0 = stiffness.Require("kxx"), c_col = stiffness.Require("c"),
                    valid = stiffness.Require("valid"), pvalid = posture.Require("valid");
  std::size_t compared = 0;
  for (std::size_t i = 0; i < stiffness.rows.size(); ++i) {
    const auto& s_row = stiffness.rows[i];
    const auto* q = posture_by_stamp.at(static_cast<long long>(s_row[0]));
    if ((*q)[pvalid] == 0.0) {
      // An invalid posture is published as an invalid estimate with zero stiffness.
      EXPECT_EQ(s_row[valid], 0.0) << "row " << i;
      for (int j = 0; j < 9; ++j) EXPECT_EQ(s_row[k0 + j], 0.0) << "row " << i;
      continue;
    }
    for (int j = 0; j < 9; ++j)
      ASSERT_EQ(s_row[k0 + j], offline.rows[i][1 + j]) << "row " << i << " k" << j;
    ASSERT_EQ(s_row[c_col], offline.rows[i][10]) << "row " << i;
    ASSERT_EQ(s_row[valid], offline.rows[i][11]) << "row " << i;
    ++compared;
  }
  EXPECT_GT(compared, stiffness.rows.size() / 2);
  RecordProperty("compared_rows", static_cast<int>(compared));
}

TEST_F(PipelineReplay, AdmittanceStaysWithinBoundsAndPassive) {
  ASSERT_EQ(replay_code_, 0) << run_->Logs();
  const core::CsvTable admittance = core::ReadCsv(run_->MonitorCsv("admittance"));
  ASSERT_GT(admittance.rows.size(), 10u) << run_->Logs();
  const std::size_t dd = admittance.Require("ddxx"), pm = admittance.Require("passivity_margin");
  for (const auto& row : admittance.rows) {
    for (int j : {0, 4, 8}) {
      EXPECT_GE(row[dd + j], 10.0 - 1e-9);
      EXPECT_LE(row[dd + j], 200.0 + 1e-9);
    }
    EXPECT_GE(row[pm], -1e-9);
  }
}

// Every process exits 0 when stopped (no abort at shutdown, nothing lost under --lossless: a
// lost sample makes a service exit 3) and prints its transport counters on exit.
TEST_F(PipelineReplay, EveryProcessExitsCleanlyAndPrintsItsCounts) {
  const std::vector<std::string> bad = run_->Finish();
  EXPECT_TRUE(bad.empty()) << ::testing::PrintToString(bad) << "\n" << run_->Logs();
  for (const char* service : {"posture", "coactivation", "stiffness", "damping", "retuner"}) {
    const std::string log = run_->Service(service)->Log();
    EXPECT_NE(log.find("dds: published"), std::string::npos) << service << ":\n" << log;
    EXPECT_NE(log.find("(failed 0), received"), std::string::npos) << service << ":\n" << log;
  }
}

// The status topic: the last status of every process (sent on exit) carries its exit code and
// the counts of what it did, and those equal what arrived. Runs after the test above (Finish).
TEST_F(PipelineReplay, LastStatusOfEveryProcessEqualsWhatArrived) {
  ASSERT_EQ(replay_code_, 0) << run_->Logs();
  if (!run_->finished()) {
    EXPECT_TRUE(run_->Finish().empty()) << run_->Logs();
  }
  std::map<std::string, msg::ProcessStatus> last;
  for (const auto& s : run_->Statuses(true)) {
    EXPECT_EQ(last.count(s.process.Str()), 0u) << "two last statuses of " << s.process.Str();
    last[s.process.Str()] = s;
  }
  auto rows = [&](const char* topic) { return core::ReadCsv(run_->MonitorCsv(topic)).rows.size(); };
  std::vector<std::string> names = run_->options().services;
  names.push_back("monitor");
  names.push_back("replay");
  for (const auto& name : names) {
    ASSERT_EQ(last.count(name), 1u) << "no last status from " << name << "\n" << run_->Logs();
    const msg::ProcessStatus& s = last.at(name);
    launch::ChildProcess* p = name == "monitor"  ? run_->Monitor()
                              : name == "replay" ? run_->ReplayProcess()
                                                 : run_->Service(name);
    EXPECT_EQ(s.pid, static_cast<uint32_t>(p->pid())) << name;
    EXPECT_EQ(s.exit_code, run_->ExitCode(name)) << name;
    EXPECT_EQ(s.exit_code, 0) << name;
    EXPECT_EQ(s.publish_failed, 0u) << name;
    EXPECT_EQ(s.dropped, 0u) << name;
    EXPECT_EQ(s.listener_errors, 0u) << name;
    EXPECT_EQ(s.events_dropped, 0u) << name;
    EXPECT_GT(s.uptime_s, 0.0) << name;
  }
  // What each one says it published is what the monitor (or the replay summary) has.
  const uint64_t replayed = YAML::LoadFile(run_->ReplaySummary())["sent_total"].as<uint64_t>();
  EXPECT_EQ(last.at("replay").published, replayed);
  EXPECT_EQ(last.at("replay").outputs, static_cast<int64_t>(replayed));
  EXPECT_EQ(last.at("stiffness").outputs, static_cast<int64_t>(rows("stiffness")));
  EXPECT_EQ(last.at("stiffness").published, rows("stiffness"));
  EXPECT_EQ(last.at("stiffness").inputs, static_cast<int64_t>(rows("posture")));
  EXPECT_EQ(last.at("damping").outputs, static_cast<int64_t>(rows("impedance")));
  EXPECT_EQ(last.at("damping").published, rows("impedance"));
  EXPECT_EQ(last.at("posture").published, rows("posture"));
  EXPECT_EQ(last.at("coactivation").published, rows("coactivation"));
  // Node-level counts of posture, coactivation and the retuner against what arrived (the replay
  // summary gives the inputs: every IMU sample and robot state, every EMG sample).
  const YAML::Node sent = YAML::LoadFile(run_->ReplaySummary())["topics"];
  const auto topic_sent = [&](const char* t) { return sent[t]["sent"].as<int64_t>(); };
  EXPECT_EQ(last.at("posture").outputs, static_cast<int64_t>(rows("posture")));
  EXPECT_EQ(last.at("posture").inputs,
            topic_sent("rt/tonus/myo/imu") + topic_sent("rt/tonus/robot/state"));
  EXPECT_EQ(last.at("posture").failures, 0);
  EXPECT_EQ(last.at("coactivation").outputs, static_cast<int64_t>(rows("coactivation")));
  EXPECT_EQ(last.at("coactivation").inputs, topic_sent("rt/tonus/myo/emg"));
  EXPECT_EQ(last.at("coactivation").failures, 0);
  EXPECT_EQ(last.at("retuner").outputs, static_cast<int64_t>(last.at("retuner").published));
  EXPECT_EQ(last.at("retuner").inputs, static_cast<int64_t>(rows("impedance")));
  EXPECT_EQ(last.at("retuner").failures, 0);
  const uint64_t monitored = rows("posture") + rows("coactivation") + rows("stiffness") +
                             rows("impedance") + rows("admittance");
  EXPECT_EQ(last.at("monitor").received, monitored);
  EXPECT_EQ(last.at("monitor").inputs, static_cast<int64_t>(monitored));
  // The monitor recorded the statuses it saw (status.csv, docs/monitor.md).
  std::ifstream status_csv(run_->dir() + "/monitor/status.csv");
  std::string header, row;
  std::getline(status_csv, header);
  EXPECT_EQ(header.substr(0, 31), "arrival_ns,stamp_ns,process,pid");
  EXPECT_TRUE(std::getline(status_csv, row)) << "status.csv has no row";
}

}  // namespace
}  // namespace tonus::testing
