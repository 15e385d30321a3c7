#include "recording/bag.hpp"

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

#include "core/csv.hpp"
#include "core/text_file.hpp"

namespace tonus::recording {
namespace {

namespace fs = std::filesystem;
constexpr char kDdsTypeInfix[] = "::msg::dds_::";
constexpr int64_t kNsPerSec = 1000000000;

std::runtime_error SqlError(sqlite3* db, const std::string& path, const std::string& what) {
  return std::runtime_error(path + ": " + what + ": " + (db ? sqlite3_errmsg(db) : "no database"));
}

// Duration in ns -> rmw {sec, nsec}. Infinite is rmw's RMW_DURATION_INFINITE
// {9223372036, 854775807}, i.e. INT64_MAX ns split.
void EmitDuration(YAML::Emitter& out, const char* key, int64_t ns) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "sec" << YAML::Value << ns / kNsPerSec;
  out << YAML::Key << "nsec" << YAML::Value << ns % kNsPerSec;
  out << YAML::EndMap;
}

// last - first, ns, saturated at the int64 maximum: stamps are whatever the storage holds, and
// two far apart would overflow (issue 8: found reading the code the bag fuzz target drives).
int64_t Span(int64_t first, int64_t last) {
  int64_t d = 0;
  return __builtin_sub_overflow(last, first, &d) ? std::numeric_limits<int64_t>::max() : d;
}

int64_t ParseDuration(const YAML::Node& node, const char* key) {
  const YAML::Node d = node[key];
  if (!d || !d["sec"] || !d["nsec"])
    throw std::runtime_error(std::string("offered_qos_profiles: missing '") + key + "'");
  uint64_t sec = d["sec"].as<uint64_t>();
  uint64_t nsec = d["nsec"].as<uint64_t>();
  // Fast DDS' and Cyclone's pre-Galactic "infinite" spellings map to infinite, as rosbag2 does.
  if (sec >= 9223372036ull || (sec == 0x7FFFFFFFull && nsec >= 0x7FFFFFFFull))
    return kQosDurationInfinite;
  // nsec of a second or more (not normalised): carried into sec, and whatever does not fit in
  // int64 ns is infinite (sec * 1e9 + nsec overflowed before; issue 8, as above).
  sec += nsec / kNsPerSec;
  nsec %= kNsPerSec;
  if (sec >= 9223372036ull) return kQosDurationInfinite;  // sec < this: the sum fits
  return static_cast<int64_t>(sec) * kNsPerSec + static_cast<int64_t>(nsec);
}

// Integer (metadata <= 8) or name (metadata 9) policy values.
int ParsePolicy(const YAML::Node& node, const char* key,
                const std::vector<std::pair<const char*, int>>& names) {
  const YAML::Node v = node[key];
  if (!v) throw std::runtime_error(std::string("offered_qos_profiles: missing '") + key + "'");
  const std::string text = v.as<std::string>();
  for (const auto& [name, value] : names)
    if (text == name) return value;
  try {
    return v.as<int>();
  } catch (const YAML::Exception&) {
    throw std::runtime_error(std::string("offered_qos_profiles: '") + key + "' = '" + text +
                             "' is not a known policy");
  }
}

void EmitTopic(YAML::Emitter& out, const BagTopic& topic) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << topic.name;
  out << YAML::Key << "type" << YAML::Value << topic.type;
  out << YAML::Key << "serialization_format" << YAML::Value << topic.serialization_format;
  // rosbag2 stores the QoS list as one YAML string inside the YAML (versions 4..8).
  out << YAML::Key << "offered_qos_profiles" << YAML::Value << YAML::DoubleQuoted
      << topic.offered_qos_profiles;
  out << YAML::EndMap;
}

YAML::Node Require(const YAML::Node& node, const char* key, const std::string& where) {
  const YAML::Node child = node[key];
  if (!child) throw std::runtime_error(where + ": missing field '" + key + "'");
  return child;
}

struct Statement {
  sqlite3_stmt* stmt = nullptr;
  ~Statement() { sqlite3_finalize(stmt); }
};

