// DDS Security seen from outside the pipeline (docs/security.md). The whole pipeline replays the
// bundled recording twice on UDP loopback, each time on its own leased domain: plain, then
// secured with a fresh `tonus-security init` directory. During each run
//  - a raw packet socket on lo captures every UDP datagram of the run's domain and looks for the
//    wire bytes of the recording's EMG samples (emg_wire_pattern.hpp);
//  - a Cyclone DDS program without credentials (cyclone_intruder.c) reads EMG, IMU, estimates and
//    commands and injects admittance commands with d_d = 12345 N s/m.
// Plain, the EMG bytes are on the wire and the intruder reads and writes; secured, neither: the
// same checks on both runs, so each one can fail. And the secured pipeline's estimates equal the
// plain pipeline's, value for value (lossless replay: they are deterministic).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "emg_wire_pattern.hpp"
#include "loopback_capture.hpp"
#include "pipeline_fixture.hpp"
#include "recording/myo_csv.hpp"

namespace tonus::testing {
namespace {

constexpr double kIntruderDamping = 12345.0;  // N s/m, cyclone_intruder.c

std::vector<EmgWireSample> RecordingEmg(const std::string& recording) {
  std::vector<EmgWireSample> out;
  const std::pair<const char*, uint8_t> sets[] = {{"/upper_arm", 0}, {"/forearm", 1}};
  for (const auto& [dir, band] : sets) {
    const auto set = recording::ReadMyoCsvSet(recording::FindMyoCsvSet(recording + dir));
    for (const auto& r : set.emg) out.push_back({r.stamp_ns, band, r.emg});
  }
  return out;
}

// "name count" lines (cyclone_intruder's intruder.txt).
std::map<std::string, long> ReadCounts(const std::string& path) {
  std::map<std::string, long> counts;
  std::ifstream in(path);
  std::string name;
  long value = 0;
  while (in >> name >> value) counts[name] = value;
  return counts;
}

struct WireRun {
  std::unique_ptr<PipelineRun> run;
  int replay = -1, monitor = -1;
  std::vector<std::string> unclean;  // processes that did not exit 0
  std::string capture_error;         // why nothing was captured ("" = captured)
  CaptureStats capture;
  std::size_t emg_patterns = 0, emg_found = 0, emg_occurrences = 0;
  std::map<std::string, long> intruder;
  int intruder_exit = -1;
  std::size_t monitor_injected = 0;  // commands with the intruder's damping the monitor took
  std::size_t monitor_commands = 0;
};

WireRun RunOnce(const std::string& name, const std::string& secure_dir) {
  WireRun w;
  PipelineOptions options;
  options.participant_profile = "tonus_participant_udp_localhost";  // Cyclone speaks UDP
  options.secure_dir = secure_dir;
  w.run = std::make_unique<PipelineRun>(name, options);
  PipelineRun& run = *w.run;

  EmgWirePattern pattern(RecordingEmg(options.recording));
  w.emg_patterns = pattern.samples();
  std::unique_ptr<LoopbackCapture> capture;
  try {
    capture = std::make_unique<LoopbackCapture>(
        RtpsFirstPort(run.domain()), RtpsLastPort(run.domain()),
        [&pattern](const uint8_t* p, std::size_t n) { pattern.Scan(p, n); });
  } catch (const CaptureUnavailable& e) {
    w.capture_error = e.what();
  }
  launch::ChildProcess intruder({std::string(TONUS_SOURCE_DIR_BUILD_TESTS) + "/cyclone_intruder",
                                 std::to_string(run.domain()), run.dir(), "600"},
                                run.dir() + "/intruder.log");
  // Its endpoints exist before the replay starts: it has the whole run to get something.
  const bool started = launch::WaitUntil(
      [&] { return std::ifstream(run.dir() + "/intruder_started").good() || !intruder.Running(); },
      std::chrono::seconds(30));
  if (!started || !intruder.Running()) {
    ADD_FAILURE() << "cyclone_intruder did not start:\n" << intruder.Log();
    return w;
  }
  // Its EMG and IMU readers join once the replay sends (cyclone_intruder.c says why): the first
  // posture at the monitor shows the replay's writers matched the services' readers.
  run.StartReplay();
  launch::WaitUntil(
      [&] {
        std::ifstream csv(run.MonitorCsv("posture"));  // being written: count lines only
        std::string header, row;
        return (std::getline(csv, header) && std::getline(csv, row)) ||
               !run.ReplayProcess()->Running();
      },
      std::chrono::seconds(120));
  std::ofstream(run.dir() + "/intruder_go") << "1\n";
  w.replay = run.WaitReplay();
  w.monitor = run.StopSubscribers();
  w.intruder_exit = intruder.Stop(std::chrono::seconds(10));
  w.intruder = ReadCounts(run.dir() + "/intruder.txt");
  if (capture) {
    w.capture = capture->Stop();
    w.emg_found = pattern.distinct_found();
    w.emg_occurrences = pattern.occurrences();
  }
  w.unclean = run.Finish();
  const core::CsvTable a = core::ReadCsv(run.MonitorCsv("admittance"));
  const std::size_t dd = a.Require("ddxx");
  w.monitor_commands = a.rows.size();
  for (const auto& row : a.rows) w.monitor_injected += row[dd] == kIntruderDamping;
  return w;
}

std::string Describe(const WireRun& w) {
  std::ostringstream o;
  o << "captured " << w.capture.datagrams << " datagrams (" << w.capture.bytes << " bytes, "
    << w.capture.kernel_drops << " dropped by the kernel, " << w.capture.other
    << " other packets); EMG samples found on the wire: " << w.emg_found << " of " << w.emg_patterns
    << " (" << w.emg_occurrences << " occurrences); intruder:";
  for (const auto& [k, v] : w.intruder) o << ' ' << k << '=' << v;
  o << "; monitor took " << w.monitor_injected << " injected of " << w.monitor_commands
    << " commands";
  return o.str();
}

class SecuredVsPlain : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Cyclone on loopback with unicast peers, as under ctest (CMakeLists.txt), also by hand.
    const std::string uri =
        std::string("file://") + TONUS_SOURCE_DIR + "/common/dds/cyclone_localhost.xml";
    ::setenv("CYCLONEDDS_URI", uri.c_str(), 0);
    keys_ = launch::MakeTempDir("security_wire_keys");
    const std::string init = std::string(TONUS_SOURCE_DIR) +
                             "/deploy/security/tonus-security init " + keys_ +
                             " --days 2 >/dev/null";
    if (std::system(init.c_str()) != 0) {
      setup_error_ = "failed: " + init;
      return;
    }
    plain_ = new WireRun(RunOnce("wire_plain", ""));
    secured_ = new WireRun(RunOnce("wire_secured", keys_));
    std::fprintf(stderr, "plain:   %s\nsecured: %s\n", Describe(*plain_).c_str(),
                 Describe(*secured_).c_str());
  }
  static void TearDownTestSuite() {
    delete plain_;
    delete secured_;
    plain_ = secured_ = nullptr;
    if (!::testing::UnitTest::GetInstance()->failed_test_count()) launch::RemoveTree(keys_);
  }
  void SetUp() override {
    ASSERT_TRUE(setup_error_.empty()) << setup_error_;
    ASSERT_TRUE(plain_ && secured_);
    for (const WireRun* w : {plain_, secured_}) {
      ASSERT_EQ(w->replay, 0) << w->run->Logs();
      ASSERT_EQ(w->monitor, 0) << w->run->Logs();
      ASSERT_TRUE(w->unclean.empty()) << ::testing::PrintToString(w->unclean) << w->run->Logs();
    }
  }
  static std::string keys_, setup_error_;
  static WireRun *plain_, *secured_;
};
std::string SecuredVsPlain::keys_, SecuredVsPlain::setup_error_;
WireRun* SecuredVsPlain::plain_ = nullptr;
WireRun* SecuredVsPlain::secured_ = nullptr;

