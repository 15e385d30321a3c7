// Multi-process tests over Fast DDS (shared memory): the real tonus-replay / tonus-record / tonus
// binaries against an in-process subscriber on leased private domains (one per test, so the
// tests may run in parallel). Every check compares with what the CSV text says (independent
// parse, test_support.hpp) or with the loader's messages bit for bit; no timing asserts.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <thread>

#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"
#include "recording/bag.hpp"
#include "replay/recording_source.hpp"
#include "replay/test_support.hpp"

namespace tonus::replay {
namespace {

using namespace std::chrono_literals;
using testing::Child;
using testing::ExpectedFromCsv;
using testing::ExpectedSession;
using testing::FindFile;
using testing::SequenceDiff;
using testing::TempDir;

const std::string kBin = TONUS_BIN_DIR;

// The k-th DDS domain of this test process: leased for it alone (dds/domain_lease.hpp).
int D(int k) { return dds::TestDomain(k); }

dds::DdsConfig TestConfig(int domain) {
  dds::DdsConfig c;
  c.domain_id = domain;
  c.profiles_xml = TONUS_PROFILES_XML;
  c.participant_profile = dds::kParticipantShm;
  c.participant_name = "tonus_replay_test";
  return c;
}

// Lossless subscribers of the three sensor topics with small queues (64 samples), so that the
// replay is paced by backpressure rather than by a big buffer.
class DdsSink {
 public:
  explicit DdsSink(int domain) : transport_(TestConfig(domain)) {
    dds::EndpointOptions o;
    o.profile = dds::kProfileReplayLossless;
    o.overflow = dds::Overflow::kBackpressure;
    o.queue_capacity = 64;
    emg_ = transport_.CreateSubscriber<msg::EmgSample>(o);
    imu_ = transport_.CreateSubscriber<msg::ImuSample>(o);
    robot_ = transport_.CreateSubscriber<msg::RobotState>(o);
  }
  std::size_t total() const { return emg.size() + imu.size() + robot.size(); }
  // Drains until the child exited and `expected` samples arrived (or 3 s after the exit, or the
  // timeout). Returns the child's exit code.
  int Collect(Child* child, std::size_t expected, std::chrono::seconds timeout = 30s) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    std::chrono::steady_clock::time_point exited{};
    while (std::chrono::steady_clock::now() < end) {
      transport_.activity().WaitFor(20ms);
      Drain();
      if (child->Poll()) {
        if (exited == std::chrono::steady_clock::time_point{})
          exited = std::chrono::steady_clock::now();
        if (total() >= expected || std::chrono::steady_clock::now() - exited > 3s) break;
      }
    }
    Drain();
    if (!child->Poll()) return child->Wait(1ms);
    return child->exit_code();
  }
  void Drain() {
    emg_->Drain([&](const msg::EmgSample& m) { emg.push_back(m); });
    imu_->Drain([&](const msg::ImuSample& m) { imu.push_back(m); });
    robot_->Drain([&](const msg::RobotState& m) { robot.push_back(m); });
  }
  uint64_t dropped() const {
    return emg_->status().dropped + imu_->status().dropped + robot_->status().dropped;
  }

  std::vector<msg::EmgSample> emg;
  std::vector<msg::ImuSample> imu;
  std::vector<msg::RobotState> robot;

 private:
  dds::FastDdsTransport transport_;
  std::unique_ptr<dds::Subscriber<msg::EmgSample>> emg_;
  std::unique_ptr<dds::Subscriber<msg::ImuSample>> imu_;
  std::unique_ptr<dds::Subscriber<msg::RobotState>> robot_;
};

std::vector<std::string> ReplayArgs(int domain, const std::string& session) {
  return {kBin + "/tonus-replay",       "--domain",      std::to_string(domain), "--myo-upper",
          session + "/upper_arm",       "--myo-forearm", session + "/forearm",   "--robot",
          session + "/robot_state.csv", "--no-progress", "--log-level",          "warn"};
}

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const std::vector<std::string> kMaxSpeed = {"--max-speed", "--lossless",     "--wait-subscribers",
                                            "1",           "--wait-timeout", "15"};

template <class Msg>
std::vector<Msg> LoaderMessages(const Recording& rec, const std::string& topic) {
  std::vector<Msg> out;
  for (const Entry& e : rec.entries())
    if (rec.streams[e.stream].topic == topic) out.push_back(rec.MessageOf<Msg>(e));
  return out;
}

class ReplayDds : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::make_unique<TempDir>(::testing::UnitTest::GetInstance()->current_test_info()->name());
    session_ = *dir_ / "session";
    testing::SynthesizeSmall(session_, 11);
    want_ = ExpectedFromCsv(session_);
  }
  std::string Path(const std::string& name) const { return *dir_ / name; }
  std::unique_ptr<TempDir> dir_;
  std::string session_;
  ExpectedSession want_;
};