// Topic rows of one storage file: id -> topic.
std::vector<std::pair<int64_t, BagTopic>> ReadTopicsTable(sqlite3* db, const std::string& path) {
  Statement s;
  const char* sql =
      "SELECT id, name, type, serialization_format, offered_qos_profiles FROM topics ORDER BY id";
  if (sqlite3_prepare_v2(db, sql, -1, &s.stmt, nullptr) != SQLITE_OK) {
    // Schema version 1 bags have no offered_qos_profiles column.
    sqlite3_finalize(s.stmt);
    s.stmt = nullptr;
    sql = "SELECT id, name, type, serialization_format, '' FROM topics ORDER BY id";
    if (sqlite3_prepare_v2(db, sql, -1, &s.stmt, nullptr) != SQLITE_OK)
      throw SqlError(db, path, "reading the topics table");
  }
  std::vector<std::pair<int64_t, BagTopic>> out;
  const auto text = [&](int col) {
    const auto* p = sqlite3_column_text(s.stmt, col);
    return p ? std::string(reinterpret_cast<const char*>(p)) : std::string();
  };
  int rc;
  while ((rc = sqlite3_step(s.stmt)) == SQLITE_ROW)
    out.push_back({sqlite3_column_int64(s.stmt, 0), BagTopic{text(1), text(2), text(3), text(4)}});
  if (rc != SQLITE_DONE) throw SqlError(db, path, "reading the topics table");
  return out;
}

}  // namespace

// ---- names -------------------------------------------------------------------------------
std::string RosTopicName(const std::string& dds_topic) {
  if (dds_topic.rfind("rt/", 0) == 0) return dds_topic.substr(2);
  return dds_topic.empty() || dds_topic[0] != '/' ? "/" + dds_topic : dds_topic;
}

std::string DdsTopicName(const std::string& ros_topic) {
  return "rt" + (ros_topic.empty() || ros_topic[0] != '/' ? "/" + ros_topic : ros_topic);
}

std::string RosTypeName(const std::string& dds_type) {
  const auto pos = dds_type.find(kDdsTypeInfix);
  if (pos == std::string::npos || dds_type.empty() || dds_type.back() != '_') return dds_type;
  const std::string package = dds_type.substr(0, pos);
  const std::string name = dds_type.substr(pos + sizeof(kDdsTypeInfix) - 1,
                                           dds_type.size() - 1 - (pos + sizeof(kDdsTypeInfix) - 1));
  return package + "/msg/" + name;
}

std::string DdsTypeName(const std::string& ros_type) {
  const auto pos = ros_type.find("/msg/");
  if (pos == std::string::npos) return ros_type;
  return ros_type.substr(0, pos) + kDdsTypeInfix + ros_type.substr(pos + 5) + "_";
}

// ---- QoS -----------------------------------------------------------------------------------
QosProfile QosProfile::Sensor(int depth, int64_t deadline_ns) {
  QosProfile p;
  p.depth = depth;
  p.reliability = QosReliability::kBestEffort;
  p.deadline_ns = deadline_ns;
  return p;
}

QosProfile QosProfile::Reliable(int depth) {
  QosProfile p;
  p.depth = depth;
  return p;
}

QosProfile QosProfile::Latched() {
  QosProfile p;
  p.depth = 1;
  p.durability = QosDurability::kTransientLocal;
  return p;
}

bool QosProfile::operator==(const QosProfile& o) const {
  return history == o.history && depth == o.depth && reliability == o.reliability &&
         durability == o.durability && deadline_ns == o.deadline_ns &&
         lifespan_ns == o.lifespan_ns && liveliness == o.liveliness &&
         liveliness_lease_duration_ns == o.liveliness_lease_duration_ns &&
         avoid_ros_namespace_conventions == o.avoid_ros_namespace_conventions;
}

