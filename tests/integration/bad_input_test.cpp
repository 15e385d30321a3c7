// Bad configuration and corrupt recordings with real processes: a service given a missing
// config file, a field of the wrong type or a value out of range exits non-zero with a message
// that names the field; a recording with corrupt rows is replayed except those rows, each
// reported with its file and line.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "dds/domain_lease.hpp"
#include "pipeline_fixture.hpp"
#include "recording/myo_csv.hpp"
#include "recording/robot_state_csv.hpp"

namespace tonus::testing {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string service;
  std::string config;      // file in deploy/config
  std::string pattern;     // regex of the line to change
  std::string wrong_type;  // replacement with a wrong type
  std::string out_of_range;  // replacement with a value out of range
  std::string field;       // what the message must name
};

const Case kCases[] = {
    {"stiffness", "stiffness.yaml", R"(  max_hold_s: [0-9.]+)", "  max_hold_s: soon",
     "  max_hold_s: -1", "max_hold_s"},
    {"retuner", "retuner.yaml", R"(  d_min: +[0-9.]+)", "  d_min: lots", "  d_min: -5", "d_min"},
    {"posture", "posture.yaml", R"(  hold_s: [0-9.]+)", "  hold_s: [1, 2]", "  hold_s: -1",
     "hold_s"},
    {"coactivation", "coactivation.yaml", R"(    lowpass_hz: [0-9.]+)", "    lowpass_hz: fast",
     "    lowpass_hz: 500", "lowpass_hz"},
    {"damping", "damping.yaml", R"(  radius: [0-9.]+)", "  radius: far", "  radius: -1",
     "radius"},
    {"calibration", "calibration_service.yaml", R"(poll_s: [0-9.]+)", "poll_s: often",
     "poll_s: -1", "poll_s"},
};

struct Outcome {
  int code = 0;
  std::string log;
};

Outcome RunService(const std::string& service, const std::string& config, const std::string& dir) {
  const std::string log = dir + "/" + service + "_" + std::to_string(std::rand()) + ".log";
  launch::ChildProcess p({launch::Bin("tonus-" + service), "--config", config, "--domain",
                          std::to_string(dds::TestDomain(0))},
                         log);
  const auto code = p.Wait(std::chrono::seconds(20));
  if (!code) {
    p.Kill();
    return {-100, p.Log()};
  }
  return {*code, p.Log()};
}

std::string Mutated(const Case& c, const std::string& replacement, const std::string& dir,
                    const std::string& tag) {
  const std::string text =
      launch::ReadFile(std::string(TONUS_SOURCE_DIR) + "/deploy/config/" + c.config);
  const std::regex pattern(c.pattern);
  EXPECT_TRUE(std::regex_search(text, pattern)) << c.config << " has no line " << c.pattern;
  const std::string path = dir + "/" + c.service + "_" + tag + ".yaml";
  std::ofstream(path) << std::regex_replace(text, pattern, replacement,
                                            std::regex_constants::format_first_only);
  return path;
}

TEST(BadConfig, EveryServiceNamesTheField) {
  const std::string dir = launch::MakeTempDir("bad_config");
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.service);
    const Outcome missing = RunService(c.service, dir + "/does_not_exist.yaml", dir);
    EXPECT_NE(missing.code, 0);
    EXPECT_NE(missing.log.find("does_not_exist.yaml"), std::string::npos) << missing.log;
    for (const auto& [replacement, tag] :
         {std::pair{c.wrong_type, "type"}, std::pair{c.out_of_range, "range"}}) {
      const Outcome bad = RunService(c.service, Mutated(c, replacement, dir, tag), dir);
      EXPECT_EQ(bad.code, 1) << tag << ": " << bad.log;
      EXPECT_NE(bad.log.find(c.field), std::string::npos) << tag << ": " << bad.log;
    }
  }
  if (!::testing::Test::HasFailure()) launch::RemoveTree(dir);
}

