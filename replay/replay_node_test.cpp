// Unit tests of the replay and record nodes over InMemoryTransport (no real DDS): what the
// recording loader produces against an independent parse of the CSV text, the replay plan
// (window, loops, stamp and seq shifts) against brute-force counts, corrupt rows, bag round trips
// and the record node's bag.

#include "replay/replay_node.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <map>
#include <random>
#include <set>

#include "dds/in_memory_transport.hpp"
#include "replay/bag_io.hpp"
#include "replay/record_node.hpp"
#include "replay/recording_source.hpp"
#include "replay/test_support.hpp"

namespace tonus::replay {
namespace {

using testing::CsvRows;
using testing::ExpectedFromCsv;
using testing::FindFile;
using testing::SequenceDiff;
using testing::TempDir;

MyoSources SourcesOf(const std::string& dir) {
  MyoSources s;
  s.upper_dir = dir + "/upper_arm";
  s.forearm_dir = dir + "/forearm";
  s.robot_csv = dir + "/robot_state.csv";
  return s;
}

template <class Msg>
std::vector<Msg> StreamMessages(const Recording& rec, const std::string& topic) {
  std::vector<Msg> out;
  for (const Entry& e : rec.entries())
    if (rec.streams[e.stream].topic == topic) out.push_back(rec.MessageOf<Msg>(e));
  return out;
}

// Subscribers of the three sensor topics on an in-memory transport, big enough queues.
struct SensorSink {
  explicit SensorSink(dds::Transport& t) {
    dds::EndpointOptions o;
    o.queue_capacity = 100000;
    emg = t.CreateSubscriber<msg::EmgSample>(o);
    imu = t.CreateSubscriber<msg::ImuSample>(o);
    robot = t.CreateSubscriber<msg::RobotState>(o);
  }
  void Drain() {
    emg->Drain([&](const msg::EmgSample& m) { emg_got.push_back(m); });
    imu->Drain([&](const msg::ImuSample& m) { imu_got.push_back(m); });
    robot->Drain([&](const msg::RobotState& m) { robot_got.push_back(m); });
  }
  std::unique_ptr<dds::Subscriber<msg::EmgSample>> emg;
  std::unique_ptr<dds::Subscriber<msg::ImuSample>> imu;
  std::unique_ptr<dds::Subscriber<msg::RobotState>> robot;
  std::vector<msg::EmgSample> emg_got;
  std::vector<msg::ImuSample> imu_got;
  std::vector<msg::RobotState> robot_got;
};

class ReplayTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("unit");
    testing::SynthesizeSmall(*dir_ / "session", 7);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Session() { return *dir_ / "session"; }
  static TempDir* dir_;
};
TempDir* ReplayTest::dir_ = nullptr;

TEST_F(ReplayTest, CsvLoaderMatchesIndependentParse) {
  const Recording rec = LoadMyoRecording(SourcesOf(Session()));
  const auto want = ExpectedFromCsv(Session());
  ASSERT_EQ(rec.streams.size(), 3u);
  EXPECT_TRUE(rec.report.issues.empty()) << rec.report.Summary();
  // 3.5 s session: 701 EMG rows and 176 IMU rows per armband, 701 robot rows.
  EXPECT_EQ(want.emg.size(), 2u * 701u);
  EXPECT_EQ(want.imu.size(), 2u * 176u);
  EXPECT_EQ(want.robot.size(), 701u);
  EXPECT_EQ(SequenceDiff(StreamMessages<msg::EmgSample>(rec, msg::kTopicEmg), want.emg, 0), "");
  EXPECT_EQ(SequenceDiff(StreamMessages<msg::ImuSample>(rec, msg::kTopicImu), want.imu, 1e-12), "");
  EXPECT_EQ(
      SequenceDiff(StreamMessages<msg::RobotState>(rec, msg::kTopicRobotState), want.robot, 1e-15),
      "");
  for (std::size_t i = 1; i < rec.entries().size(); ++i)
    ASSERT_LE(rec.entries()[i - 1].stamp_ns, rec.entries()[i].stamp_ns) << i;
  EXPECT_EQ(rec.entries().size(), want.emg.size() + want.imu.size() + want.robot.size());
}

TEST_F(ReplayTest, MissingSetThrowsNamingTheDirectory) {
  MyoSources s = SourcesOf(Session());
  s.upper_dir = *dir_ / "does-not-exist";
  try {
    LoadMyoRecording(s);
    FAIL() << "no exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("does-not-exist"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadMyoRecording(MyoSources{}), std::invalid_argument);
}

TEST_F(ReplayTest, PlanWindowCountsMatchBruteForce) {
  const Recording rec = LoadMyoRecording(SourcesOf(Session()));
  const int64_t first = rec.first_stamp_ns();
  for (const auto& [start, end] : std::vector<std::pair<double, double>>{
           {0.0, -1.0}, {0.5, 1.5}, {1.234, 2.0}, {3.0, -1.0}, {0.0, 0.01}, {10.0, 11.0}}) {
    ReplayConfig c;
    c.start_s = start;
    c.end_s = end;
    const ReplayPlan plan(rec, c);
    std::size_t want = 0;
    std::map<uint32_t, std::size_t> per_stream;
    for (const Entry& e : rec.entries()) {
      const double t = static_cast<double>(e.stamp_ns - first) * 1e-9;
      if (t >= start - 1e-12 && (end < 0 || t < end - 1e-12)) {
        ++want;
        ++per_stream[e.stream];
      }
    }
    EXPECT_EQ(plan.size(), want) << start << " " << end;
    for (uint32_t s = 0; s < rec.streams.size(); ++s)
      EXPECT_EQ(plan.InWindow(s), per_stream[s]) << start << " " << end << " stream " << s;
    if (end >= 0) {
      EXPECT_EQ(plan.period_ns(), static_cast<int64_t>(std::llround((end - start) * 1e9)));
    } else if (want > 0) {
      // Open end: last stamp - window start + the EMG period of one armband (5 ms at 200 Hz).
      EXPECT_EQ(plan.period_ns(), rec.last_stamp_ns() - plan.window_start_ns() + 5'000'000);
    }
  }
}

TEST_F(ReplayTest, InvalidConfigNamesTheField) {
  const Recording rec = LoadMyoRecording(SourcesOf(Session()));
  ReplayConfig c;
  c.speed = -2;
  std::string why;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("speed = -2"), std::string::npos) << why;
  EXPECT_THROW(ReplayPlan(rec, c), std::invalid_argument);
  c = ReplayConfig{};
  c.start_s = 2;
  c.end_s = 1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("end_s = 1"), std::string::npos) << why;
  c = ReplayConfig{};
  c.loops = -1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("loops"), std::string::npos) << why;
}

