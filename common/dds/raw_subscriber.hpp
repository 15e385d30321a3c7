#pragma once
// Serialized samples of any Tonus topic, as they arrived (for bridges such as tonus-viz, which
// forward the payload without decoding and re-encoding it). A raw reader registers a bytes-only
// type under the topic's DDS type name, so it matches the typed writers of other processes;
// what it keeps is the CDR payload with its 4-byte encapsulation header (what rosbag2 stores and
// what Foxglove's "cdr" message encoding expects). No Fast DDS header here.
//
// A process that also has TYPED endpoints of the same type must create its raw readers on
// another FastDdsTransport: one participant registers a type name once, with one type support.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "dds/bounded_queue.hpp"

namespace tonus::dds {

struct RawSample {
  // Bytes kept per sample: above every Tonus type's MaxSerializedSize (dds_raw test checks).
  static constexpr std::size_t kCapacity = 1024;
  uint32_t stream = 0;            // the caller's id of the topic (RawEndpointOptions::stream)
  uint32_t size = 0;              // bytes used in `bytes`, encapsulation header included
  int64_t arrival_steady_ns = 0;  // ns, std::chrono::steady_clock when the listener took it
  int64_t arrival_system_ns = 0;  // ns since the Unix epoch (system clock), same instant
  std::array<uint8_t, kCapacity> bytes{};
};

struct RawEndpointOptions {
  std::string topic;     // DDS topic, e.g. "rt/tonus/arm/stiffness"
  std::string dds_type;  // registered type name, e.g. "tonus::msg::dds_::ArmStiffness_"
  std::string profile;   // QoS profile name (data_reader profile in the XML)
  uint32_t stream = 0;   // copied into every RawSample of this reader
  // Counted in TransportState::readers_awaiting_writer until a writer matched (what the
  // services' --ready-file waits for): for topics whose writers run before any data flows.
  bool wait_for_writer = false;
};

// One raw reader. Its listener copies each sample into the shared queue given at creation
// (drop-oldest or drop-newest as that queue says: never back-pressure, so a slow consumer of
// raw samples never paces the writers) and never blocks beyond the queue's short lock.
class RawSubscriber {
 public:
  virtual ~RawSubscriber() = default;
  const std::string& topic() const { return topic_; }
  int32_t matched_writers() const { return matched_.load(); }
  uint64_t received() const { return received_.load(); }  // samples queued (dropped included)
  uint64_t dropped() const { return dropped_.load(); }    // samples the full queue dropped
  uint64_t oversize() const { return oversize_.load(); }  // samples above kCapacity (skipped)

 protected:
  explicit RawSubscriber(std::string topic) : topic_(std::move(topic)) {}
  std::atomic<int32_t> matched_{0};
  std::atomic<uint64_t> received_{0}, dropped_{0}, oversize_{0};

 private:
  std::string topic_;
};

using RawQueue = BoundedQueue<RawSample>;

}  // namespace tonus::dds
