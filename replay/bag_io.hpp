#pragma once
// rosbag2 helpers shared by tonus-record, tonus-replay's tests and `tonus bag convert`
// (header-only: the `tonus` tool links only the common libraries).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dds/cdr.hpp"
#include "dds/transport.hpp"
#include "recording/bag.hpp"
#include "replay/recording_source.hpp"

namespace tonus::replay {

// rosbag2 QoS of a Tonus QoS profile (deploy/qos/tonus_profiles.xml, docs/dds.md), as the
// publishers of the topic offer it. Unknown names give QosProfile::Reliable().
inline recording::QosProfile OfferedQosOf(std::string_view profile) {
  using recording::QosProfile;
  constexpr int64_t kMs = 1'000'000;  // ns
  if (profile == dds::kProfileSensorEmg) return QosProfile::Sensor(32, 50 * kMs);
  if (profile == dds::kProfileSensorImu) return QosProfile::Sensor(8, 100 * kMs);
  if (profile == dds::kProfileSensorRobot) return QosProfile::Sensor(8, 50 * kMs);
  if (profile == dds::kProfileEstimate) {  // deadline 200 ms, lease 1 s
    QosProfile q = QosProfile::Reliable(10);
    q.deadline_ns = 200 * kMs;
    q.liveliness_lease_duration_ns = 1000 * kMs;
    return q;
  }
  if (profile == dds::kProfileCommand) {  // deadline 100 ms, lease 500 ms
    QosProfile q = QosProfile::Reliable(10);
    q.deadline_ns = 100 * kMs;
    q.liveliness_lease_duration_ns = 500 * kMs;
    return q;
  }
  if (profile == dds::kProfileCalibration) return QosProfile::Latched();
  if (profile == dds::kProfileReplayLossless) {  // reliable keep all (max 4096 samples)
    QosProfile q = QosProfile::Reliable(4096);
    q.history = recording::QosHistory::kKeepAll;
    return q;
  }
  return QosProfile::Reliable();
}

// The live QoS profile name of a message type.
inline const char* LiveProfileOf(MsgType type) {
  return VisitType(type, [](auto* tag) {
    using Msg = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
    return dds::DefaultProfile<Msg>();
  });
}

// Writes every sample of `rec` (stamp order) into `writer`: CDR payloads (dds::Serialize, what
// the DDS layer puts on the wire), bag timestamp = stamp_ns, topic QoS = the live profile of the
// type. Returns the messages written per stream.
inline std::vector<uint64_t> WriteRecordingToBag(const Recording& rec,
                                                 recording::BagWriter* writer) {
  std::vector<int64_t> ids;
  for (const Stream& s : rec.streams) {
    recording::BagTopic t;
    t.name = recording::RosTopicName(s.topic);
    t.type = std::string(VisitType(s.type, [](auto* tag) {
      using Msg = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
      return msg::MessageTraits<Msg>::kRosType;
    }));
    t.offered_qos_profiles =
        s.qos.empty() ? recording::SerializeOfferedQos({OfferedQosOf(LiveProfileOf(s.type))})
                      : s.qos;
    ids.push_back(writer->AddTopic(t));
  }
  std::vector<uint64_t> counts(rec.streams.size(), 0);
  std::vector<uint8_t> buffer;
  for (const Entry& e : rec.entries()) {
    VisitType(rec.streams[e.stream].type, [&](auto* tag) {
      using Msg = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
      buffer.resize(dds::MaxSerializedSize<Msg>());
      const std::size_t n = dds::SerializeInto(rec.MessageOf<Msg>(e), buffer.data(), buffer.size());
      if (n == 0)
        throw std::runtime_error("cannot serialise a " +
                                 std::string(TypeName(rec.streams[e.stream].type)));
      writer->Write(ids[e.stream], e.stamp_ns, buffer.data(), n);
    });
    ++counts[e.stream];
  }
  return counts;
}

}  // namespace tonus::replay
