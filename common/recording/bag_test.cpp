#include "recording/bag.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <random>

#include "recording/test_util.hpp"

namespace tonus::recording {
namespace {

using testing::TempDir;

struct Written {
  std::string topic;
  int64_t stamp_ns;
  std::vector<uint8_t> data;
};

// Column names of `table` by an SQL query of the storage itself.
std::vector<std::string> Columns(const std::string& db_path, const std::string& table) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  const std::string sql = "SELECT name FROM pragma_table_info('" + table + "') ORDER BY cid";
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK);
  std::vector<std::string> names;
  while (sqlite3_step(stmt) == SQLITE_ROW)
    names.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)));
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return names;
}

std::vector<Written> WriteRandomBag(const std::string& dir, std::size_t per_topic,
                                    BagWriterOptions options = {}) {
  std::mt19937_64 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int64_t> jitter(0, 999);
  BagWriter writer(dir, options);
  const int64_t emg = writer.AddTopic({RosTopicName("rt/tonus/myo/emg"),
                                       RosTypeName("tonus::msg::dds_::EmgSample_"), "cdr",
                                       SerializeOfferedQos({QosProfile::Sensor(10, 15000000)})});
  const int64_t cal = writer.AddTopic({"/tonus/calibration", "tonus/msg/Calibration", "cdr",
                                       SerializeOfferedQos({QosProfile::Latched()})});
  std::vector<Written> written;
  const int64_t t0 = 1700000000000000000;
  for (std::size_t k = 0; k < per_topic; ++k) {
    for (int topic = 0; topic < 2; ++topic) {
      Written w;
      w.topic = topic == 0 ? "/tonus/myo/emg" : "/tonus/calibration";
      // Stamps out of write order on purpose; ties between topics too.
      w.stamp_ns = t0 + static_cast<int64_t>((k * 7919) % per_topic) * 5000000 +
                   (topic == 0 ? jitter(rng) : 0);
      w.data.resize(static_cast<std::size_t>(byte(rng) % 64));  // includes empty payloads
      for (auto& b : w.data) b = static_cast<uint8_t>(byte(rng));
      writer.Write(topic == 0 ? emg : cal, w.stamp_ns, w.data.data(), w.data.size());
      written.push_back(w);
    }
  }
  writer.Close();
  return written;
}

TEST(Bag, RoundTripBytesStampsOrderAndMetadata) {
  TempDir tmp("bag_roundtrip");
  const std::string dir = tmp / "session_bag";
  BagWriterOptions options;
  options.messages_per_transaction = 37;  // several commits
  const auto written = WriteRandomBag(dir, 500, options);

  // Expected order: by stamp, ties in write order (stable sort of what was written).
  auto expected = written;
  std::stable_sort(expected.begin(), expected.end(),
                   [](const Written& a, const Written& b) { return a.stamp_ns < b.stamp_ns; });
  BagReader reader(dir);
  EXPECT_TRUE(reader.metadata_from_yaml());
  BagMessage m;
  std::size_t i = 0;
  while (reader.Next(&m)) {
    ASSERT_LT(i, expected.size());
    EXPECT_EQ(m.topic, expected[i].topic) << i;
    EXPECT_EQ(m.stamp_ns, expected[i].stamp_ns) << i;
    EXPECT_EQ(m.data, expected[i].data) << i;
    ++i;
  }
  EXPECT_EQ(i, expected.size());

  // metadata.yaml parses with plain yaml-cpp and its counts match.
  const YAML::Node root = YAML::LoadFile(dir + "/metadata.yaml");
  const YAML::Node info = root["rosbag2_bagfile_information"];
  ASSERT_TRUE(info);
  EXPECT_EQ(info["version"].as<int>(), 5);
  EXPECT_EQ(info["storage_identifier"].as<std::string>(), "sqlite3");
  EXPECT_EQ(info["message_count"].as<uint64_t>(), written.size());
  EXPECT_EQ(info["relative_file_paths"][0].as<std::string>(), "session_bag_0.db3");
  EXPECT_EQ(info["compression_format"].as<std::string>(), "");
  EXPECT_EQ(info["compression_mode"].as<std::string>(), "");
  EXPECT_EQ(info["starting_time"]["nanoseconds_since_epoch"].as<int64_t>(),
            expected.front().stamp_ns);
  EXPECT_EQ(info["duration"]["nanoseconds"].as<int64_t>(),
            expected.back().stamp_ns - expected.front().stamp_ns);
  EXPECT_EQ(info["files"][0]["message_count"].as<uint64_t>(), written.size());
  std::map<std::string, uint64_t> counts;
  for (const auto& t : info["topics_with_message_count"])
    counts[t["topic_metadata"]["name"].as<std::string>()] = t["message_count"].as<uint64_t>();
  EXPECT_EQ(counts["/tonus/myo/emg"], 500u);
  EXPECT_EQ(counts["/tonus/calibration"], 500u);
  const YAML::Node emg_meta = info["topics_with_message_count"][0]["topic_metadata"];
  EXPECT_EQ(emg_meta["type"].as<std::string>(), "tonus/msg/EmgSample");
  EXPECT_EQ(emg_meta["serialization_format"].as<std::string>(), "cdr");
  // The QoS is a YAML string inside the YAML, as rosbag2 versions 4..8 store it.
  const auto qos = ParseOfferedQos(emg_meta["offered_qos_profiles"].as<std::string>());
  ASSERT_EQ(qos.size(), 1u);
  EXPECT_EQ(qos[0], QosProfile::Sensor(10, 15000000));
  const YAML::Node qos_yaml = YAML::Load(emg_meta["offered_qos_profiles"].as<std::string>());
  EXPECT_EQ(qos_yaml[0]["reliability"].as<int>(), 2);  // best effort
  EXPECT_EQ(qos_yaml[0]["deadline"]["nsec"].as<int>(), 15000000);

  // The library's own reader of the metadata agrees, and with the storage.
  const BagMetadata meta = reader.metadata();
  EXPECT_EQ(meta.message_count, written.size());
  ASSERT_EQ(reader.topics().size(), 2u);
  EXPECT_EQ(reader.topics()[0].message_count, 500u);
  EXPECT_EQ(reader.topics()[1].topic.offered_qos_profiles,
            SerializeOfferedQos({QosProfile::Latched()}));

  // The SQLite schema, by query: rosbag2's column names in rosbag2's order.
  const std::string db = dir + "/session_bag_0.db3";
  EXPECT_EQ(Columns(db, "topics"),
            (std::vector<std::string>{"id", "name", "type", "serialization_format",
                                      "offered_qos_profiles"}));
  EXPECT_EQ(Columns(db, "messages"),
            (std::vector<std::string>{"id", "topic_id", "timestamp", "data"}));
}