std::string SerializeOfferedQos(const std::vector<QosProfile>& profiles) {
  if (profiles.empty()) return "";
  YAML::Emitter out;
  out << YAML::BeginSeq;
  for (const auto& p : profiles) {
    out << YAML::BeginMap;
    out << YAML::Key << "history" << YAML::Value << static_cast<int>(p.history);
    out << YAML::Key << "depth" << YAML::Value << p.depth;
    out << YAML::Key << "reliability" << YAML::Value << static_cast<int>(p.reliability);
    out << YAML::Key << "durability" << YAML::Value << static_cast<int>(p.durability);
    EmitDuration(out, "deadline", p.deadline_ns);
    EmitDuration(out, "lifespan", p.lifespan_ns);
    out << YAML::Key << "liveliness" << YAML::Value << static_cast<int>(p.liveliness);
    EmitDuration(out, "liveliness_lease_duration", p.liveliness_lease_duration_ns);
    out << YAML::Key << "avoid_ros_namespace_conventions" << YAML::Value
        << p.avoid_ros_namespace_conventions;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  return out.c_str();
}

std::vector<QosProfile> ParseOfferedQos(const std::string& yaml) {
  std::vector<QosProfile> out;
  if (yaml.empty()) return out;
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(std::string("offered_qos_profiles: not YAML: ") + e.what());
  }
  if (!root.IsSequence()) throw std::runtime_error("offered_qos_profiles: not a YAML sequence");
  for (const auto& node : root) {
    QosProfile p;
    p.history = static_cast<QosHistory>(
        ParsePolicy(node, "history",
                    {{"system_default", 0}, {"keep_last", 1}, {"keep_all", 2}, {"unknown", 3}}));
    p.depth = node["depth"] ? node["depth"].as<int>() : 0;
    p.reliability = static_cast<QosReliability>(
        ParsePolicy(node, "reliability",
                    {{"system_default", 0}, {"reliable", 1}, {"best_effort", 2}, {"unknown", 3}}));
    p.durability = static_cast<QosDurability>(ParsePolicy(
        node, "durability",
        {{"system_default", 0}, {"transient_local", 1}, {"volatile", 2}, {"unknown", 3}}));
    p.deadline_ns = ParseDuration(node, "deadline");
    p.lifespan_ns = ParseDuration(node, "lifespan");
    p.liveliness = static_cast<QosLiveliness>(ParsePolicy(
        node, "liveliness",
        {{"system_default", 0}, {"automatic", 1}, {"manual_by_topic", 3}, {"unknown", 4}}));
    p.liveliness_lease_duration_ns = ParseDuration(node, "liveliness_lease_duration");
    p.avoid_ros_namespace_conventions = node["avoid_ros_namespace_conventions"] &&
                                        node["avoid_ros_namespace_conventions"].as<bool>();
    out.push_back(p);
  }
  return out;
}