// Corrupts line `line` (1-based) of `path` by replacing its second field with `value`.
void CorruptLine(const std::string& path, int line, const std::string& value) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_GT(static_cast<int>(lines.size()), line);
  std::string& l = lines[static_cast<std::size_t>(line - 1)];
  const auto a = l.find(','), b = l.find(',', a + 1);
  l = l.substr(0, a + 1) + value + l.substr(b);
  std::ofstream out(path, std::ios::trunc);
  for (const auto& x : lines) out << x << '\n';
}

std::string FindFile(const std::string& dir, const std::string& prefix) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(prefix, 0) == 0) return e.path().string();
  return "";
}

TEST(CorruptRecording, BadRowsAreReportedWithFileAndLineAndTheRestReplayed) {
  const std::string dir = launch::MakeTempDir("corrupt_recording");
  const std::string rec = dir + "/session";
  fs::copy(std::string(TONUS_SOURCE_DIR) + "/replay/data/session-p5p7", rec,
           fs::copy_options::recursive);
  const std::string emg = FindFile(rec + "/upper_arm", "emg-");
  const std::string orientation = FindFile(rec + "/forearm", "orientation-");
  const std::string robot = rec + "/robot_state.csv";
  const auto good_upper = recording::ReadMyoCsvSet(recording::FindMyoCsvSet(rec + "/upper_arm"));
  const auto good_fore = recording::ReadMyoCsvSet(recording::FindMyoCsvSet(rec + "/forearm"));
  const auto good_robot = recording::ReadRobotStateCsv(robot);
  CorruptLine(emg, 50, "abc");
  CorruptLine(emg, 51, "300");  // outside int8
  CorruptLine(orientation, 30, "nan");
  CorruptLine(robot, 20, "x1");
  const std::string summary = dir + "/summary.yaml";
  launch::ChildProcess replay(
      {launch::Bin("tonus-replay"), "--domain", std::to_string(dds::TestDomain(1)), "--myo-upper",
       rec + "/upper_arm",
       "--myo-forearm", rec + "/forearm", "--robot", robot, "--speed", "200", "--summary", summary},
      dir + "/replay.log");
  const auto code = replay.Wait(std::chrono::seconds(60));
  ASSERT_TRUE(code.has_value());
  // Nobody subscribes on this domain: the replay says so and exits 1 (issue 13: failures that
  // speak), after reporting the corrupt rows and writing its summary.
  EXPECT_EQ(*code, 1) << replay.Log();
  const std::string log = replay.Log();
  EXPECT_NE(log.find("sent into nothing"), std::string::npos) << log;
  for (const auto& where : {emg + ":50", emg + ":51", orientation + ":30", robot + ":20"})
    EXPECT_NE(log.find(where), std::string::npos) << where << " not reported:\n" << log;
  const YAML::Node s = YAML::LoadFile(summary);
  EXPECT_EQ(s["sent"]["rt/tonus/myo/emg"].as<std::size_t>(),
            good_upper.emg.size() + good_fore.emg.size() - 2);
  EXPECT_EQ(s["sent"]["rt/tonus/myo/imu"].as<std::size_t>(),
            good_upper.imu.size() + good_fore.imu.size() - 1);
  EXPECT_EQ(s["sent"]["rt/tonus/robot/state"].as<std::size_t>(), good_robot.states.size() - 1);
  if (!::testing::Test::HasFailure()) launch::RemoveTree(dir);
}

// A monitor that received nothing (no publisher on its domain, or a transport mismatch) says
// so and exits 1.
TEST(FailuresSpeak, MonitorThatReceivedNothingExitsOne) {
  const std::string dir = launch::MakeTempDir("monitor_nothing");
  launch::ChildProcess monitor({launch::Bin("tonus-monitor"), "--domain",
                                std::to_string(dds::TestDomain(2)), "--output", dir + "/out",
                                "--duration", "1.5"},
                               dir + "/monitor.log");
  const auto code = monitor.Wait(std::chrono::seconds(60));
  ASSERT_TRUE(code.has_value()) << monitor.Log();
  EXPECT_EQ(*code, 1) << monitor.Log();
  EXPECT_NE(monitor.Log().find("received nothing"), std::string::npos) << monitor.Log();
  if (!::testing::Test::HasFailure()) launch::RemoveTree(dir);
}

}  // namespace
}  // namespace tonus::testing
