#pragma once
// A recording loaded for replay: every sample as the plain message the replay publishes, in one
// stamp-ordered list across files (spec §5). Sources:
//   - Myo Data Capture CSV sets (one per armband: 0 upper arm, 1 forearm) + optional robot-state
//     CSV (recording/myo_csv.hpp, recording/robot_state_csv.hpp);
//   - a rosbag2 bag written by tonus-record or `tonus bag convert` (CDR payloads, decoded with
//     dds::Deserialize by the topic's type).
// Header-only on purpose: the `tonus` offline tool (which links only the common libraries) uses
// the same loader for `tonus bag convert`, so a converted bag holds exactly the messages that
// tonus-replay publishes from the CSV set.
//
// Message fields from a CSV set (docs/replay.md):
//   stamp_ns = source_stamp_ns = the row's timestamp (us) x 1000 (raw sensor samples);
//   seq = 0-based index of the sample among the armband's kept rows of that stream;
//   IMU: orientation (x, y, z, w), accel m/s^2, gyro rad/s (zero when no accelerometer/gyro row
//   was joined); robot: wrench = (force, torque) in the robot base frame, wrench_frame = 0.
//
// Errors: a recording that cannot be opened at all throws (core::InputError / runtime_error,
// naming the file); corrupt rows / undecodable bag messages are skipped and listed in
// Recording::report with file and line, the rest is kept.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "dds/cdr.hpp"
#include "messages/cell.hpp"
#include "messages/messages.hpp"
#include "messages/topics.hpp"
#include "recording/bag.hpp"
#include "recording/myo_csv.hpp"
#include "recording/records.hpp"
#include "recording/robot_state_csv.hpp"

