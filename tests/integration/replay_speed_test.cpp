// A lossless replay as fast as the pipeline takes it publishes exactly what a lossless replay in
// real time publishes (issue 9 §1: bit-identical): the bundled recording is replayed twice
// through a fresh pipeline, once at 1x and once --max-speed, and every row the independent
// subscriber (tonus-monitor) recorded of posture, coactivation, stiffness and impedance is
// compared field for field, in arrival order, without the arrival time. The monitor writes
// doubles with 17 significant digits, so equal text is equal bits. Admittance runs on the
// retuner's own clock (wall time), so it is not comparable between the two runs.

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "pipeline_fixture.hpp"

namespace tonus::testing {
namespace {

const char* const kTopics[] = {"posture", "coactivation", "stiffness", "impedance"};

// Data lines of a monitor CSV (the header dropped) without the 3rd field (arrival_ns).
std::vector<std::string> RowsWithoutArrival(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const std::size_t a = line.find(',');
    const std::size_t b = a == std::string::npos ? a : line.find(',', a + 1);
    const std::size_t c = b == std::string::npos ? b : line.find(',', b + 1);
    rows.push_back(c == std::string::npos ? line : line.substr(0, b) + line.substr(c));
  }
  return rows;
}

struct RunRows {
  std::vector<std::vector<std::string>> rows;  // per kTopics entry
  int replay_code = -1;
  std::string logs;
};

RunRows RunOnce(const std::string& name, double speed) {
  PipelineOptions options;  // lossless
  options.replay_speed = speed;
  PipelineRun run(name, options);
  RunRows out;
  out.replay_code = run.Replay();
  run.StopSubscribers();
  for (const char* topic : kTopics) out.rows.push_back(RowsWithoutArrival(run.MonitorCsv(topic)));
  const std::vector<std::string> bad = run.Finish();
  for (const auto& b : bad) ADD_FAILURE() << name << ": process did not exit cleanly: " << b;
  out.logs = run.Logs();
  return out;
}

TEST(ReplaySpeed, MaxSpeedPublishesWhatRealTimePublishes) {
  const RunRows real_time = RunOnce("replay_speed_1x", 1.0);
  ASSERT_EQ(real_time.replay_code, 0) << real_time.logs;
  const RunRows max_speed = RunOnce("replay_speed_max", 0.0);
  ASSERT_EQ(max_speed.replay_code, 0) << max_speed.logs;
  for (std::size_t t = 0; t < std::size(kTopics); ++t) {
    const auto& a = real_time.rows[t];
    const auto& b = max_speed.rows[t];
    ASSERT_GT(a.size(), 100u) << kTopics[t] << ": too few rows at 1x\n" << real_time.logs;
    EXPECT_EQ(a.size(), b.size()) << kTopics[t] << ": rows at 1x vs at max speed";
    std::size_t differing = 0, first = 0;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
      if (a[i] != b[i] && differing++ == 0) first = i;
    EXPECT_EQ(differing, 0u) << kTopics[t] << ": first differing row " << first + 1
                             << "\n  1x:  " << (differing ? a[first] : "")
                             << "\n  max: " << (differing ? b[first] : "");
    RecordProperty(std::string(kTopics[t]) + "_rows", static_cast<int>(a.size()));
  }
}

}  // namespace
}  // namespace tonus::testing