TEST_F(ReplayTest, NodePublishesEverySampleInStampOrder) {
  const Recording rec = LoadMyoRecording(SourcesOf(Session()));
  dds::InMemoryTransport t;
  SensorSink sink(t);
  ReplayConfig c;
  c.max_speed = true;
  ReplayNode node(c, rec, t, {});
  std::size_t n = 0;
  while (std::size_t k = node.PublishPending(500)) {
    n += k;
    sink.Drain();
  }
  const auto want = ExpectedFromCsv(Session());
  EXPECT_EQ(n, rec.entries().size());
  EXPECT_EQ(SequenceDiff(sink.emg_got, want.emg, 0), "");
  EXPECT_EQ(SequenceDiff(sink.imu_got, want.imu, 1e-12), "");
  EXPECT_EQ(SequenceDiff(sink.robot_got, want.robot, 1e-15), "");
  const ReplaySummary s = node.summary();
  ASSERT_EQ(s.topics.size(), 3u);
  EXPECT_EQ(s.topics[0].sent, want.emg.size());
  EXPECT_EQ(s.topics[1].sent, want.imu.size());
  EXPECT_EQ(s.topics[2].sent, want.robot.size());
  EXPECT_EQ(s.topics[0].profile, dds::kProfileSensorEmg);  // live profile without --lossless
  const YAML::Node y = YAML::Load(SummaryToYaml(s));
  EXPECT_EQ(y["topics"][msg::kTopicEmg]["sent"].as<std::size_t>(), want.emg.size());
  EXPECT_EQ(y["topics"][msg::kTopicRobotState]["skipped"].as<std::size_t>(), 0u);
  EXPECT_EQ(y["sent_total"].as<std::size_t>(), rec.entries().size());
  EXPECT_EQ(y["sent"][std::string(msg::kTopicEmg) + "/upper_arm"].as<std::size_t>(), 701u);
  EXPECT_EQ(y["sent"][std::string(msg::kTopicImu) + "/forearm"].as<std::size_t>(), 176u);
  EXPECT_EQ(y["sent"][msg::kTopicRobotState].as<std::size_t>(), 701u);
  EXPECT_DOUBLE_EQ(y["recording_duration_s"].as<double>(), 3.5);
}