// ---- metadata ------------------------------------------------------------------------------
std::string BagMetadataToYaml(const BagMetadata& m) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value
      << YAML::BeginMap;
  out << YAML::Key << "version" << YAML::Value << m.version;
  out << YAML::Key << "storage_identifier" << YAML::Value << m.storage_identifier;
  out << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds"
      << YAML::Value << m.duration_ns << YAML::EndMap;
  out << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key
      << "nanoseconds_since_epoch" << YAML::Value << m.starting_time_ns << YAML::EndMap;
  out << YAML::Key << "message_count" << YAML::Value << m.message_count;
  out << YAML::Key << "topics_with_message_count" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : m.topics_with_message_count) {
    out << YAML::BeginMap << YAML::Key << "topic_metadata" << YAML::Value;
    EmitTopic(out, t.topic);
    out << YAML::Key << "message_count" << YAML::Value << t.message_count << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "compression_format" << YAML::Value << YAML::DoubleQuoted
      << m.compression_format;
  out << YAML::Key << "compression_mode" << YAML::Value << YAML::DoubleQuoted << m.compression_mode;
  out << YAML::Key << "relative_file_paths" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : m.relative_file_paths) out << p;
  out << YAML::EndSeq;
  // rosbag2 >= metadata version 5 requires the per-file list.
  out << YAML::Key << "files" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : m.files) {
    out << YAML::BeginMap;
    out << YAML::Key << "path" << YAML::Value << f.path;
    out << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key
        << "nanoseconds_since_epoch" << YAML::Value << f.starting_time_ns << YAML::EndMap;
    out << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds"
        << YAML::Value << f.duration_ns << YAML::EndMap;
    out << YAML::Key << "message_count" << YAML::Value << f.message_count;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

BagMetadata ReadBagMetadata(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(core::ReadTextFile(path));
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": cannot read metadata: " + e.what());
  }
  try {
    const YAML::Node info = Require(root, "rosbag2_bagfile_information", path);
    BagMetadata m;
    m.version = Require(info, "version", path).as<int>();
    m.storage_identifier = Require(info, "storage_identifier", path).as<std::string>();
    m.duration_ns = Require(Require(info, "duration", path), "nanoseconds", path).as<int64_t>();
    m.starting_time_ns =
        Require(Require(info, "starting_time", path), "nanoseconds_since_epoch", path)
            .as<int64_t>();
    m.message_count = Require(info, "message_count", path).as<uint64_t>();
    for (const auto& t : Require(info, "topics_with_message_count", path)) {
      const YAML::Node tm = Require(t, "topic_metadata", path + ": topics_with_message_count");
      BagTopicInfo ti;
      ti.topic.name = Require(tm, "name", path).as<std::string>();
      ti.topic.type = Require(tm, "type", path).as<std::string>();
      ti.topic.serialization_format = Require(tm, "serialization_format", path).as<std::string>();
      if (tm["offered_qos_profiles"]) {
        // A string for versions 4..8, a YAML sequence for 9+: keep the text either way.
        const YAML::Node q = tm["offered_qos_profiles"];
        if (q.IsScalar()) {
          ti.topic.offered_qos_profiles = q.as<std::string>();
        } else {
          YAML::Emitter e;
          e << q;
          ti.topic.offered_qos_profiles = e.c_str();
        }
      }
      ti.message_count = Require(t, "message_count", path).as<uint64_t>();
      m.topics_with_message_count.push_back(ti);
    }
    if (info["compression_format"])
      m.compression_format = info["compression_format"].as<std::string>();
    if (info["compression_mode"]) m.compression_mode = info["compression_mode"].as<std::string>();
    for (const auto& p : Require(info, "relative_file_paths", path))
      m.relative_file_paths.push_back(p.as<std::string>());
    if (info["files"]) {
      for (const auto& f : info["files"]) {
        BagFileInfo fi;
        fi.path = Require(f, "path", path + ": files").as<std::string>();
        fi.starting_time_ns =
            Require(Require(f, "starting_time", path), "nanoseconds_since_epoch", path)
                .as<int64_t>();
        fi.duration_ns = Require(Require(f, "duration", path), "nanoseconds", path).as<int64_t>();
        fi.message_count = Require(f, "message_count", path).as<uint64_t>();
        m.files.push_back(fi);
      }
    }
    return m;
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": bad metadata: " + e.what());
  }
}

// ---- writer --------------------------------------------------------------------------------
bool BagWriterOptions::IsValid(std::string* why) const {
  if (messages_per_transaction == 0) {
    if (why) *why = "messages_per_transaction = 0 must be >= 1";
    return false;
  }
  if (bag_name.find('/') != std::string::npos) {
    if (why) *why = "bag_name = '" + bag_name + "' must not contain '/'";
    return false;
  }
  return true;
}

BagWriter::BagWriter(const std::string& directory, const BagWriterOptions& options)
    : directory_(directory), options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("BagWriterOptions: " + why);
  std::error_code ec;
  if (fs::exists(directory, ec) && !(fs::is_directory(directory) && fs::is_empty(directory)))
    throw std::runtime_error(directory + ": bag directory exists and is not empty");
  fs::create_directories(directory, ec);
  if (ec) throw std::runtime_error(directory + ": cannot create bag directory: " + ec.message());
  std::string stem = options.bag_name;
  if (stem.empty()) stem = fs::absolute(directory).lexically_normal().filename().string();
  if (stem.empty()) stem = fs::absolute(directory).lexically_normal().parent_path().filename();
  if (stem.empty()) stem = "bag";
  file_name_ = stem + "_0.db3";
  const std::string path = (fs::path(directory) / file_name_).string();
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const auto error = SqlError(db_, path, "cannot create storage");
    sqlite3_close(db_);
    db_ = nullptr;
    throw error;
  }
  if (!options.synchronous) {
    Exec("PRAGMA journal_mode=MEMORY;");
    Exec("PRAGMA synchronous=OFF;");
  }
  Exec(
      "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
      "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);");
  Exec(
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
      "timestamp INTEGER NOT NULL, data BLOB NOT NULL);");
  Exec("CREATE INDEX timestamp_idx ON messages (timestamp ASC);");
  if (sqlite3_prepare_v2(db_, "INSERT INTO messages (timestamp, topic_id, data) VALUES (?, ?, ?);",
                         -1, &insert_, nullptr) != SQLITE_OK)
    throw SqlError(db_, path, "preparing the insert");
}