TEST_F(ReplayDds, MaxSpeedLosslessDeliversEverySampleWithItsStamp) {
  DdsSink sink(D(0));
  Child replay(Concat(ReplayArgs(D(0), session_), Concat(kMaxSpeed, {"--summary", Path("s.yaml")})),
               Path("out"), Path("err"));
  ASSERT_TRUE(replay.started());
  const std::size_t expected = want_.emg.size() + want_.imu.size() + want_.robot.size();
  EXPECT_EQ(sink.Collect(&replay, expected), 0) << replay.err();
  EXPECT_EQ(SequenceDiff(sink.emg, want_.emg, 0), "");
  EXPECT_EQ(SequenceDiff(sink.imu, want_.imu, 1e-12), "");
  EXPECT_EQ(SequenceDiff(sink.robot, want_.robot, 1e-15), "");
  EXPECT_EQ(sink.dropped(), 0u);
  const YAML::Node y = YAML::LoadFile(Path("s.yaml"));
  EXPECT_EQ(y["mode"].as<std::string>(), "max_speed");
  EXPECT_EQ(y["topics"][msg::kTopicEmg]["sent"].as<std::size_t>(), want_.emg.size());
  EXPECT_EQ(y["topics"][msg::kTopicImu]["sent"].as<std::size_t>(), want_.imu.size());
  EXPECT_EQ(y["topics"][msg::kTopicRobotState]["sent"].as<std::size_t>(), want_.robot.size());
  EXPECT_EQ(y["topics"][msg::kTopicEmg]["profile"].as<std::string>(), dds::kProfileReplayLossless);
  EXPECT_TRUE(y["all_acknowledged"].as<bool>());
  EXPECT_NE(replay.out().find("replay: rt/tonus/myo/emg"), std::string::npos) << replay.out();
}

TEST_F(ReplayDds, CorruptRowsAreReportedWithFileAndLineAndTheRestReplayed) {
  const std::string emg = FindFile(session_ + "/forearm", "emg");
  const std::string orientation = FindFile(session_ + "/upper_arm", "orientation");
  const std::string robot = session_ + "/robot_state.csv";
  testing::ReplaceLine(emg, 3, "1700000000010000,1,2,3,4,5,6,7");        // 8 fields, not 9
  testing::ReplaceLine(emg, 100, "1700000000495000,1,2,3,abc,5,6,7,8");  // emg4 not a number
  testing::ReplaceLine(orientation, 50, "1700000000980000,nan,0,0,1");   // x not finite
  testing::ReplaceLine(robot, 2, "x,0,0,0,0,0,0,1,0,0,0,0,0,0,0,0,0");   // t_ns not a number
  DdsSink sink(D(1));
  Child replay(Concat(ReplayArgs(D(1), session_), Concat(kMaxSpeed, {"--summary", Path("s.yaml")})),
               Path("out"), Path("err"));
  const std::size_t expected = want_.emg.size() + want_.imu.size() + want_.robot.size() - 4;
  EXPECT_EQ(sink.Collect(&replay, expected), 0) << replay.err();
  const std::string err = replay.err();
  EXPECT_NE(err.find(emg + ":3:"), std::string::npos) << err;
  EXPECT_NE(err.find(emg + ":100: field 'emg4'"), std::string::npos) << err;
  EXPECT_NE(err.find(orientation + ":50: field 'x'"), std::string::npos) << err;
  EXPECT_NE(err.find(robot + ":2: field 't_ns'"), std::string::npos) << err;
  EXPECT_EQ(sink.emg.size(), want_.emg.size() - 2);
  EXPECT_EQ(sink.imu.size(), want_.imu.size() - 1);
  EXPECT_EQ(sink.robot.size(), want_.robot.size() - 1);
  // The good rows arrive unchanged: drop the corrupted ones from the expectation (0-based rows:
  // forearm EMG 1 and 98 = file lines 3 and 100; robot 0 = line 2).
  std::vector<msg::EmgSample> emg_want;
  for (const auto& m : want_.emg)
    if (!(m.armband == 1 && (m.seq == 1 || m.seq == 98))) emg_want.push_back(m);
  // The loader numbers seq over the kept rows: renumber the forearm's.
  uint32_t seq = 0;
  for (auto& m : emg_want)
    if (m.armband == 1) m.seq = seq++;
  EXPECT_EQ(SequenceDiff(sink.emg, emg_want, 0), "");
  std::vector<msg::RobotState> robot_want(want_.robot.begin() + 1, want_.robot.end());
  EXPECT_EQ(SequenceDiff(sink.robot, robot_want, 1e-15), "");
  const YAML::Node y = YAML::LoadFile(Path("s.yaml"));
  EXPECT_EQ(y["topics"][msg::kTopicEmg]["skipped"].as<int>(), 2);
  EXPECT_EQ(y["topics"][msg::kTopicImu]["skipped"].as<int>(), 1);
  EXPECT_EQ(y["topics"][msg::kTopicRobotState]["skipped"].as<int>(), 1);
  EXPECT_EQ(y["skipped_total"].as<int>(), 4);
  EXPECT_EQ(y["sent"][std::string(msg::kTopicEmg) + "/forearm"].as<int>(), 701 - 2);
  EXPECT_EQ(y["issue_count"].as<int>(), 4);
}