TEST_F(ReplayTest, LoopsShiftStampsAndContinueSeq) {
  const Recording rec = LoadMyoRecording(SourcesOf(Session()));
  dds::InMemoryTransport t;
  SensorSink sink(t);
  ReplayConfig c;
  c.max_speed = true;
  c.start_s = 1.0;
  c.end_s = 2.0;
  c.loops = 3;
  ReplayNode node(c, rec, t, {});
  while (node.PublishPending(300) > 0) sink.Drain();
  const ReplayPlan& plan = node.plan();
  EXPECT_EQ(plan.period_ns(), 1'000'000'000);
  // Per loop: samples with 1 s <= t < 2 s: 200 EMG + 50 IMU per armband, 200 robot.
  ASSERT_EQ(sink.emg_got.size(), 3u * 400u);
  ASSERT_EQ(sink.imu_got.size(), 3u * 100u);
  ASSERT_EQ(sink.robot_got.size(), 3u * 200u);
  const auto want = ExpectedFromCsv(Session());
  const int64_t first = rec.first_stamp_ns();
  std::vector<msg::EmgSample> window;
  for (const auto& m : want.emg)
    if (m.stamp_ns >= first + 1'000'000'000 && m.stamp_ns < first + 2'000'000'000)
      window.push_back(m);
  ASSERT_EQ(window.size(), 400u);
  for (std::size_t k = 0; k < 3; ++k)
    for (std::size_t i = 0; i < window.size(); ++i) {
      msg::EmgSample w = window[i];
      w.stamp_ns += static_cast<int64_t>(k) * 1'000'000'000;
      w.source_stamp_ns = w.stamp_ns;
      w.seq += static_cast<uint32_t>(k * 200);  // 200 samples per armband per loop
      ASSERT_EQ(testing::Diff(sink.emg_got[k * 400 + i], w), "") << k << " " << i;
    }
  // Stamps strictly increasing per armband across loops; seq contiguous.
  for (uint8_t b = 0; b < 2; ++b) {
    int64_t last = std::numeric_limits<int64_t>::min();
    uint32_t seq = 0;
    bool first_seen = false;
    for (const auto& m : sink.imu_got) {
      if (m.armband != b) continue;
      EXPECT_GT(m.stamp_ns, last);
      if (first_seen) {
        EXPECT_EQ(m.seq, seq + 1);
      }
      first_seen = true;
      last = m.stamp_ns;
      seq = m.seq;
    }
  }
  EXPECT_EQ(node.summary().loops_started, 3);
}

TEST_F(ReplayTest, CorruptRowsAreReportedWithFileAndLineAndTheRestReplayed) {
  TempDir d("corrupt_unit");
  const std::string s = d / "session";
  std::filesystem::copy(Session(), s, std::filesystem::copy_options::recursive);
  const std::string emg = FindFile(s + "/upper_arm", "emg");
  const std::string orientation = FindFile(s + "/forearm", "orientation");
  const std::string robot = s + "/robot_state.csv";
  testing::ReplaceLine(emg, 10, "not,a,row,of,numbers,at,all,x,y");          // field 'timestamp'
  testing::ReplaceLine(emg, 20, "1700000000100000,1,2,3,4,5,6,7,300");       // emg8 out of int8
  testing::ReplaceLine(orientation, 5, "1700000000060000,0.5,0.5,0.5,0.1");  // |q| != 1
  testing::ReplaceLine(robot, 7, "1,2,3");                                   // wrong field count
  const Recording rec = LoadMyoRecording(SourcesOf(s));
  const std::string report = rec.report.Summary();
  EXPECT_NE(report.find(emg + ":10:"), std::string::npos) << report;
  EXPECT_NE(report.find(emg + ":20:"), std::string::npos) << report;
  EXPECT_NE(report.find(orientation + ":5:"), std::string::npos) << report;
  EXPECT_NE(report.find(robot + ":7:"), std::string::npos) << report;
  dds::InMemoryTransport t;
  SensorSink sink(t);
  ReplayConfig c;
  c.max_speed = true;
  ReplayNode node(c, rec, t, {});
  while (node.PublishPending() > 0) sink.Drain();
  EXPECT_EQ(sink.emg_got.size(), 2u * 701u - 2u);
  EXPECT_EQ(sink.imu_got.size(), 2u * 176u - 1u);
  EXPECT_EQ(sink.robot_got.size(), 701u - 1u);
  const ReplaySummary sum = node.summary();
  EXPECT_EQ(sum.topics[0].skipped, 2u);
  EXPECT_EQ(sum.topics[1].skipped, 1u);
  EXPECT_EQ(sum.topics[2].skipped, 1u);
  EXPECT_EQ(sum.skipped, 4u);
  EXPECT_EQ(sum.issue_count, 4u);
}

TEST_F(ReplayTest, BagRoundTripGivesIdenticalMessages) {
  TempDir d("bag_unit");
  const Recording rec = LoadMyoRecording(SourcesOf(Session()));
  {
    recording::BagWriter w(d / "bag");
    const auto counts = WriteRecordingToBag(rec, &w);
    w.Close();
    EXPECT_EQ(counts[0], 2u * 701u);
  }
  const Recording back = LoadBagRecording(d / "bag");
  ASSERT_EQ(back.streams.size(), 3u);
  EXPECT_EQ(back.entries().size(), rec.entries().size());
  // Exact equality (the CDR round trip is lossless), per topic in stamp order.
  EXPECT_EQ(SequenceDiff(StreamMessages<msg::EmgSample>(back, msg::kTopicEmg),
                         StreamMessages<msg::EmgSample>(rec, msg::kTopicEmg), 0),
            "");
  EXPECT_EQ(SequenceDiff(StreamMessages<msg::ImuSample>(back, msg::kTopicImu),
                         StreamMessages<msg::ImuSample>(rec, msg::kTopicImu), 0),
            "");
  EXPECT_EQ(SequenceDiff(StreamMessages<msg::RobotState>(back, msg::kTopicRobotState),
                         StreamMessages<msg::RobotState>(rec, msg::kTopicRobotState), 0),
            "");
  EXPECT_TRUE(StreamMessages<msg::ImuSample>(back, msg::kTopicImu) ==
              StreamMessages<msg::ImuSample>(rec, msg::kTopicImu));
  // Topic metadata: ROS names and types, live QoS.
  recording::BagReader r(d / "bag");
  std::set<std::string> names;
  for (const auto& t : r.topics()) {
    names.insert(t.topic.name + " " + t.topic.type);
    if (t.topic.name == "/tonus/myo/emg") {
      const auto q = recording::ParseOfferedQos(t.topic.offered_qos_profiles);
      ASSERT_EQ(q.size(), 1u);
      EXPECT_EQ(q[0], recording::QosProfile::Sensor(32, 50'000'000));
    }
  }
  EXPECT_EQ(names, (std::set<std::string>{"/tonus/myo/emg tonus/msg/EmgSample",
                                          "/tonus/myo/imu tonus/msg/ImuSample",
                                          "/tonus/robot/state tonus/msg/RobotState"}));
  // Topic filter (short name).
  const Recording only = LoadBagRecording(d / "bag", {"myo/imu"});
  ASSERT_EQ(only.streams.size(), 1u);
  EXPECT_EQ(only.entries().size(), 2u * 176u);
}

TEST_F(ReplayTest, UndecodableBagMessagesAreReportedAndSkipped) {
  TempDir d("badbag_unit");
  {
    recording::BagWriter w(d / "bag");
    recording::BagTopic topic{"/tonus/arm/stiffness", "tonus/msg/ArmStiffness", "cdr", ""};
    const int64_t id = w.AddTopic(topic);
    recording::BagTopic foreign{"/chatter", "std_msgs/msg/String", "cdr", ""};
    const int64_t fid = w.AddTopic(foreign);
    for (int i = 0; i < 5; ++i) {
      msg::ArmStiffness m;
      m.stamp_ns = 1000 + i;
      m.source_stamp_ns = 900 + i;
      m.k[4] = 100.0 * i;
      auto bytes = dds::Serialize(m);
      if (i == 2) bytes.resize(10);  // truncated payload
      w.Write(id, m.stamp_ns, bytes.data(), bytes.size());
    }
    const uint8_t junk[8] = {0, 1, 0, 0, 1, 0, 0, 0};
    w.Write(fid, 1001, junk, sizeof(junk));
    w.Close();
  }
  const Recording rec = LoadBagRecording(d / "bag");
  ASSERT_EQ(rec.streams.size(), 1u);
  EXPECT_EQ(rec.streams[0].topic, msg::kTopicStiffness);
  EXPECT_EQ(rec.entries().size(), 4u);
  EXPECT_EQ(rec.streams[0].skipped, 1u);
  ASSERT_EQ(rec.report.issues.size(), 1u);
  // Message order: 1000, 1001 (stiffness), 1001 (chatter), 1002 (truncated) -> 4th message.
  EXPECT_EQ(rec.report.issues[0].line, 4u) << rec.report.issues[0].ToString();
  EXPECT_EQ(rec.report.notes.size(), 1u);  // the non-Tonus topic
  EXPECT_EQ(rec.Storage<msg::ArmStiffness>()[2].k[4], 300.0);
}

TEST(ReplayRecordNode, WritesEveryTakenSampleWithTopicMetadata) {
  TempDir d("record_unit");
  dds::InMemoryTransport t;
  RecordConfig c;
  c.output = d / "bag";
  auto node = std::make_unique<RecordNode>(c, t, dds::EndpointOptions{});
  auto emg = t.CreatePublisher<msg::EmgSample>();
  auto stiff = t.CreatePublisher<msg::ArmStiffness>();
  auto cal = t.CreatePublisher<msg::Calibration>();
  std::mt19937_64 rng(12345);
  std::uniform_int_distribution<int> adc(-128, 127);
  std::normal_distribution<double> k(500.0, 50.0);
  std::vector<msg::EmgSample> emg_sent;
  std::vector<msg::ArmStiffness> stiff_sent;
  for (int i = 0; i < 300; ++i) {
    msg::EmgSample m;
    m.stamp_ns = 1'700'000'000'000'000'000 + i * 5'000'000;
    m.source_stamp_ns = m.stamp_ns;
    m.armband = static_cast<uint8_t>(i % 2);
    m.seq = static_cast<uint32_t>(i / 2);
    for (auto& v : m.emg) v = static_cast<int8_t>(adc(rng));
    ASSERT_TRUE(emg->Publish(m));
    emg_sent.push_back(m);
    if (i % 3 == 0) {
      msg::ArmStiffness s;
      s.stamp_ns = m.stamp_ns + 1;
      s.source_stamp_ns = m.stamp_ns;
      for (auto& v : s.k) v = k(rng);
      s.valid = true;
      ASSERT_TRUE(stiff->Publish(s));
      stiff_sent.push_back(s);
    }
    if (i % 50 == 0) node->ProcessPending();
  }
  msg::Calibration calibration;
  calibration.stamp_ns = 42;
  calibration.label.Set("unit test");
  ASSERT_TRUE(cal->Publish(calibration));
  node->Close();
  const RecordSummary sum = node->summary();
  EXPECT_EQ(sum.recorded, 300u + 100u + 1u);
  EXPECT_EQ(sum.topics.size(), std::size(msg::kAllTopics));
  node.reset();

  const Recording rec = LoadBagRecording(d / "bag");
  EXPECT_TRUE(rec.Storage<msg::EmgSample>() == emg_sent);
  EXPECT_EQ(SequenceDiff(rec.Storage<msg::EmgSample>(), emg_sent, 0), "");
  EXPECT_TRUE(rec.Storage<msg::ArmStiffness>() == stiff_sent);
  ASSERT_EQ(rec.Storage<msg::Calibration>().size(), 1u);
  EXPECT_EQ(rec.Storage<msg::Calibration>()[0].label.Str(), "unit test");
  recording::BagReader r(d / "bag");
  EXPECT_TRUE(r.metadata_from_yaml());  // Close() wrote metadata.yaml
  for (const auto& info : r.topics()) {
    const auto q = recording::ParseOfferedQos(info.topic.offered_qos_profiles);
    ASSERT_EQ(q.size(), 1u) << info.topic.name;
    if (info.topic.name == "/tonus/calibration") {
      EXPECT_EQ(q[0], recording::QosProfile::Latched());
      EXPECT_EQ(info.topic.type, "tonus/msg/Calibration");
    }
    if (info.topic.name == "/tonus/arm/stiffness") {
      EXPECT_EQ(q[0].reliability, recording::QosReliability::kReliable);
      EXPECT_EQ(q[0].deadline_ns, 200'000'000);
      EXPECT_EQ(info.message_count, 100u);
    }
  }
}

TEST(ReplayRecordNode, TopicFilterAndBadNames) {
  TempDir d("record_filter_unit");
  dds::InMemoryTransport t;
  RecordConfig c;
  c.output = d / "bag";
  c.topics = {"myo/emg", "/tonus/robot/state"};
  RecordNode node(c, t, {});
  auto emg = t.CreatePublisher<msg::EmgSample>();
  auto imu = t.CreatePublisher<msg::ImuSample>();
  EXPECT_TRUE(emg->Publish(msg::EmgSample{}));
  EXPECT_TRUE(imu->Publish(msg::ImuSample{}));
  node.ProcessPending();
  const RecordSummary s = node.summary();
  ASSERT_EQ(s.topics.size(), 2u);
  EXPECT_EQ(s.recorded, 1u);
  RecordConfig bad;
  bad.output = d / "bag2";
  bad.topics = {"myo/emgg"};
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("'myo/emgg' is not a Tonus topic"), std::string::npos) << why;
  EXPECT_THROW(RecordNode(bad, t, {}), std::invalid_argument);
  RecordConfig taken;
  taken.output = d / "bag";  // exists and is not empty
  EXPECT_THROW(RecordNode(taken, t, {}), std::runtime_error);
}

