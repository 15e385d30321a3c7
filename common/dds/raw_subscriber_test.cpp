// Raw readers (dds/raw_subscriber.hpp): what a typed writer of another participant sends
// arrives byte for byte as dds::Serialize gives it (encapsulation header included), on every
// wire type; a typed and a raw support of one type name in one participant are refused.
#include "dds/raw_subscriber.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <thread>

#include "dds/cdr.hpp"
#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"
#include "dds/test_messages.hpp"

namespace tonus::dds {
namespace {

const std::string kProfiles = std::string(TONUS_SOURCE_DIR) + "/deploy/qos/tonus_profiles.xml";

DdsConfig Config() {
  DdsConfig c;
  c.domain_id = TestDomain(0);
  c.profiles_xml = kProfiles;
  c.participant_profile = kParticipantShm;
  return c;
}

TEST(RawSubscriber, CapacityHoldsEveryType) {
#define TONUS_CHECK_SIZE(T) EXPECT_LE(MaxSerializedSize<msg::T>(), RawSample::kCapacity) << #T;
  TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_CHECK_SIZE)
#undef TONUS_CHECK_SIZE
}

template <class Msg>
void ExpectRawBytes(FastDdsTransport& typed, FastDdsTransport& raw, uint32_t stream,
                    std::mt19937_64& rng) {
  auto queue = std::make_shared<RawQueue>(64);
  RawEndpointOptions o;
  o.topic = std::string(msg::MessageTraits<Msg>::kTopic);
  o.dds_type = std::string(msg::MessageTraits<Msg>::kDdsType);
  o.profile = DefaultProfile<Msg>();
  o.stream = stream;
  auto sub = raw.CreateRawSubscriber(o, queue);
  auto pub = typed.CreatePublisher<Msg>();
  for (int i = 0; i < 300 && (pub->matched() < 1 || sub->matched_writers() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(sub->matched_writers(), 1) << o.topic;
  Msg in;
  testing_msgs::Randomize(&in, rng);
  RawSample got;
  bool have = false;
  // Best-effort profiles may lose the first sample during matching: resend until one arrives.
  for (int attempt = 0; attempt < 50 && !have; ++attempt) {
    ASSERT_TRUE(pub->Publish(in));
    have = queue->WaitPop(&got, std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(have) << o.topic;
  const std::vector<uint8_t> expected = Serialize(in);
  ASSERT_EQ(got.size, expected.size()) << o.topic;
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), got.bytes.begin())) << o.topic;
  EXPECT_EQ(got.stream, stream);
  EXPECT_GT(got.arrival_steady_ns, 0);
  Msg back;
  std::string why;
  ASSERT_TRUE(Deserialize(got.bytes.data(), got.size, &back, &why)) << why;
  EXPECT_TRUE(back == in) << o.topic;
}

TEST(RawSubscriber, EveryTypeArrivesAsSerialized) {
  FastDdsTransport typed(Config());
  FastDdsTransport raw(Config());
  std::mt19937_64 rng(12345);
  uint32_t stream = 0;
#define TONUS_RAW(T) ExpectRawBytes<msg::T>(typed, raw, ++stream, rng);
  TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_RAW)
#undef TONUS_RAW
}

// A raw reader is in its transport's cell like a typed one (tonus-viz --cell): it matches the
// cell's typed writer, not the default name it was given.
TEST(RawSubscriber, ReadsTheCellOfItsTransport) {
  DdsConfig c = Config();
  c.cell = "cell_a";
  FastDdsTransport typed(c);
  FastDdsTransport raw(c);
  RawEndpointOptions o;
  o.topic = std::string(msg::kTopicStiffness);
  o.dds_type = std::string(msg::MessageTraits<msg::ArmStiffness>::kDdsType);
  o.profile = kProfileEstimate;
  EXPECT_EQ(raw.CreateRawSubscriber(o, std::make_shared<RawQueue>(4))->topic(),
            "rt/cell_a/tonus/arm/stiffness");
  std::mt19937_64 rng(777);
  ExpectRawBytes<msg::ArmStiffness>(typed, raw, 1, rng);
}

TEST(RawSubscriber, TypedAndRawOfOneTypeInOneParticipantAreRefused) {
  FastDdsTransport t(Config());
  auto pub = t.CreatePublisher<msg::ArmStiffness>();
  RawEndpointOptions o;
  o.topic = "rt/tonus/arm/stiffness";
  o.dds_type = std::string(msg::MessageTraits<msg::ArmStiffness>::kDdsType);
  o.profile = kProfileEstimate;
  EXPECT_THROW(t.CreateRawSubscriber(o, std::make_shared<RawQueue>(4)), std::runtime_error);
}

}  // namespace
}  // namespace tonus::dds
