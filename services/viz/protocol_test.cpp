#include "services/viz/protocol.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "messages/topics.hpp"
#include "services/viz/assets.hpp"

namespace tonus::viz_service {
namespace {

using nlohmann::json;

TEST(VizProtocol, EveryWireTopicIsACdrChannelWithItsOwnIdl) {
  const ChannelTable t = MakeChannelTable();
  std::size_t cdr = 0;
#define TONUS_EXPECT_CHANNEL(T)                                                 \
  {                                                                             \
    using Traits = msg::MessageTraits<msg::T>;                                  \
    const uint32_t id = t.IdOfTopic(RosTopicName(Traits::kTopic));              \
    ASSERT_NE(id, 0u) << #T;                                                    \
    const Channel& c = *t.Find(id);                                             \
    EXPECT_EQ(c.encoding, "cdr");                                               \
    EXPECT_EQ(c.schema_encoding, "omgidl");                                     \
    EXPECT_EQ(c.schema_name, Traits::kRosType);                                 \
    EXPECT_NE(c.schema.find("struct " #T " {"), std::string::npos) << c.schema; \
    EXPECT_NE(c.schema.find("module msg"), std::string::npos);                  \
    EXPECT_EQ(t.dds_topics[id - 1], Traits::kTopic);                            \
    ++cdr;                                                                      \
  }
  TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_EXPECT_CHANNEL)
#undef TONUS_EXPECT_CHANNEL
  EXPECT_EQ(cdr, 11u);
  EXPECT_EQ(t.Find(t.IdOfTopic("/tonus/arm/stiffness"))->schema_name, "tonus/msg/ArmStiffness");
  EXPECT_EQ(t.Find(t.scene)->topic, "/tonus/viz/scene");
  EXPECT_EQ(t.Find(t.scene)->schema_name, "foxglove.SceneUpdate");
  EXPECT_EQ(t.Find(t.scene)->encoding, "json");
  EXPECT_EQ(t.Find(t.transforms)->schema_name, "foxglove.FrameTransforms");
  EXPECT_EQ(t.Find(t.log)->schema_name, "foxglove.Log");
  EXPECT_TRUE(json::parse(t.Find(t.scene)->schema).is_object());
}

TEST(VizProtocol, AdvertiseListsEveryChannel) {
  const ChannelTable t = MakeChannelTable();
  const json a = json::parse(AdvertiseJson(t.channels));
  EXPECT_EQ(a["op"], "advertise");
  ASSERT_EQ(a["channels"].size(), t.channels.size());
  EXPECT_EQ(a["channels"][5]["topic"], t.channels[5].topic);
  EXPECT_EQ(a["channels"][5]["schemaEncoding"], "omgidl");
  const json info = json::parse(ServerInfoJson("tonus-viz", "s1"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_TRUE(info["capabilities"].is_array());
}

TEST(VizProtocol, ParsesSubscribeAndUnsubscribe) {
  ClientMessage m = ParseClientMessage(
      R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":3},{"id":8,"channelId":12}]})");
  ASSERT_EQ(m.op, ClientMessage::Op::kSubscribe) << m.error;
  ASSERT_EQ(m.subscriptions.size(), 2u);
  EXPECT_EQ(m.subscriptions[1], std::make_pair(8u, 12u));
  m = ParseClientMessage(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  ASSERT_EQ(m.op, ClientMessage::Op::kUnsubscribe);
  EXPECT_EQ(m.unsubscriptions, std::vector<uint32_t>{7});
  EXPECT_EQ(ParseClientMessage(R"({"op":"advertise","channels":[]})").op,
            ClientMessage::Op::kOther);
  EXPECT_EQ(ParseClientMessage("not json").op, ClientMessage::Op::kInvalid);
  EXPECT_EQ(
      ParseClientMessage(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":3}]})").op,
      ClientMessage::Op::kInvalid);
}

TEST(VizProtocol, MessageDataFrameLayout) {
  const std::string payload("\x00\x01\x00\x00\xab", 5);
  const std::string f = MessageDataFrame(0x04030201u, 0x0c0b0a0908070605ull, payload);
  ASSERT_EQ(f.size(), 13u + 5u);
  const std::string expected_header("\x01\x01\x02\x03\x04\x05\x06\x07\x08\x09\x0a\x0b\x0c", 13);
  EXPECT_EQ(f.substr(0, 13), expected_header);
  EXPECT_EQ(f.substr(13), payload);
}

TEST(VizAssets, PageAndScriptAreEmbedded) {
  EXPECT_NE(EmbeddedFile("index.html").find("dashboard.js"), std::string_view::npos);
  EXPECT_NE(EmbeddedFile("dashboard.js").find("foxglove.websocket.v1"), std::string_view::npos);
  EXPECT_TRUE(EmbeddedFile("nothing.txt").empty());
}

}  // namespace
}  // namespace tonus::viz_service
