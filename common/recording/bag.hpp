#pragma once
// rosbag2 bags (spec §5): the recording format ROS 2 users have tools for (`ros2 bag info`,
// `ros2 bag play`, rosbags, PlotJuggler). Payloads are opaque CDR byte vectors here; the DDS
// layer serialises. Layout (see docs/recordings.md):
//
//   <dir>/metadata.yaml     rosbag2_bagfile_information, version 5 (Humble layout)
//   <dir>/<name>_0.db3      SQLite3 storage:
//     topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
//            serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)
//     messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,
//              data BLOB NOT NULL)
//     CREATE INDEX timestamp_idx ON messages (timestamp ASC)
//
// No `schema` table is written: rosbag2 readers then infer storage schema version 2 from the
// offered_qos_profiles column, the one layout that Foxy through Rolling all read. Topic names are
// ROS 2 names ("/tonus/myo/emg", the DDS topic "rt/tonus/myo/emg" without "rt"), type names ROS 2
// interface names ("tonus/msg/EmgSample" for the DDS type "tonus::msg::dds_::EmgSample_"),
// message timestamps int64 ns (the sample's own stamp, so a replay reproduces the stamps).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

struct sqlite3;       // SQLite handles (sqlite3.h is needed only by the implementation)
struct sqlite3_stmt;

namespace tonus::recording {

// ---- names -------------------------------------------------------------------------------
// "rt/tonus/myo/emg" -> "/tonus/myo/emg"; a name without "rt/" is returned with a leading '/'.
std::string RosTopicName(const std::string& dds_topic);
// "/tonus/myo/emg" -> "rt/tonus/myo/emg".
std::string DdsTopicName(const std::string& ros_topic);
// "tonus::msg::dds_::EmgSample_" -> "tonus/msg/EmgSample"; other names returned unchanged.
std::string RosTypeName(const std::string& dds_type);
// "tonus/msg/EmgSample" -> "tonus::msg::dds_::EmgSample_"; other names returned unchanged.
std::string DdsTypeName(const std::string& ros_type);

// ---- QoS -----------------------------------------------------------------------------------
// rmw enum values as rosbag2 metadata versions <= 8 store them (integers).
enum class QosHistory : int { kSystemDefault = 0, kKeepLast = 1, kKeepAll = 2, kUnknown = 3 };
enum class QosReliability : int { kSystemDefault = 0, kReliable = 1, kBestEffort = 2, kUnknown = 3 };
enum class QosDurability : int { kSystemDefault = 0, kTransientLocal = 1, kVolatile = 2, kUnknown = 3 };
enum class QosLiveliness : int { kSystemDefault = 0, kAutomatic = 1, kManualByTopic = 3, kUnknown = 4 };

constexpr int64_t kQosDurationInfinite = std::numeric_limits<int64_t>::max();  // ns
constexpr int64_t kQosDurationDefault = 0;  // ns; written as {sec: 0, nsec: 0} (unspecified)

// One offered QoS profile of a topic's publisher, as rosbag2 records it.
struct QosProfile {
  QosHistory history = QosHistory::kKeepLast;
  int depth = 10;  // samples kept (keep-last)
  QosReliability reliability = QosReliability::kReliable;
  QosDurability durability = QosDurability::kVolatile;
  int64_t deadline_ns = kQosDurationDefault;                   // ns
  int64_t lifespan_ns = kQosDurationDefault;                   // ns
  QosLiveliness liveliness = QosLiveliness::kAutomatic;
  int64_t liveliness_lease_duration_ns = kQosDurationDefault;  // ns
  bool avoid_ros_namespace_conventions = false;