// Encryption: the EMG samples' bytes cross lo in clear without security and never with it.
TEST_F(SecuredVsPlain, EmgBytesAreOnTheWireOnlyWithoutSecurity) {
  if (!plain_->capture_error.empty()) GTEST_SKIP() << plain_->capture_error;
  RecordProperty("plain", Describe(*plain_));
  RecordProperty("secured", Describe(*secured_));
  for (const WireRun* w : {plain_, secured_})  // the capture saw the run's traffic
    EXPECT_GT(w->capture.datagrams, 1000u) << Describe(*w);
  // Every EMG sample went out unicast to at least the coactivation service: with a handful of
  // kernel drops at most, nearly all of them must be found in clear.
  EXPECT_GE(plain_->emg_found, plain_->emg_patterns * 9 / 10) << Describe(*plain_);
  EXPECT_EQ(secured_->emg_found, 0u) << Describe(*secured_);
  EXPECT_EQ(secured_->emg_occurrences, 0u);
  // A secured run carries at least as much (encrypted submessages are larger): had the capture
  // lost the secured run's traffic, finding nothing would prove nothing.
  EXPECT_GE(secured_->capture.bytes, plain_->capture.bytes / 2) << Describe(*secured_);
}

// The cross-vendor intruder: plain, it reads every stream and the monitor takes its commands;
// secured, it reads nothing and its command writer never matches a reader.
TEST_F(SecuredVsPlain, CycloneIntruderWithoutCredentialsGetsNothingThrough) {
  RecordProperty("plain", Describe(*plain_));
  RecordProperty("secured", Describe(*secured_));
  for (const WireRun* w : {plain_, secured_}) {
    EXPECT_EQ(w->intruder_exit, 0) << w->run->Logs();
    ASSERT_EQ(w->intruder.count("max_command_readers"), 1u) << "no intruder.txt";
    EXPECT_GT(w->intruder.at("written"), 100) << "the intruder wrote commands all along";
    EXPECT_EQ(w->intruder.at("sensor_readers"), 1) << "its EMG and IMU readers were created";
  }
  for (const char* topic :
       {"emg", "imu", "posture", "coactivation", "stiffness", "impedance", "admittance"}) {
    EXPECT_GT(plain_->intruder.at(topic), 0) << topic << " (plain): " << Describe(*plain_);
    EXPECT_EQ(secured_->intruder.at(topic), 0) << topic << " (secured): " << Describe(*secured_);
  }
  EXPECT_GE(plain_->intruder.at("max_command_readers"), 1) << "the monitor's command reader";
  EXPECT_GT(plain_->monitor_injected, 0u) << Describe(*plain_);
  EXPECT_EQ(secured_->intruder.at("max_command_readers"), 0) << Describe(*secured_);
  EXPECT_EQ(secured_->monitor_injected, 0u) << Describe(*secured_);
  EXPECT_GT(secured_->monitor_commands, 0u) << "the secured monitor took the retuner's commands";
}