BagWriter::~BagWriter() {
  try {
    Close();
  } catch (...) {
  }
  sqlite3_finalize(insert_);
  sqlite3_close(db_);
}

void BagWriter::Exec(const char* sql) {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    std::string text = message ? message : "unknown error";
    sqlite3_free(message);
    throw std::runtime_error(directory_ + "/" + file_name_ + ": '" + sql + "': " + text);
  }
}

void BagWriter::Commit() {
  if (!in_transaction_) return;
  Exec("COMMIT;");
  in_transaction_ = false;
  pending_ = 0;
}

int64_t BagWriter::AddTopic(const BagTopic& topic) {
  if (!db_) throw std::runtime_error(directory_ + ": bag is closed");
  if (auto it = topic_ids_.find(topic.name); it != topic_ids_.end()) {
    const BagTopic& old = topics_[static_cast<std::size_t>(it->second - 1)].topic;
    if (old.type != topic.type || old.serialization_format != topic.serialization_format)
      throw std::runtime_error(directory_ + ": topic '" + topic.name + "' added as '" + old.type +
                               "' (" + old.serialization_format + ") and again as '" + topic.type +
                               "' (" + topic.serialization_format + ")");
    return it->second;
  }
  if (topic.name.empty() || topic.type.empty() || topic.serialization_format.empty())
    throw std::invalid_argument(directory_ +
                                ": topic name, type and serialization format must "
                                "not be empty (name '" +
                                topic.name + "', type '" + topic.type + "')");
  Statement s;
  if (sqlite3_prepare_v2(db_,
                         "INSERT INTO topics (id, name, type, serialization_format, "
                         "offered_qos_profiles) VALUES (?, ?, ?, ?, ?);",
                         -1, &s.stmt, nullptr) != SQLITE_OK)
    throw SqlError(db_, directory_, "preparing the topic insert");
  const int64_t id = static_cast<int64_t>(topics_.size()) + 1;
  sqlite3_bind_int64(s.stmt, 1, id);
  sqlite3_bind_text(s.stmt, 2, topic.name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.stmt, 3, topic.type.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.stmt, 4, topic.serialization_format.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.stmt, 5, topic.offered_qos_profiles.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(s.stmt) != SQLITE_DONE)
    throw SqlError(db_, directory_, "adding topic '" + topic.name + "'");
  topics_.push_back(BagTopicInfo{topic, 0});
  topic_ids_[topic.name] = id;
  return id;
}

void BagWriter::Write(int64_t topic_id, int64_t stamp_ns, const uint8_t* data, std::size_t size) {
  if (!db_) throw std::runtime_error(directory_ + ": bag is closed");
  if (topic_id < 1 || topic_id > static_cast<int64_t>(topics_.size()))
    throw std::invalid_argument(directory_ + ": topic id " + std::to_string(topic_id) +
                                " not added (ids 1.." + std::to_string(topics_.size()) + ")");
  if (!in_transaction_) {
    Exec("BEGIN TRANSACTION;");
    in_transaction_ = true;
  }
  static const uint8_t kEmpty = 0;  // sqlite binds a NULL pointer as NULL, which NOT NULL refuses
  sqlite3_bind_int64(insert_, 1, stamp_ns);
  sqlite3_bind_int64(insert_, 2, topic_id);
  sqlite3_bind_blob64(insert_, 3, size ? data : &kEmpty, size, SQLITE_STATIC);
  const int rc = sqlite3_step(insert_);
  sqlite3_reset(insert_);
  sqlite3_clear_bindings(insert_);
  if (rc != SQLITE_DONE) throw SqlError(db_, directory_, "writing a message");
  ++topics_[static_cast<std::size_t>(topic_id - 1)].message_count;
  ++message_count_;
  first_ns_ = std::min(first_ns_, stamp_ns);
  last_ns_ = std::max(last_ns_, stamp_ns);
  if (++pending_ >= options_.messages_per_transaction) Commit();
}

