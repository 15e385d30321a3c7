#include "services/viz/protocol.hpp"

#include <nlohmann/json.hpp>

#include "messages/topics.hpp"
#include "services/viz/assets.hpp"
#include "services/viz/schemas.hpp"

namespace tonus::viz_service {

using nlohmann::json;

const Channel* ChannelTable::Find(uint32_t id) const {
  for (const auto& c : channels)
    if (c.id == id) return &c;
  return nullptr;
}

uint32_t ChannelTable::IdOfTopic(std::string_view topic) const {
  for (const auto& c : channels)
    if (c.topic == topic) return c.id;
  return 0;
}

std::string RosTopicName(std::string_view dds_topic) {
  if (dds_topic.substr(0, 3) == "rt/") return std::string(dds_topic.substr(2));
  return std::string(dds_topic);
}

ChannelTable MakeChannelTable() {
  ChannelTable t;
  uint32_t id = 0;
  auto add = [&t, &id](std::string topic, std::string encoding, std::string schema_name,
                       std::string schema, std::string schema_encoding, std::string dds_topic,
                       std::string dds_type) {
    t.channels.push_back(Channel{++id, std::move(topic), std::move(encoding),
                                 std::move(schema_name), std::move(schema),
                                 std::move(schema_encoding)});
    t.dds_topics.push_back(std::move(dds_topic));
    t.dds_types.push_back(std::move(dds_type));
    return id;
  };
#define TONUS_VIZ_CHANNEL(T)                                                         \
  {                                                                                  \
    using Traits = msg::MessageTraits<msg::T>;                                       \
    add(RosTopicName(Traits::kTopic), "cdr", std::string(Traits::kRosType),          \
        std::string(EmbeddedFile(#T ".idl")), "omgidl", std::string(Traits::kTopic), \
        std::string(Traits::kDdsType));                                              \
  }
  TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_VIZ_CHANNEL)
#undef TONUS_VIZ_CHANNEL
  t.scene = add("/tonus/viz/scene", "json", "foxglove.SceneUpdate", SceneUpdateSchema(),
                "jsonschema", "", "");
  t.transforms = add("/tonus/viz/tf", "json", "foxglove.FrameTransforms", FrameTransformsSchema(),
                     "jsonschema", "", "");
  t.log = add("/tonus/viz/log", "json", "foxglove.Log", LogSchema(), "jsonschema", "", "");
  t.dashboard = add("/tonus/viz/dashboard", "json", "tonus.viz.Dashboard", DashboardSchema(),
                    "jsonschema", "", "");
  return t;
}

std::string ServerInfoJson(const std::string& name, const std::string& session_id) {
  json j = {{"op", "serverInfo"},
            {"name", name},
            {"capabilities", json::array()},
            {"supportedEncodings", json::array()},
            {"metadata", json::object()},
            {"sessionId", session_id}};
  return j.dump();
}

std::string AdvertiseJson(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string StatusJson(int level, const std::string& message) {
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

ClientMessage ParseClientMessage(std::string_view text) {
  ClientMessage m;
  const json j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
    m.error = "not a JSON object with a string \"op\"";
    return m;
  }
  m.op_name = j["op"].get<std::string>();
  auto u32 = [](const json& v, uint32_t* out) {
    if (!v.is_number_unsigned() || v.get<uint64_t>() > 0xffffffffu) return false;
    *out = v.get<uint32_t>();
    return true;
  };
  if (m.op_name == "subscribe") {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
      m.error = "subscribe without a \"subscriptions\" array";
      return m;
    }
    for (const auto& s : j["subscriptions"]) {
      uint32_t sid = 0, cid = 0;
      if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !u32(s["id"], &sid) ||
          !u32(s["channelId"], &cid)) {
        m.error = "subscription entry is not {\"id\": u32, \"channelId\": u32}: " + s.dump();
        return m;
      }
      m.subscriptions.emplace_back(sid, cid);
    }
    m.op = ClientMessage::Op::kSubscribe;
  } else if (m.op_name == "unsubscribe") {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
      m.error = "unsubscribe without a \"subscriptionIds\" array";
      return m;
    }
    for (const auto& s : j["subscriptionIds"]) {
      uint32_t sid = 0;
      if (!u32(s, &sid)) {
        m.error = "subscription id is not a u32: " + s.dump();
        return m;
      }
      m.unsubscriptions.push_back(sid);
    }
    m.op = ClientMessage::Op::kUnsubscribe;
  } else {
    m.op = ClientMessage::Op::kOther;
  }
  return m;
}

std::string MessageDataFrame(uint32_t subscription_id, uint64_t receive_time_ns,
                             std::string_view payload) {
  std::string f(kMessageDataHeader + payload.size(), '\0');
  f[0] = 0x01;
  for (int i = 0; i < 4; ++i)
    f[static_cast<std::size_t>(1 + i)] = static_cast<char>((subscription_id >> (8 * i)) & 0xffu);
  for (int i = 0; i < 8; ++i)
    f[static_cast<std::size_t>(5 + i)] = static_cast<char>((receive_time_ns >> (8 * i)) & 0xffu);
  f.replace(kMessageDataHeader, payload.size(), payload);
  return f;
}

}  // namespace tonus::viz_service