TEST_F(ReplayDds, RecordThenReplayFromBagGivesIdenticalMessages) {
  const std::string bag = Path("bag");
  {
    // CSV replay (domain 72) -> tonus-record -> bag.
    Child record({kBin + "/tonus-record", "--domain", std::to_string(D(2)), "--lossless", "--output", bag,
                  "--log-level", "warn"},
                 Path("rec.out"), Path("rec.err"));
    Child replay(Concat(ReplayArgs(D(2), session_), kMaxSpeed), Path("out"), Path("err"));
    EXPECT_EQ(replay.Wait(30s), 0) << replay.err();
    std::this_thread::sleep_for(300ms);  // the recorder's worker drains within 20 ms
    record.Signal(SIGINT);
    EXPECT_EQ(record.Wait(10s), 0) << record.err();
    EXPECT_NE(record.out().find("record: rt/tonus/myo/emg"), std::string::npos) << record.out();
  }
  ASSERT_TRUE(std::filesystem::exists(bag + "/metadata.yaml"));
  recording::BagReader reader(bag);
  EXPECT_TRUE(reader.metadata_from_yaml());
  std::map<std::string, uint64_t> counts;
  for (const auto& t : reader.topics()) counts[t.topic.name] = t.message_count;
  EXPECT_EQ(counts["/tonus/myo/emg"], want_.emg.size());
  EXPECT_EQ(counts["/tonus/myo/imu"], want_.imu.size());
  EXPECT_EQ(counts["/tonus/robot/state"], want_.robot.size());

  // Bag replay (domain 73) -> in-process subscriber: identical to the CSV replay's messages.
  DdsSink sink(D(3));
  Child replay({kBin + "/tonus-replay", "--domain", std::to_string(D(3)), "--bag", bag, "--no-progress",
                "--max-speed", "--lossless", "--wait-subscribers", "1", "--wait-timeout", "15",
                "--summary", Path("s.yaml")},
               Path("out2"), Path("err2"));
  const std::size_t expected = want_.emg.size() + want_.imu.size() + want_.robot.size();
  EXPECT_EQ(sink.Collect(&replay, expected), 0) << replay.err();
  MyoSources sources{session_ + "/upper_arm", session_ + "/forearm", session_ + "/robot_state.csv",
                     "", ""};
  const Recording rec = LoadMyoRecording(sources);
  EXPECT_EQ(SequenceDiff(sink.emg, LoaderMessages<msg::EmgSample>(rec, msg::kTopicEmg), 0), "");
  EXPECT_EQ(SequenceDiff(sink.imu, LoaderMessages<msg::ImuSample>(rec, msg::kTopicImu), 0), "");
  EXPECT_EQ(
      SequenceDiff(sink.robot, LoaderMessages<msg::RobotState>(rec, msg::kTopicRobotState), 0), "");
  EXPECT_EQ(SequenceDiff(sink.imu, want_.imu, 1e-12), "");
}