  // Sensor streams (spec §3): best effort, keep last `depth`, `deadline_ns` (0 = none).
  static QosProfile Sensor(int depth = 10, int64_t deadline_ns = kQosDurationDefault);
  // Estimates: reliable keep-last.
  static QosProfile Reliable(int depth = 10);
  // Calibration: reliable, transient local, keep last 1.
  static QosProfile Latched();
  bool operator==(const QosProfile& other) const;
};

// The YAML string of the topics table and metadata.yaml ("- history: 1\n  depth: 10\n ...").
std::string SerializeOfferedQos(const std::vector<QosProfile>& profiles);
// Parses that string; accepts the integer form (<= v8) and the names of v9 ("reliable", ...).
// Throws std::runtime_error naming the problem. "" gives no profile.
std::vector<QosProfile> ParseOfferedQos(const std::string& yaml);

// ---- metadata ------------------------------------------------------------------------------
struct BagTopic {
  std::string name;                         // ROS 2 topic name, e.g. "/tonus/myo/emg"
  std::string type;                         // ROS 2 type name, e.g. "tonus/msg/EmgSample"
  std::string serialization_format = "cdr";
  std::string offered_qos_profiles;         // SerializeOfferedQos(...) ("" = none recorded)
};

struct BagTopicInfo {
  BagTopic topic;
  uint64_t message_count = 0;
};

struct BagFileInfo {
  std::string path;                // relative to the bag directory
  int64_t starting_time_ns = 0;    // ns since epoch (first message's stamp)
  int64_t duration_ns = 0;         // ns, last - first stamp
  uint64_t message_count = 0;
};

struct BagMetadata {
  int version = 5;                              // rosbag2 metadata version (5 = Humble)
  std::string storage_identifier = "sqlite3";
  std::vector<std::string> relative_file_paths;
  int64_t duration_ns = 0;                      // ns, last - first stamp over the bag
  int64_t starting_time_ns = 0;                 // ns since epoch, first stamp
  uint64_t message_count = 0;
  std::vector<BagTopicInfo> topics_with_message_count;
  std::string compression_format;               // "" (compression is not supported)
  std::string compression_mode;                 // ""
  std::vector<BagFileInfo> files;               // version >= 5
};

// metadata.yaml text of `metadata` (top key rosbag2_bagfile_information).
std::string BagMetadataToYaml(const BagMetadata& metadata);
// Parses a metadata.yaml file; throws std::runtime_error naming the file and the missing field.
BagMetadata ReadBagMetadata(const std::string& metadata_yaml_path);

// ---- writer --------------------------------------------------------------------------------
struct BagWriterOptions {
  std::string bag_name;                      // storage file stem; "" = the directory's name
  std::size_t messages_per_transaction = 1000;  // one COMMIT per this many messages [count]
  bool synchronous = false;  // false: PRAGMA synchronous=OFF, journal in memory (fast; a crash
                             // can lose the last transaction); true: SQLite defaults

  bool IsValid(std::string* why) const;
};

class BagWriter {
 public:
  // Creates `directory` (it must not exist, or be empty) and the storage file in it. Throws
  // std::runtime_error with the path and SQLite's message.
  explicit BagWriter(const std::string& directory, const BagWriterOptions& options = {});
  ~BagWriter();  // Close(), errors swallowed; call Close() yourself to see them
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // Registers a topic; returns its id. Adding a name again with the same type returns the old id;
  // with another type it throws.
  int64_t AddTopic(const BagTopic& topic);
  // Appends one message (stamps need not be ordered). Throws for an unknown topic or SQL error.
  void Write(int64_t topic_id, int64_t stamp_ns, const uint8_t* data, std::size_t size);
  void Write(const std::string& topic, int64_t stamp_ns, const std::vector<uint8_t>& data);
  // Commits and writes metadata.yaml (atomically). Idempotent.
  void Close();

  const std::string& directory() const { return directory_; }
  // Metadata as Close() writes it (counts up to now).
  BagMetadata Metadata() const;

 private:
  void Exec(const char* sql);
  void Commit();

  std::string directory_;
  std::string file_name_;
  BagWriterOptions options_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  bool in_transaction_ = false;
  std::size_t pending_ = 0;
  std::vector<BagTopicInfo> topics_;                  // index = id - 1
  std::unordered_map<std::string, int64_t> topic_ids_;
  uint64_t message_count_ = 0;
  int64_t first_ns_ = std::numeric_limits<int64_t>::max();
  int64_t last_ns_ = std::numeric_limits<int64_t>::min();
};

// ---- reader --------------------------------------------------------------------------------
struct BagMessage {
  std::string topic;          // ROS 2 topic name
  int64_t stamp_ns = 0;
  std::vector<uint8_t> data;  // CDR payload, bytes as written
};

struct BagReadFilter {
  int64_t start_ns = std::numeric_limits<int64_t>::min();  // first stamp included [ns]
  int64_t end_ns = std::numeric_limits<int64_t>::max();    // first stamp excluded [ns]
  std::vector<std::string> topics;                         // empty = all topics
};

class BagReader {
 public:
  // Opens a bag directory. Without metadata.yaml (an interrupted recording) the *.db3 files of
  // the directory are read and the metadata rebuilt from them (metadata_from_yaml() false).
  // Throws std::runtime_error naming the file (unsupported storage or compression, SQL errors).
  explicit BagReader(const std::string& directory);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const BagMetadata& metadata() const { return metadata_; }
  bool metadata_from_yaml() const { return metadata_from_yaml_; }
  // Topics of the storage files (by name, first definition wins) with message counts.
  const std::vector<BagTopicInfo>& topics() const { return topics_; }

  // (Re)starts the iteration over the messages passing `filter`, in timestamp order (ties in
  // write order; several files are merged).
  void Open(const BagReadFilter& filter = {});
  // Next message; false at the end. Reuses message->data's storage.
  bool Next(BagMessage* message);

 private:
  struct File;

  std::string directory_;
  BagMetadata metadata_;
  bool metadata_from_yaml_ = false;
  std::vector<BagTopicInfo> topics_;
  std::vector<std::unique_ptr<File>> files_;
  bool opened_ = false;
};

}  // namespace tonus::recording