TEST(Bag, TimeWindowAndTopicFilter) {
  TempDir tmp("bag_filter");
  const std::string dir = tmp / "b";
  const auto written = WriteRandomBag(dir, 200);
  const int64_t t0 = 1700000000000000000;
  BagReadFilter filter;
  filter.start_ns = t0 + 50 * 5000000;
  filter.end_ns = t0 + 100 * 5000000;
  filter.topics = {"/tonus/calibration"};
  std::size_t expected = 0;
  for (const auto& w : written)
    expected += w.topic == "/tonus/calibration" && w.stamp_ns >= filter.start_ns &&
                w.stamp_ns < filter.end_ns;
  EXPECT_EQ(expected, 50u);
  BagReader reader(dir);
  reader.Open(filter);
  BagMessage m;
  std::size_t n = 0;
  int64_t last = 0;
  while (reader.Next(&m)) {
    EXPECT_EQ(m.topic, "/tonus/calibration");
    EXPECT_GE(m.stamp_ns, filter.start_ns);
    EXPECT_LT(m.stamp_ns, filter.end_ns);
    EXPECT_GE(m.stamp_ns, last);
    last = m.stamp_ns;
    ++n;
  }
  EXPECT_EQ(n, expected);
  // Open again restarts.
  reader.Open();
  n = 0;
  while (reader.Next(&m)) ++n;
  EXPECT_EQ(n, written.size());
}

TEST(Bag, WithoutMetadataTheStorageIsStillRead) {
  TempDir tmp("bag_nometa");
  const std::string dir = tmp / "b";
  const auto written = WriteRandomBag(dir, 20);
  std::filesystem::remove(dir + "/metadata.yaml");
  BagReader reader(dir);
  EXPECT_FALSE(reader.metadata_from_yaml());
  EXPECT_EQ(reader.metadata().message_count, written.size());
  EXPECT_EQ(reader.topics().size(), 2u);
  BagMessage m;
  std::size_t n = 0;
  while (reader.Next(&m)) ++n;
  EXPECT_EQ(n, written.size());
}

TEST(Bag, WriterRefusesMisuse) {
  TempDir tmp("bag_misuse");
  WriteRandomBag(tmp / "b", 2);
  EXPECT_THROW(BagWriter(tmp / "b"), std::runtime_error);  // not empty
  BagWriter writer(tmp / "c");
  const int64_t id = writer.AddTopic({"/x", "tonus/msg/EmgSample", "cdr", ""});
  EXPECT_EQ(writer.AddTopic({"/x", "tonus/msg/EmgSample", "cdr", ""}), id);
  EXPECT_THROW(writer.AddTopic({"/x", "tonus/msg/ImuSample", "cdr", ""}), std::runtime_error);
  EXPECT_THROW(writer.Write("/y", 0, {}), std::invalid_argument);
  EXPECT_THROW(writer.Write(id + 1, 0, nullptr, 0), std::invalid_argument);
  writer.Close();
  EXPECT_THROW(writer.Write(id, 0, nullptr, 0), std::runtime_error);
  EXPECT_EQ(BagReader(tmp / "c").metadata().message_count, 0u);
}