TEST_F(ReplayDds, StartEndWindowAndLoopCounts) {
  DdsSink sink(D(4));
  Child replay(Concat(ReplayArgs(D(4), session_),
                      Concat(kMaxSpeed, {"--start", "0.5", "--end", "1.5", "--loops", "3",
                                         "--summary", Path("s.yaml")})),
               Path("out"), Path("err"));
  const int64_t first = want_.emg.front().stamp_ns;
  const auto in_window = [&](int64_t stamp) {
    return stamp >= first + 500'000'000 && stamp < first + 1'500'000'000;
  };
  std::size_t n_emg = 0, n_imu = 0, n_robot = 0;
  for (const auto& m : want_.emg) n_emg += in_window(m.stamp_ns);
  for (const auto& m : want_.imu) n_imu += in_window(m.stamp_ns);
  for (const auto& m : want_.robot) n_robot += in_window(m.stamp_ns);
  EXPECT_EQ(n_emg, 400u);  // 1 s x 200 Hz x 2 armbands
  EXPECT_EQ(sink.Collect(&replay, 3 * (n_emg + n_imu + n_robot)), 0) << replay.err();
  EXPECT_EQ(sink.emg.size(), 3 * n_emg);
  EXPECT_EQ(sink.imu.size(), 3 * n_imu);
  EXPECT_EQ(sink.robot.size(), 3 * n_robot);
  // Loop k = the window shifted by k x 1 s; stamps keep increasing.
  std::vector<msg::RobotState> robot_window;
  for (const auto& m : want_.robot)
    if (in_window(m.stamp_ns)) robot_window.push_back(m);
  std::vector<msg::RobotState> robot_want;
  for (int64_t k = 0; k < 3; ++k)
    for (msg::RobotState m : robot_window) {
      m.stamp_ns += k * 1'000'000'000;
      m.source_stamp_ns += k * 1'000'000'000;
      robot_want.push_back(m);
    }
  EXPECT_EQ(SequenceDiff(sink.robot, robot_want, 1e-15), "");
  for (std::size_t i = 1; i < sink.robot.size(); ++i)
    ASSERT_GT(sink.robot[i].stamp_ns, sink.robot[i - 1].stamp_ns) << i;
  const YAML::Node y = YAML::LoadFile(Path("s.yaml"));
  EXPECT_EQ(y["loops_started"].as<int>(), 3);
  EXPECT_DOUBLE_EQ(y["window"]["period_s"].as<double>(), 1.0);
  EXPECT_EQ(y["topics"][msg::kTopicImu]["in_window"].as<std::size_t>(), n_imu);
}

TEST_F(ReplayDds, BagConvertInfoAndReplay) {
  const std::string bag = Path("converted");
  Child convert(
      {kBin + "/tonus", "bag", "convert", "--myo-upper", session_ + "/upper_arm", "--myo-forearm",
       session_ + "/forearm", "--robot", session_ + "/robot_state.csv", "--output", bag},
      Path("conv.out"), Path("conv.err"));
  ASSERT_EQ(convert.Wait(30s), 0) << convert.err();
  Child info({kBin + "/tonus", "bag", "info", bag, "--verify"}, Path("info.out"), Path("info.err"));
  ASSERT_EQ(info.Wait(30s), 0) << info.err();
  const std::string text = info.out();
  EXPECT_NE(text.find("/tonus/myo/emg"), std::string::npos) << text;
  EXPECT_NE(text.find("tonus/msg/ImuSample"), std::string::npos) << text;
  EXPECT_NE(text.find(std::to_string(want_.emg.size())), std::string::npos) << text;
  EXPECT_NE(text.find("duration:   3.500 s"), std::string::npos) << text;
  EXPECT_NE(text.find(std::to_string(want_.emg.size() + want_.imu.size() + want_.robot.size()) +
                      " decoded, 0 undecodable"),
            std::string::npos)
      << text;
  // A second convert into the now non-empty directory is refused, the bag left intact.
  Child again(
      {kBin + "/tonus", "bag", "convert", "--myo-upper", session_ + "/upper_arm", "--output", bag},
      Path("again.out"), Path("again.err"));
  EXPECT_EQ(again.Wait(30s), 1);
  EXPECT_NE(again.err().find("not an empty directory"), std::string::npos) << again.err();

  DdsSink sink(D(5));
  Child replay({kBin + "/tonus-replay", "--domain", std::to_string(D(5)), "--bag", bag, "--no-progress",
                "--max-speed", "--lossless", "--wait-subscribers", "1", "--wait-timeout", "15"},
               Path("out"), Path("err"));
  EXPECT_EQ(sink.Collect(&replay, want_.emg.size() + want_.imu.size() + want_.robot.size()), 0)
      << replay.err();
  EXPECT_EQ(SequenceDiff(sink.emg, want_.emg, 0), "");
  EXPECT_EQ(SequenceDiff(sink.imu, want_.imu, 1e-12), "");
  EXPECT_EQ(SequenceDiff(sink.robot, want_.robot, 1e-15), "");
}