namespace tonus::replay {

// Every message type, as a small integer (order of TONUS_MSG_FOR_EACH_TYPE).
enum class MsgType : uint8_t {
#define TONUS_REPLAY_ENUM(T) k##T,
  TONUS_MSG_FOR_EACH_TYPE(TONUS_REPLAY_ENUM)
#undef TONUS_REPLAY_ENUM
};

template <class Msg>
constexpr MsgType TypeOf();
#define TONUS_REPLAY_TYPE_OF(T)        \
  template <>                          \
  constexpr MsgType TypeOf<msg::T>() { \
    return MsgType::k##T;              \
  }
TONUS_MSG_FOR_EACH_TYPE(TONUS_REPLAY_TYPE_OF)
#undef TONUS_REPLAY_TYPE_OF

// "EmgSample", ... (the plain struct's name).
inline std::string_view TypeName(MsgType type) {
  switch (type) {
#define TONUS_REPLAY_NAME(T) \
  case MsgType::k##T:        \
    return msg::MessageTraits<msg::T>::kName;
    TONUS_MSG_FOR_EACH_TYPE(TONUS_REPLAY_NAME)
#undef TONUS_REPLAY_NAME
  }
  return "?";
}

// The ROS 2 type name "tonus/msg/EmgSample" (or the DDS name "tonus::msg::dds_::EmgSample_") ->
// type; false for a type that is not a Tonus message.
inline bool MsgTypeFromName(std::string_view name, MsgType* out) {
#define TONUS_REPLAY_FROM_NAME(T)                     \
  if (name == msg::MessageTraits<msg::T>::kRosType || \
      name == msg::MessageTraits<msg::T>::kDdsType) { \
    *out = MsgType::k##T;                             \
    return true;                                      \
  }
  TONUS_MSG_FOR_EACH_TYPE(TONUS_REPLAY_FROM_NAME)
#undef TONUS_REPLAY_FROM_NAME
  return false;
}

// The plain-message type of a Tonus topic name ("rt/tonus/myo/emg", "/tonus/myo/emg" or
// "myo/emg", also in a cell: "/cell2/tonus/myo/emg"); false for another name. *dds_topic gets
// the DDS form of the default cell (the replay publishes into its own --cell).
inline bool TonusTopic(std::string_view name, MsgType* type, std::string* dds_topic) {
  std::string full(name);
  if (full.rfind("rt/", 0) != 0) {
    if (full.rfind("/", 0) == 0)
      full = "rt" + full;
    else if (full.rfind("tonus/", 0) == 0)
      full = "rt/" + full;
    else
      full = "rt/tonus/" + full;
  }
  full = msg::BaseTopic(full);
#define TONUS_REPLAY_FROM_TOPIC(T)                  \
  if (full == msg::MessageTraits<msg::T>::kTopic) { \
    if (type) *type = MsgType::k##T;                \
    if (dds_topic) *dds_topic = full;               \
    return true;                                    \
  }
  TONUS_MSG_FOR_EACH_TYPE(TONUS_REPLAY_FROM_TOPIC)
#undef TONUS_REPLAY_FROM_TOPIC
  return false;
}

// Calls fn(static_cast<const Msg*>(nullptr)) with the message type of `type` (type dispatch).
template <class Fn>
decltype(auto) VisitType(MsgType type, Fn&& fn) {
  switch (type) {
#define TONUS_REPLAY_VISIT(T) \
  case MsgType::k##T:         \
    return fn(static_cast<const msg::T*>(nullptr));
    TONUS_MSG_FOR_EACH_TYPE(TONUS_REPLAY_VISIT)
#undef TONUS_REPLAY_VISIT
  }
  throw std::logic_error("VisitType: bad message type " + std::to_string(static_cast<int>(type)));
}

// ---- records -> messages ----------------------------------------------------------------------
inline msg::EmgSample ToMessage(const recording::EmgRecord& r, msg::Armband band, uint32_t seq) {
  msg::EmgSample m;
  m.stamp_ns = r.stamp_ns;
  m.source_stamp_ns = r.stamp_ns;  // raw sensor sample
  m.armband = static_cast<uint8_t>(band);
  m.seq = seq;
  m.emg = r.emg;
  return m;
}

inline msg::ImuSample ToMessage(const recording::ImuRecord& r, msg::Armband band, uint32_t seq) {
  msg::ImuSample m;
  m.stamp_ns = r.stamp_ns;
  m.source_stamp_ns = r.stamp_ns;
  m.armband = static_cast<uint8_t>(band);
  m.seq = seq;
  m.orientation = {r.orientation.x(), r.orientation.y(), r.orientation.z(), r.orientation.w()};
  m.accel = {r.accel.x(), r.accel.y(), r.accel.z()};  // m/s^2, sensor frame
  m.gyro = {r.gyro.x(), r.gyro.y(), r.gyro.z()};      // rad/s, sensor frame
  return m;
}

inline msg::RobotState ToMessage(const recording::RobotStateRecord& r) {
  msg::RobotState m;
  m.stamp_ns = r.stamp_ns;
  m.source_stamp_ns = r.stamp_ns;
  m.position = {r.position.x(), r.position.y(), r.position.z()};
  m.orientation = {r.orientation.x(), r.orientation.y(), r.orientation.z(), r.orientation.w()};
  m.linear_velocity = {r.linear_velocity.x(), r.linear_velocity.y(), r.linear_velocity.z()};
  m.wrench = {r.force.x(), r.force.y(), r.force.z(), r.torque.x(), r.torque.y(), r.torque.z()};
  m.wrench_frame = static_cast<uint8_t>(msg::WrenchFrame::kBase);
  return m;
}

// ---- the recording ----------------------------------------------------------------------------
// One replayed topic.
struct Stream {
  std::string topic;  // DDS topic name, e.g. "rt/tonus/myo/emg"
  MsgType type = MsgType::kEmgSample;
  std::string qos;                   // offered QoS string from the bag ("" for CSV sources)
  std::size_t skipped = 0;           // corrupt rows / undecodable messages, not replayed
  std::vector<std::string> sources;  // files the stream comes from
};

// One sample in stamp order.
struct Entry {
  int64_t stamp_ns = 0;  // ns, the message's stamp_ns
  uint32_t stream = 0;   // index into Recording::streams
  uint32_t index = 0;    // index into Storage<Msg>() of the stream's type
};

class Recording {
 public:
  template <class Msg>
  std::vector<Msg>& Storage() {
    return std::get<std::vector<Msg>>(storage_);
  }
  template <class Msg>
  const std::vector<Msg>& Storage() const {
    return std::get<std::vector<Msg>>(storage_);
  }
  // Adds a stream (or returns the one with this topic and type); returns its index.
  uint32_t AddStream(const std::string& topic, MsgType type) {
    for (std::size_t i = 0; i < streams.size(); ++i)
      if (streams[i].topic == topic) {
        if (streams[i].type != type)
          throw std::runtime_error("topic " + topic + " recorded with two types: " +
                                   std::string(TypeName(streams[i].type)) + " and " +
                                   std::string(TypeName(type)));
        return static_cast<uint32_t>(i);
      }
    Stream s;
    s.topic = topic;
    s.type = type;
    streams.push_back(std::move(s));
    return static_cast<uint32_t>(streams.size() - 1);
  }
  template <class Msg>
  void Add(uint32_t stream, const Msg& m) {
    auto& v = Storage<Msg>();
    if (v.size() >= std::numeric_limits<uint32_t>::max())
      throw std::runtime_error("recording too large: more than 2^32 samples of one type");
    entries_.push_back({m.stamp_ns, stream, static_cast<uint32_t>(v.size())});
    v.push_back(m);
  }
  // Drops streams with neither a sample nor a skipped row (e.g. the IMU topic of sets without
  // orientation files), then sorts by stamp, stably: ties keep the order of Add.
  void Finish() {
    std::vector<std::size_t> count(streams.size(), 0);
    for (const Entry& e : entries_) ++count[e.stream];
    std::vector<uint32_t> remap(streams.size(), 0);
    std::vector<Stream> kept;
    for (std::size_t i = 0; i < streams.size(); ++i) {
      if (count[i] == 0 && streams[i].skipped == 0) continue;
      remap[i] = static_cast<uint32_t>(kept.size());
      kept.push_back(std::move(streams[i]));
    }
    streams = std::move(kept);
    for (Entry& e : entries_) e.stream = remap[e.stream];
    std::stable_sort(entries_.begin(), entries_.end(),
                     [](const Entry& a, const Entry& b) { return a.stamp_ns < b.stamp_ns; });
  }
  const std::vector<Entry>& entries() const { return entries_; }
  int64_t first_stamp_ns() const { return entries_.empty() ? 0 : entries_.front().stamp_ns; }
  int64_t last_stamp_ns() const { return entries_.empty() ? 0 : entries_.back().stamp_ns; }
  // Samples of one stream (all of the recording).
  std::size_t CountOf(uint32_t stream) const {
    std::size_t n = 0;
    for (const Entry& e : entries_) n += e.stream == stream ? 1 : 0;
    return n;
  }
  // The message of an entry, typed.
  template <class Msg>
  const Msg& MessageOf(const Entry& e) const {
    return Storage<Msg>()[e.index];
  }