TEST(ReplayRecordNode, OfferedQosFollowsTheProfiles) {
  EXPECT_EQ(OfferedQosOf(dds::kProfileSensorEmg), recording::QosProfile::Sensor(32, 50'000'000));
  EXPECT_EQ(OfferedQosOf(dds::kProfileSensorImu), recording::QosProfile::Sensor(8, 100'000'000));
  EXPECT_EQ(OfferedQosOf(dds::kProfileCalibration), recording::QosProfile::Latched());
  EXPECT_EQ(OfferedQosOf(dds::kProfileReplayLossless).history, recording::QosHistory::kKeepAll);
  EXPECT_EQ(OfferedQosOf(dds::kProfileCommand).liveliness_lease_duration_ns, 500'000'000);
}

TEST(ReplayRecordNode, LosslessKeepsTheCalibrationTransientLocal) {
  TempDir d("record_lossless_unit");
  dds::InMemoryTransport t;
  RecordConfig c;
  c.output = d / "bag";
  dds::EndpointOptions lossless;
  lossless.profile = dds::kProfileReplayLossless;
  lossless.overflow = dds::Overflow::kBackpressure;
  RecordNode node(c, t, lossless);
  for (const auto& topic : node.summary().topics)
    EXPECT_EQ(topic.profile, topic.topic == msg::kTopicCalibration ? dds::kProfileCalibration
                                                                   : dds::kProfileReplayLossless)
        << topic.topic;
  // The replay side does the same for a recorded calibration.
  Recording rec;
  const uint32_t s = rec.AddStream(msg::kTopicCalibration, MsgType::kCalibration);
  rec.Add(s, msg::Calibration{});
  rec.Finish();
  ReplayNode replay(ReplayConfig{}, rec, t, lossless);
  EXPECT_EQ(replay.summary().topics.at(0).profile, dds::kProfileCalibration);
}

}  // namespace
}  // namespace tonus::replay