TEST(Bag, NamesAndQos) {
  EXPECT_EQ(RosTopicName("rt/tonus/arm/stiffness"), "/tonus/arm/stiffness");
  EXPECT_EQ(DdsTopicName("/tonus/arm/stiffness"), "rt/tonus/arm/stiffness");
  EXPECT_EQ(RosTypeName("tonus::msg::dds_::ArmStiffness_"), "tonus/msg/ArmStiffness");
  EXPECT_EQ(DdsTypeName("tonus/msg/ArmStiffness"), "tonus::msg::dds_::ArmStiffness_");
  QosProfile infinite = QosProfile::Reliable(5);
  infinite.deadline_ns = kQosDurationInfinite;
  const std::string text = SerializeOfferedQos({infinite, QosProfile::Latched()});
  // rmw's infinite duration as rosbag2 writes it.
  EXPECT_NE(text.find("sec: 9223372036\n    nsec: 854775807"), std::string::npos) << text;
  const auto back = ParseOfferedQos(text);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0], infinite);
  EXPECT_EQ(back[1], QosProfile::Latched());
  // The v9 spelling (names) is read too.
  const auto v9 = ParseOfferedQos(
      "- history: keep_last\n  depth: 1\n  reliability: reliable\n  durability: transient_local\n"
      "  deadline: {sec: 0, nsec: 0}\n  lifespan: {sec: 0, nsec: 0}\n  liveliness: automatic\n"
      "  liveliness_lease_duration: {sec: 0, nsec: 0}\n  avoid_ros_namespace_conventions: false\n");
  ASSERT_EQ(v9.size(), 1u);
  EXPECT_EQ(v9[0], QosProfile::Latched());
  EXPECT_THROW(ParseOfferedQos("- history: 1\n"), std::runtime_error);
}

// Issue 8: sec * 1e9 + nsec overflowed int64 for an unnormalised nsec.
TEST(Bag, OfferedQosDurationsDoNotOverflow) {
  const std::string head = "- history: 1\n  depth: 1\n  reliability: 1\n  durability: 2\n";
  const std::string tail =
      "  lifespan: {sec: 0, nsec: 0}\n  liveliness: 1\n"
      "  liveliness_lease_duration: {sec: 0, nsec: 0}\n  avoid_ros_namespace_conventions: false\n";
  const auto big =
      ParseOfferedQos(head + "  deadline: {sec: 9223372035, nsec: 2000000000}\n" + tail);
  ASSERT_EQ(big.size(), 1u);
  EXPECT_EQ(big[0].deadline_ns, kQosDurationInfinite);
  const auto carried = ParseOfferedQos(head + "  deadline: {sec: 1, nsec: 2500000000}\n" + tail);
  ASSERT_EQ(carried.size(), 1u);
  EXPECT_EQ(carried[0].deadline_ns, 3'500'000'000);
}

// Issue 8: the durations of a storage whose stamps lie further apart than int64 ns
// overflowed (metadata rebuilt by the reader, and the writer's own).
TEST(Bag, StampsFarApartGiveASaturatedDuration) {
  TempDir tmp("bag_span");
  const std::string dir = tmp / "b";
  constexpr int64_t kMin = std::numeric_limits<int64_t>::min(),
                    kMax = std::numeric_limits<int64_t>::max();
  {
    BagWriter writer(dir);
    const int64_t id = writer.AddTopic({"/x", "tonus/msg/EmgSample", "cdr", ""});
    const uint8_t byte = 1;
    writer.Write(id, kMin, &byte, 1);
    // kMax - 1: the default read filter's end (kMax) is exclusive.
    writer.Write(id, kMax - 1, &byte, 1);
    EXPECT_EQ(writer.Metadata().duration_ns, kMax);
    writer.Close();
  }
  std::filesystem::remove(dir + "/metadata.yaml");
  BagReader reader(dir);
  EXPECT_EQ(reader.metadata().duration_ns, kMax);
  EXPECT_EQ(reader.metadata().starting_time_ns, kMin);
  BagMessage m;
  std::size_t n = 0;
  while (reader.Next(&m)) ++n;
  EXPECT_EQ(n, 2u);
}

}  // namespace
}  // namespace tonus::recording