  std::vector<Stream> streams;
  recording::ReadReport report;  // every problem found while loading (file:line in the issues)
  std::string source;            // what was loaded, for logs and the summary

 private:
  std::tuple<std::vector<msg::EmgSample>, std::vector<msg::ImuSample>, std::vector<msg::RobotState>,
             std::vector<msg::ArmPosture>, std::vector<msg::Coactivation>,
             std::vector<msg::ArmStiffness>, std::vector<msg::ArmImpedance>,
             std::vector<msg::AdmittanceCommand>, std::vector<msg::Calibration>>
      storage_;
  std::vector<Entry> entries_;
};

// ---- loaders ----------------------------------------------------------------------------------
struct MyoSources {
  std::string upper_dir;       // Myo CSV set of armband 0 (upper arm); "" = none
  std::string forearm_dir;     // Myo CSV set of armband 1 (forearm); "" = none
  std::string robot_csv;       // robot-state CSV; "" = none
  std::string upper_prefix;    // file prefix of the upper-arm set in its directory ("" usual)
  std::string forearm_prefix;  // file prefix of the forearm set
};

namespace detail {

inline void DropNote(recording::ReadReport* report, const std::string& note) {
  auto& n = report->notes;
  n.erase(std::remove(n.begin(), n.end(), note), n.end());
}

}  // namespace detail

// Loads the CSV sources; throws core::InputError when a set or file cannot be opened at all
// (missing directory, no Myo file, unreadable header) or when no source is given.
inline Recording LoadMyoRecording(const MyoSources& sources,
                                  const recording::ReadOptions& options = {}) {
  if (sources.upper_dir.empty() && sources.forearm_dir.empty() && sources.robot_csv.empty())
    throw std::invalid_argument("no recording given: --myo-upper, --myo-forearm or --robot");
  Recording rec;
  const uint32_t emg_stream = rec.AddStream(msg::kTopicEmg, MsgType::kEmgSample);
  const uint32_t imu_stream = rec.AddStream(msg::kTopicImu, MsgType::kImuSample);
  struct Band {
    std::string dir, prefix;
    msg::Armband band;
  };
  const Band bands[2] = {{sources.upper_dir, sources.upper_prefix, msg::Armband::kUpperArm},
                         {sources.forearm_dir, sources.forearm_prefix, msg::Armband::kForearm}};
  for (const Band& b : bands) {
    if (b.dir.empty()) continue;
    const recording::MyoCsvPaths paths = recording::FindMyoCsvSet(b.dir, b.prefix);
    const std::string label = b.band == msg::Armband::kUpperArm ? "upper arm" : "forearm";
    // EMG on its own, so that its corrupt rows are counted for the EMG topic.
    recording::ReadReport emg_report;
    std::vector<recording::EmgRecord> emg;
    if (paths.emg.empty())
      emg_report.notes.push_back(label + " set " + b.dir + ": no EMG file");
    else
      emg = recording::ReadMyoEmgCsv(paths.emg, options, &emg_report);
    recording::MyoCsvPaths imu_paths = paths;
    imu_paths.emg.clear();
    recording::MyoCsvData imu = recording::ReadMyoCsvSet(imu_paths, options);
    detail::DropNote(&imu.report, "no EMG file in the set");
    for (std::size_t i = 0; i < emg.size(); ++i)
      rec.Add(emg_stream, ToMessage(emg[i], b.band, static_cast<uint32_t>(i)));
    for (std::size_t i = 0; i < imu.imu.size(); ++i)
      rec.Add(imu_stream, ToMessage(imu.imu[i], b.band, static_cast<uint32_t>(i)));
    rec.streams[emg_stream].skipped += emg_report.rows_skipped;
    rec.streams[imu_stream].skipped += imu.report.rows_skipped;
    if (!paths.emg.empty()) rec.streams[emg_stream].sources.push_back(paths.emg);
    for (const std::string* p : {&paths.orientation, &paths.accelerometer, &paths.gyro})
      if (!p->empty()) rec.streams[imu_stream].sources.push_back(*p);
    rec.report.Merge(emg_report);
    rec.report.Merge(imu.report);
    rec.source += (rec.source.empty() ? "" : ", ") + label + " " + b.dir;
  }
  if (!sources.robot_csv.empty()) {
    const uint32_t robot_stream = rec.AddStream(msg::kTopicRobotState, MsgType::kRobotState);
    recording::RobotStateCsvData robot = recording::ReadRobotStateCsv(sources.robot_csv, options);
    for (const auto& s : robot.states) rec.Add(robot_stream, ToMessage(s));
    rec.streams[robot_stream].skipped += robot.report.rows_skipped;
    rec.streams[robot_stream].sources.push_back(sources.robot_csv);
    rec.report.Merge(robot.report);
    rec.source += (rec.source.empty() ? "" : ", ") + std::string("robot ") + sources.robot_csv;
  }
  rec.Finish();
  return rec;
}

// Loads a rosbag2 bag directory. `topics`: DDS or ROS topic names to keep (empty = all).
// Messages whose payload does not decode as the topic's type are skipped and reported as
// "<bag dir>:<n>: field '<ROS topic>': ..." with n the 1-based position of the message in the
// bag's timestamp order. Topics of non-Tonus types are skipped with a note. Throws when the bag
// cannot be opened (runtime_error naming the file).
inline Recording LoadBagRecording(const std::string& directory,
                                  const std::vector<std::string>& topics = {}) {
  recording::BagReader reader(directory);
  Recording rec;
  rec.source = "bag " + directory;
  std::unordered_map<std::string, uint32_t> stream_of;  // ROS topic name -> stream
  std::vector<std::string> wanted;                      // ROS names
  for (const auto& t : topics) {
    std::string dds_name;
    if (t.rfind("rt/", 0) == 0)
      wanted.push_back(recording::RosTopicName(t));
    else if (!t.empty() && t[0] == '/')
      wanted.push_back(t);
    else if (TonusTopic(t, nullptr, &dds_name))  // short Tonus names: "myo/emg"
      wanted.push_back(recording::RosTopicName(dds_name));
    else
      wanted.push_back("/" + t);
  }
  for (const auto& info : reader.topics()) {
    const std::string& ros_name = info.topic.name;
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), ros_name) == wanted.end())
      continue;
    MsgType type;
    if (!MsgTypeFromName(info.topic.type, &type)) {
      rec.report.notes.push_back("bag topic " + ros_name + ": type '" + info.topic.type +
                                 "' is not a Tonus message: " + std::to_string(info.message_count) +
                                 " messages not replayed");
      continue;
    }
    if (info.topic.serialization_format != "cdr") {
      rec.report.notes.push_back(
          "bag topic " + ros_name + ": serialization format '" + info.topic.serialization_format +
          "' is not cdr: " + std::to_string(info.message_count) + " messages not replayed");
      continue;
    }
    const uint32_t s = rec.AddStream(recording::DdsTopicName(ros_name), type);
    rec.streams[s].qos = info.topic.offered_qos_profiles;
    rec.streams[s].sources.push_back(directory);
    stream_of[ros_name] = s;
  }
  reader.Open();
  recording::BagMessage m;
  std::size_t ordinal = 0;
  while (reader.Next(&m)) {
    ++ordinal;
    ++rec.report.rows_read;
    const auto it = stream_of.find(m.topic);
    if (it == stream_of.end()) continue;  // filtered out or not a Tonus type
    const uint32_t s = it->second;
    std::string why;
    const bool ok = VisitType(rec.streams[s].type, [&](auto* tag) {
      using Msg = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
      Msg out;
      if (!dds::Deserialize(m.data.data(), m.data.size(), &out, &why)) return false;
      rec.Add(s, out);
      return true;
    });
    if (ok) {
      ++rec.report.rows_kept;
      continue;
    }
    ++rec.streams[s].skipped;
    ++rec.report.rows_skipped;
    recording::RowIssue issue;
    issue.file = directory;
    issue.line = ordinal;
    issue.field = m.topic;
    issue.problem = "message of " + std::to_string(m.data.size()) + " bytes does not decode as " +
                    std::string(TypeName(rec.streams[s].type)) + ": " + why;
    if (rec.report.issues.size() < 1000)
      rec.report.issues.push_back(issue);
    else
      ++rec.report.issues_dropped;
  }
  rec.Finish();
  return rec;
}

}  // namespace tonus::replay
