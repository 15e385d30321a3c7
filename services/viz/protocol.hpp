#pragma once
// The Foxglove WebSocket protocol (subprotocol "foxglove.websocket.v1"), the server side that
// tonus-viz needs, from the public specification: JSON text messages serverInfo, advertise and
// status from the server, subscribe / unsubscribe from the client, and binary "message data"
// frames (opcode 0x01, subscription id uint32 LE, receive timestamp uint64 LE ns, payload).
// Pure: strings in, strings out; the WebSocket itself is services/viz/server.*.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tonus::viz_service {

inline constexpr char kSubprotocol[] = "foxglove.websocket.v1";

// One advertised channel.
struct Channel {
  uint32_t id = 0;
  std::string topic;            // e.g. "/tonus/arm/stiffness" (ROS 2 name, no "rt" prefix)
  std::string encoding;         // "cdr" (Tonus topics) or "json" (derived channels)
  std::string schema_name;      // "tonus/msg/ArmStiffness", "foxglove.SceneUpdate"
  std::string schema;           // the IDL text, or a JSON Schema
  std::string schema_encoding;  // "omgidl" or "jsonschema"
};

// Every Tonus wire topic as a cdr channel (ids 1..N in the order of TONUS_MSG_FOR_EACH_WIRE_TYPE,
// schema = the embedded idl/<Name>.idl), then the derived JSON channels.
struct ChannelTable {
  std::vector<Channel> channels;
  // dds topic ("rt/tonus/arm/stiffness") of channel i (empty for derived channels), and its
  // DDS type name; same indexing as `channels`.
  std::vector<std::string> dds_topics, dds_types;
  uint32_t scene = 0, transforms = 0, log = 0, dashboard = 0;  // ids of the derived channels
  const Channel* Find(uint32_t id) const;
  uint32_t IdOfTopic(std::string_view topic) const;  // 0 when none
};
ChannelTable MakeChannelTable();

// "/tonus/arm/stiffness" from "rt/tonus/arm/stiffness" (ROS 2's mapping, reversed).
std::string RosTopicName(std::string_view dds_topic);

std::string ServerInfoJson(const std::string& name, const std::string& session_id);
std::string AdvertiseJson(const std::vector<Channel>& channels);
// level 0 info, 1 warning, 2 error.
std::string StatusJson(int level, const std::string& message);

// A client's text message, as far as tonus-viz acts on it.
struct ClientMessage {
  enum class Op { kSubscribe, kUnsubscribe, kOther, kInvalid } op = Op::kInvalid;
  std::vector<std::pair<uint32_t, uint32_t>> subscriptions;  // (subscription id, channel id)
  std::vector<uint32_t> unsubscriptions;                     // subscription ids
  std::string op_name;                                       // as sent (for kOther)
  std::string error;                                         // why kInvalid
};
ClientMessage ParseClientMessage(std::string_view text);

// The binary message-data frame: 0x01, subscription id (u32 LE), receive time (u64 LE, ns since
// the Unix epoch), then the payload as it is.
std::string MessageDataFrame(uint32_t subscription_id, uint64_t receive_time_ns,
                             std::string_view payload);
inline constexpr std::size_t kMessageDataHeader = 1 + 4 + 8;

}  // namespace tonus::viz_service