// Rows of a monitor CSV without its arrival column, sorted: the same multiset of samples.
std::vector<std::vector<double>> Samples(const std::string& path) {
  const core::CsvTable t = core::ReadCsv(path);
  const std::size_t arrival = t.Require("arrival_ns");
  std::vector<std::vector<double>> rows;
  for (auto row : t.rows) {
    row.erase(row.begin() + static_cast<std::ptrdiff_t>(arrival));
    rows.push_back(std::move(row));
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

// Security changes nothing the pipeline computes: every estimate of the secured run equals the
// plain run's, stamps and values (the monitor writes %.17g: bit for bit). Admittance commands
// are left out: the retuner publishes on its own clock, so which impedance each command used
// depends on scheduling (pipeline_test checks them against their bounds).
TEST_F(SecuredVsPlain, SecuredEstimatesEqualPlainValueForValue) {
  for (const char* topic : {"posture", "coactivation", "stiffness", "impedance"}) {
    const auto plain = Samples(plain_->run->MonitorCsv(topic));
    const auto secured = Samples(secured_->run->MonitorCsv(topic));
    ASSERT_GT(plain.size(), 1000u) << topic;
    ASSERT_EQ(secured.size(), plain.size()) << topic;
    for (std::size_t i = 0; i < plain.size(); ++i)
      ASSERT_EQ(secured[i], plain[i]) << topic << " sample " << i << " (sorted by stamp)";
    RecordProperty(std::string(topic) + "_compared", static_cast<int>(plain.size()));
  }
}

}  // namespace
}  // namespace tonus::testing
