#pragma once
// tonus-record's node: subscribes the Tonus topics and writes every taken sample into a rosbag2
// bag (recording/bag.hpp) with the CDR bytes the dds Recorder tap serialises (spec §5).
// Bag message timestamp = the sample's stamp_ns (sensor time), so a replay of the bag
// reproduces the stamps; topic metadata: ROS 2 name and type, and the offered QoS string of the
// profile the topic was recorded with (OfferedQosOf).

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "dds/transport.hpp"
#include "recording/bag.hpp"
#include "replay/bag_io.hpp"
#include "services/common/service.hpp"

namespace tonus::replay {

struct RecordConfig {
  std::string output;                 // bag directory; must not exist or be empty
  std::vector<std::string> topics;    // DDS, ROS or short names ("myo/emg"); empty = every topic
  double duration_s = 0.0;            // s of wall-clock time to record; 0 = until SIGINT/SIGTERM
  std::size_t queue_capacity = 4096;  // per-topic subscriber queue [samples]
  recording::BagWriterOptions bag;

  bool IsValid(std::string* why) const;
};

// dds::Recorder writing into a BagWriter. Thread-safe (one mutex); never throws: errors are
// counted and the first kept.
class BagRecorder final : public dds::Recorder {
 public:
  explicit BagRecorder(recording::BagWriter* writer) : writer_(writer) {}
  void Record(const dds::RecordedSample& sample) noexcept override;

  struct TopicCount {
    std::string topic;  // DDS name
    uint64_t recorded = 0;
  };
  std::vector<TopicCount> counts() const;
  uint64_t errors() const;
  std::string first_error() const;

 private:
  mutable std::mutex mutex_;
  recording::BagWriter* writer_;
  std::unordered_map<std::string, std::size_t> index_;  // DDS topic -> counts_/ids_ index
  std::vector<TopicCount> counts_;
  std::vector<int64_t> ids_;
  uint64_t errors_ = 0;
  std::string first_error_;
};

struct RecordSummary {
  std::string output;
  struct Topic {
    std::string topic;
    std::string profile;
    uint64_t recorded = 0;  // messages in the bag
    uint64_t dropped = 0;   // samples our queue dropped (not lossless)
  };
  std::vector<Topic> topics;
  uint64_t recorded = 0;
  uint64_t write_errors = 0;
  std::string first_error;
  double wall_s = 0.0;
};

class RecordNode {
 public:
  // Creates the bag (throws naming the directory), then one subscriber per selected topic with
  // the options of `endpoint` (profile "" = the live profile of each topic, or
  // tonus_replay_lossless with backpressure). Throws on an unknown topic name.
  RecordNode(const RecordConfig& config, dds::Transport& transport,
             const dds::EndpointOptions& endpoint);
  ~RecordNode();

  // Drains every subscriber into the bag; returns the samples taken. Worker thread.
  std::size_t ProcessPending();
  // Until shutdown (or duration_s): wait on activity, drain. Then a final drain and Close().
  // Returns 0, or 3 when writing the bag failed. Never throws.
  int Run(service::ShutdownFlag shutdown);
  // Commits and writes metadata.yaml. Idempotent; throws on I/O errors.
  void Close();
  RecordSummary summary() const;

  class TopicSubscriber;

 private:
  RecordConfig config_;
  dds::Transport& transport_;
  std::unique_ptr<recording::BagWriter> writer_;
  std::unique_ptr<BagRecorder> recorder_;
  std::vector<std::unique_ptr<TopicSubscriber>> subscribers_;
  double wall_s_ = 0.0;
};

// Summary as text, one line per topic.
std::string RecordSummaryToText(const RecordSummary& summary);

}  // namespace tonus::replay