void BagWriter::Write(const std::string& topic, int64_t stamp_ns,
                      const std::vector<uint8_t>& data) {
  const auto it = topic_ids_.find(topic);
  if (it == topic_ids_.end())
    throw std::invalid_argument(directory_ + ": topic '" + topic + "' was not added");
  Write(it->second, stamp_ns, data.data(), data.size());
}

BagMetadata BagWriter::Metadata() const {
  BagMetadata m;
  m.relative_file_paths = {file_name_};
  m.message_count = message_count_;
  if (message_count_ > 0) {
    m.starting_time_ns = first_ns_;
    m.duration_ns = Span(first_ns_, last_ns_);
  }
  m.topics_with_message_count = topics_;
  m.files = {BagFileInfo{file_name_, m.starting_time_ns, m.duration_ns, message_count_}};
  return m;
}

void BagWriter::Close() {
  if (!db_) return;
  Commit();
  sqlite3_finalize(insert_);
  insert_ = nullptr;
  if (sqlite3_close(db_) != SQLITE_OK) throw SqlError(db_, directory_, "closing the storage");
  db_ = nullptr;
  core::WriteFileAtomically((fs::path(directory_) / "metadata.yaml").string(),
                            BagMetadataToYaml(Metadata()));
}

// ---- reader --------------------------------------------------------------------------------
struct BagReader::File {
  std::string path;
  sqlite3* db = nullptr;
  sqlite3_stmt* select = nullptr;
  std::unordered_map<int64_t, std::string> topic_names;  // id -> name
  std::unordered_set<int64_t> wanted;                    // topic ids passing the filter
  bool has_row = false;
  ~File() {
    sqlite3_finalize(select);
    sqlite3_close(db);
  }
  void Step() {
    while (true) {
      const int rc = sqlite3_step(select);
      if (rc == SQLITE_DONE) {
        has_row = false;
        return;
      }
      if (rc != SQLITE_ROW) throw SqlError(db, path, "reading messages");
      if (wanted.count(sqlite3_column_int64(select, 0))) {
        has_row = true;
        return;
      }
    }
  }
};