TEST_F(ReplayDds, RealTimeAtASpeedFactorDeliversTheWindow) {
  // Real-time pacing path (x 4) over the lossless profile: counts and values, no timing assert.
  DdsSink sink(D(6));
  Child replay(Concat(ReplayArgs(D(6), session_),
                      {"--speed", "4", "--lossless", "--end", "1", "--wait-subscribers", "1",
                       "--wait-timeout", "15", "--summary", Path("s.yaml")}),
               Path("out"), Path("err"));
  const int64_t first = want_.emg.front().stamp_ns;
  std::vector<msg::EmgSample> emg_want;
  for (const auto& m : want_.emg)
    if (m.stamp_ns < first + 1'000'000'000) emg_want.push_back(m);
  std::size_t n = emg_want.size();
  for (const auto& m : want_.imu) n += m.stamp_ns < first + 1'000'000'000;
  for (const auto& m : want_.robot) n += m.stamp_ns < first + 1'000'000'000;
  EXPECT_EQ(sink.Collect(&replay, n), 0) << replay.err();
  EXPECT_EQ(SequenceDiff(sink.emg, emg_want, 0), "");
  EXPECT_EQ(sink.total(), n);
  const YAML::Node y = YAML::LoadFile(Path("s.yaml"));
  EXPECT_EQ(y["mode"].as<std::string>(), "real_time");
  EXPECT_DOUBLE_EQ(y["speed"].as<double>(), 4.0);
}

TEST_F(ReplayDds, UnopenableRecordingAndMissingSubscribersFail) {
  // A directory without any Myo file: exit 1 naming it (no DDS traffic).
  std::filesystem::create_directories(Path("empty"));
  Child bad({kBin + "/tonus-replay", "--domain", std::to_string(D(7)), "--myo-upper", Path("empty")},
            Path("bad.out"), Path("bad.err"));
  EXPECT_EQ(bad.Wait(20s), 1);
  EXPECT_NE(bad.err().find(Path("empty")), std::string::npos) << bad.err();
  // Nobody subscribes on domain 78: --wait-subscribers gives up after 1 s, exit 1, topics named.
  Child lonely(Concat(ReplayArgs(D(8), session_),
                      {"--max-speed", "--wait-subscribers", "1", "--wait-timeout", "1"}),
               Path("lonely.out"), Path("lonely.err"));
  EXPECT_EQ(lonely.Wait(20s), 1);
  EXPECT_NE(lonely.err().find("rt/tonus/myo/emg 0"), std::string::npos) << lonely.err();
  // Bad flag value: refused at parse time (usage error, exit 2) naming the value and bound.
  Child speed(Concat(ReplayArgs(D(8), session_), {"--speed", "-1"}), Path("speed.out"),
              Path("speed.err"));
  EXPECT_EQ(speed.Wait(20s), 2);
  EXPECT_NE(speed.err().find("-1 must be > 0"), std::string::npos) << speed.err();
}

TEST_F(ReplayDds, RecordStopsOnSigtermAndWritesMetadata) {
  const std::string bag = Path("bag");
  Child record({kBin + "/tonus-record", "--domain", std::to_string(D(9)), "--output", bag, "--topics",
                "myo/emg,arm/stiffness", "--log-level", "warn"},
               Path("rec.out"), Path("rec.err"));
  std::this_thread::sleep_for(500ms);
  record.Signal(SIGTERM);
  EXPECT_EQ(record.Wait(10s), 0) << record.err();
  ASSERT_TRUE(std::filesystem::exists(bag + "/metadata.yaml"));
  const recording::BagMetadata m = recording::ReadBagMetadata(bag + "/metadata.yaml");
  EXPECT_EQ(m.message_count, 0u);
  EXPECT_NE(record.out().find("record: rt/tonus/arm/stiffness"), std::string::npos) << record.out();
  EXPECT_EQ(record.out().find("rt/tonus/myo/imu"), std::string::npos) << record.out();
  // --duration ends it by itself; the existing bag directory is refused (exit 1).
  Child again({kBin + "/tonus-record", "--domain", std::to_string(D(9)), "--output", bag, "--duration", "0.2"},
              Path("again.out"), Path("again.err"));
  EXPECT_EQ(again.Wait(10s), 1);
  Child timed({kBin + "/tonus-record", "--domain", std::to_string(D(9)), "--output", Path("bag2"), "--duration",
               "0.2", "--log-level", "warn"},
              Path("timed.out"), Path("timed.err"));
  EXPECT_EQ(timed.Wait(10s), 0) << timed.err();
  EXPECT_TRUE(std::filesystem::exists(Path("bag2") + "/metadata.yaml"));
}

// The shipped recording (replay/data/session-p5p7) is what the command in replay/data/README.md
// gives, byte for byte, and it loads without a problem.
TEST(ReplayBundledData, IsWhatTheDocumentedCommandGives) {
  TempDir dir("bundled");
  const std::string shipped = std::string(TONUS_SOURCE_DIR) + "/replay/data/session-p5p7";
  Child synth(
      {kBin + "/tonus", "synthesize", "--output", dir / "s", "--seed", "12345", "--robot-rate",
       "100", "--p5", "-0.2", "0.3", "--p7", "-0.4", "0.3", "--myo-readings",
       std::string(TONUS_DATA_DIR) + "/myo-readings"},
      dir / "out", dir / "err");
  ASSERT_EQ(synth.Wait(60s), 0) << synth.err();
  std::size_t files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(shipped)) {
    if (!e.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(e.path(), shipped).string();
    ++files;
    EXPECT_TRUE(testing::ReadText(e.path().string()) == testing::ReadText(dir / ("s/" + rel)))
        << rel << " differs from a fresh `tonus synthesize` (regenerate: replay/data/README.md)";
  }
  EXPECT_EQ(files, 12u);  // 2 x 4 Myo files, robot_state, truth, session.yaml, LICENSE
  const Recording rec = LoadMyoRecording(
      {shipped + "/upper_arm", shipped + "/forearm", shipped + "/robot_state.csv", "", ""});
  EXPECT_TRUE(rec.report.clean()) << rec.report.Summary();
  EXPECT_TRUE(rec.report.notes.empty()) << rec.report.Summary();
  ASSERT_EQ(rec.streams.size(), 3u);
  EXPECT_EQ(rec.CountOf(0), 9402u);
  EXPECT_EQ(rec.CountOf(1), 2352u);
  EXPECT_EQ(rec.CountOf(2), 2351u);
}

TEST(ReplaySynthesizeCli, BadOptionsExitOneNamingTheOption) {
  TempDir dir("synth_cli");
  Child levels({kBin + "/tonus", "synthesize", "--output", dir / "s", "--levels", "rest,max"},
               dir / "out", dir / "err");
  EXPECT_EQ(levels.Wait(30s), 1);
  EXPECT_NE(levels.err().find("'max' is not one of"), std::string::npos) << levels.err();
  Child rate({kBin + "/tonus", "synthesize", "--output", dir / "s", "--robot-rate", "50"},
             dir / "out2", dir / "err2");
  EXPECT_EQ(rate.Wait(30s), 1);
  EXPECT_NE(rate.err().find("robot_rate_hz = 50"), std::string::npos) << rate.err();
  EXPECT_FALSE(std::filesystem::exists(dir / "s"));  // no partial output left behind
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace tonus::replay