BagReader::BagReader(const std::string& directory) : directory_(directory) {
  std::error_code ec;
  if (!fs::is_directory(directory, ec))
    throw std::runtime_error(directory + ": not a bag directory");
  const fs::path yaml = fs::path(directory) / "metadata.yaml";
  std::vector<std::string> relative;
  if (fs::exists(yaml, ec)) {
    metadata_ = ReadBagMetadata(yaml.string());
    metadata_from_yaml_ = true;
    if (metadata_.storage_identifier != "sqlite3")
      throw std::runtime_error(yaml.string() + ": storage_identifier '" +
                               metadata_.storage_identifier + "' is not supported (sqlite3 only)");
    if (!metadata_.compression_format.empty())
      throw std::runtime_error(yaml.string() + ": compression_format '" +
                               metadata_.compression_format + "' is not supported");
    relative = metadata_.relative_file_paths;
  } else {
    for (const auto& entry : fs::directory_iterator(directory))
      if (entry.path().extension() == ".db3") relative.push_back(entry.path().filename().string());
    std::sort(relative.begin(), relative.end());
    if (relative.empty())
      throw std::runtime_error(directory + ": neither metadata.yaml nor a .db3 file");
  }
  for (const auto& rel : relative) {
    auto file = std::make_unique<File>();
    // rosbag2 wrote paths relative to the bag directory (older versions: with the directory).
    fs::path p = fs::path(directory) / rel;
    if (!fs::exists(p, ec) && fs::exists(rel, ec)) p = rel;
    file->path = p.string();
    if (sqlite3_open_v2(file->path.c_str(), &file->db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
      throw SqlError(file->db, file->path, "cannot open storage");
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in the lambda.
    for (const auto& id_topic : ReadTopicsTable(file->db, file->path)) {
      const BagTopic& topic = id_topic.second;
      file->topic_names[id_topic.first] = topic.name;
      const bool known = std::any_of(topics_.begin(), topics_.end(), [&](const BagTopicInfo& t) {
        return t.topic.name == topic.name;
      });
      if (!known) topics_.push_back(BagTopicInfo{topic, 0});
    }
    files_.push_back(std::move(file));
  }
  // Message counts per topic from the storage itself (exact even without metadata.yaml).
  BagMetadata rebuilt;
  rebuilt.relative_file_paths = relative;
  int64_t first = std::numeric_limits<int64_t>::max(), last = std::numeric_limits<int64_t>::min();
  for (const auto& file : files_) {
    Statement s;
    if (sqlite3_prepare_v2(file->db,
                           "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM "
                           "messages GROUP BY topic_id",
                           -1, &s.stmt, nullptr) != SQLITE_OK)
      throw SqlError(file->db, file->path, "counting messages");
    BagFileInfo info;
    info.path = fs::path(file->path).filename().string();
    int64_t ffirst = std::numeric_limits<int64_t>::max(),
            flast = std::numeric_limits<int64_t>::min();
    while (sqlite3_step(s.stmt) == SQLITE_ROW) {
      const auto name = file->topic_names[sqlite3_column_int64(s.stmt, 0)];
      const auto count = static_cast<uint64_t>(sqlite3_column_int64(s.stmt, 1));
      for (auto& t : topics_)
        if (t.topic.name == name) t.message_count += count;
      info.message_count += count;
      ffirst = std::min<int64_t>(ffirst, sqlite3_column_int64(s.stmt, 2));
      flast = std::max<int64_t>(flast, sqlite3_column_int64(s.stmt, 3));
    }
    if (info.message_count > 0) {
      info.starting_time_ns = ffirst;
      info.duration_ns = Span(ffirst, flast);
      first = std::min(first, ffirst);
      last = std::max(last, flast);
    }
    rebuilt.message_count += info.message_count;
    rebuilt.files.push_back(info);
  }
  if (!metadata_from_yaml_) {
    rebuilt.topics_with_message_count = topics_;
    if (rebuilt.message_count > 0) {
      rebuilt.starting_time_ns = first;
      rebuilt.duration_ns = Span(first, last);
    }
    metadata_ = rebuilt;
  }
}

BagReader::~BagReader() = default;

void BagReader::Open(const BagReadFilter& filter) {
  for (auto& file : files_) {
    sqlite3_finalize(file->select);
    file->select = nullptr;
    file->wanted.clear();
    for (const auto& [id, name] : file->topic_names)
      if (filter.topics.empty() ||
          std::find(filter.topics.begin(), filter.topics.end(), name) != filter.topics.end())
        file->wanted.insert(id);
    if (sqlite3_prepare_v2(file->db,
                           "SELECT topic_id, timestamp, data FROM messages WHERE timestamp >= ? "
                           "AND timestamp < ? ORDER BY timestamp ASC, id ASC",
                           -1, &file->select, nullptr) != SQLITE_OK)
      throw SqlError(file->db, file->path, "preparing the message query");
    sqlite3_bind_int64(file->select, 1, filter.start_ns);
    sqlite3_bind_int64(file->select, 2, filter.end_ns);
    file->Step();
  }
  opened_ = true;
}

bool BagReader::Next(BagMessage* message) {
  if (!opened_) Open();
  File* best = nullptr;
  int64_t best_stamp = 0;
  for (auto& file : files_) {
    if (!file->has_row) continue;
    const int64_t stamp = sqlite3_column_int64(file->select, 1);
    if (!best || stamp < best_stamp) {
      best = file.get();
      best_stamp = stamp;
    }
  }
  if (!best) return false;
  message->topic = best->topic_names[sqlite3_column_int64(best->select, 0)];
  message->stamp_ns = best_stamp;
  const auto* bytes = static_cast<const uint8_t*>(sqlite3_column_blob(best->select, 2));
  const auto size = static_cast<std::size_t>(sqlite3_column_bytes(best->select, 2));
  message->data.assign(bytes, bytes + size);
  best->Step();
  return true;
}

}  // namespace tonus::recording
