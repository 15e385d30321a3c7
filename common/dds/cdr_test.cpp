// CDR round trip of every message, golden bytes computed by hand, and the plain <-> generated
// conversion seeing every field.
#include "dds/cdr.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "dds/test_messages.hpp"
#include "messages/topics.hpp"

namespace tonus::dds {
namespace {

template <class Msg>
void ExpectRoundTrip(std::mt19937_64& rng) {
  for (int trial = 0; trial < 20; ++trial) {
    Msg in;
    testing_msgs::Randomize(&in, rng);
    const std::vector<uint8_t> bytes = Serialize(in);
    ASSERT_GT(bytes.size(), 4u) << msg::MessageTraits<Msg>::kName;
    ASSERT_LE(bytes.size(), MaxSerializedSize<Msg>());
    EXPECT_EQ(bytes[0], 0x00);
    EXPECT_EQ(bytes[1], 0x01);  // CDR_LE
    EXPECT_EQ(bytes[2], 0x00);
    EXPECT_EQ(bytes[3], 0x00);
    Msg out;
    std::string why;
    ASSERT_TRUE(Deserialize(bytes.data(), bytes.size(), &out, &why)) << why;
    EXPECT_TRUE(in == out) << msg::MessageTraits<Msg>::kName << " trial " << trial;
    // Same message, same bytes (padding is zeroed).
    EXPECT_EQ(Serialize(out), bytes);
    // Every field is converted: a default message differs from a random one somewhere.
    EXPECT_FALSE(Msg() == out);
  }
}

TEST(Cdr, RoundTripEveryMessage) {
  std::mt19937_64 rng(12345);
#define TONUS_RT(T) ExpectRoundTrip<msg::T>(rng);
  TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_RT)
#undef TONUS_RT
}

// Changing any single field changes the bytes: no field is silently dropped by the conversion.
TEST(Cdr, EveryStiffnessFieldReachesTheWire) {
  msg::ArmStiffness base;
  const auto ref = Serialize(base);
  auto differs = [&](auto mutate) {
    msg::ArmStiffness m = base;
    mutate(m);
    return Serialize(m) != ref;
  };
  EXPECT_TRUE(differs([](auto& m) { m.stamp_ns = 1; }));
  EXPECT_TRUE(differs([](auto& m) { m.source_stamp_ns = 1; }));
  EXPECT_TRUE(differs([](auto& m) { m.k[8] = 1; }));
  EXPECT_TRUE(differs([](auto& m) { m.has_6x6 = true; }));
  EXPECT_TRUE(differs([](auto& m) { m.k6[35] = 1; }));
  EXPECT_TRUE(differs([](auto& m) { m.c = 2; }));
  EXPECT_TRUE(differs([](auto& m) { m.p = 2; }));
  EXPECT_TRUE(differs([](auto& m) { m.manipulability = 2; }));
  EXPECT_TRUE(differs([](auto& m) { m.method = 1; }));
  EXPECT_TRUE(differs([](auto& m) { m.valid = true; }));
  EXPECT_TRUE(differs([](auto& m) { m.degraded = true; }));
}

// The status type's layout, by hand from idl/ProcessStatus.idl: two int64 (0..15), string<31>
// "ab" as length 3 + 'a' 'b' NUL (16..22), pid uint32 at 24, seq at 28, uptime double at 32,
// exiting at 40, exit_code int32 at 44, eight uint64 counters at 48..111, four int64 node counts
// at 112..143: 144 bytes after the 4-byte header.
TEST(Cdr, GoldenLayoutProcessStatus) {
  msg::ProcessStatus m;
  m.process.Set("ab");
  m.pid = 0x01020304;
  m.exit_code = 3;
  m.published = 0x1122334455667788ULL;
  m.failures = -2;
  const std::vector<uint8_t> b = Serialize(m);
  ASSERT_EQ(b.size(), 4u + 144u);
  auto at = [&](std::size_t offset) { return b[4 + offset]; };
  EXPECT_EQ(at(16), 3);  // string length with the NUL
  EXPECT_EQ(at(20), 'a');
  EXPECT_EQ(at(22), 0);
  EXPECT_EQ(at(24), 0x04);  // pid, little endian
  EXPECT_EQ(at(27), 0x01);
  EXPECT_EQ(at(44), 3);     // exit_code
  EXPECT_EQ(at(48), 0x88);  // published
  EXPECT_EQ(at(55), 0x11);
  EXPECT_EQ(at(136), 0xFE);  // failures = -2
  EXPECT_EQ(at(143), 0xFF);
  EXPECT_EQ(std::string(msg::MessageTraits<msg::ProcessStatus>::kDdsType),
            "tonus::msg::dds_::ProcessStatus_");
  EXPECT_EQ(std::string(msg::MessageTraits<msg::ProcessStatus>::kTopic), "rt/tonus/status");
}

// XCDR1, little endian, encapsulation 0x0001; alignment relative to the end of the 4-byte
// header; laid out by hand from the IDL.
TEST(Cdr, GoldenBytesEmgSample) {
  msg::EmgSample m;
  m.stamp_ns = 0x0102030405060708;
  m.source_stamp_ns = -2;
  m.armband = 1;
  m.seq = 0x0A0B0C0D;
  m.emg = {-128, -1, 0, 1, 2, 3, 4, 127};
  const std::vector<uint8_t> expected = {
      0x00, 0x01, 0x00, 0x00,                          // encapsulation CDR_LE, options 0
      0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01,  // stamp_ns (int64 at 0)
      0xFE, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,  // source_stamp_ns = -2 (int64 at 8)
      0x01,                                            // armband (uint8 at 16)
      0x00, 0x00, 0x00,                                // padding to 4
      0x0D, 0x0C, 0x0B, 0x0A,                          // seq (uint32 at 20)
      0x80, 0xFF, 0x00, 0x01, 0x02, 0x03, 0x04, 0x7F,  // emg int8[8] at 24
  };
  EXPECT_EQ(Serialize(m), expected);
  msg::EmgSample back;
  std::string why;
  ASSERT_TRUE(Deserialize(expected.data(), expected.size(), &back, &why)) << why;
  EXPECT_EQ(back, m);
}

// A bounded string: uint32 length including the NUL, the characters, the NUL; the next double
// realigned to 8.
TEST(Cdr, GoldenLayoutOfBoundedString) {
  msg::AdmittanceCommand m;
  m.mode = 1;
  m.reason.Set("ok");
  m.stability_margin = 1.5;
  m.passivity_margin = -0.25;
  const auto b = Serialize(m);
  // 16 (stamps) + 27 doubles = 232: mode; 236: length; 240: "ok\0"; 248, 256: the margins;
  // 264: the 27 doubles of the robot-frame matrices (appended, issue 12).
  ASSERT_EQ(b.size(), 4u + 264u + 216u);
  const uint8_t* body = b.data() + 4;
  EXPECT_EQ(body[232], 1);
  uint32_t len = 0;
  std::memcpy(&len, body + 236, 4);
  EXPECT_EQ(len, 3u);
  EXPECT_EQ(body[240], 'o');
  EXPECT_EQ(body[241], 'k');
  EXPECT_EQ(body[242], 0);
  double s = 0, p = 0;
  std::memcpy(&s, body + 248, 8);
  std::memcpy(&p, body + 256, 8);
  EXPECT_EQ(s, 1.5);
  EXPECT_EQ(p, -0.25);
}

TEST(Cdr, RejectsMalformedInput) {
  msg::ArmStiffness m;
  auto b = Serialize(m);
  msg::ArmStiffness out;
  std::string why;
  EXPECT_FALSE(Deserialize(b.data(), 3, &out, &why));
  EXPECT_NE(why.find("3 bytes"), std::string::npos) << why;
  EXPECT_FALSE(Deserialize(b.data(), b.size() - 10, &out, &why));
  EXPECT_NE(why.find("malformed"), std::string::npos) << why;
  b[1] = 0x07;  // PL_CDR2 etc. are not ours
  EXPECT_FALSE(Deserialize(b.data(), b.size(), &out, &why));
  EXPECT_NE(why.find("XCDR1"), std::string::npos) << why;
}

TEST(Cdr, BigEndianInputIsRead) {
  // Another vendor on a big-endian host would send CDR_BE (0x0000): the reader must swap.
  const std::vector<uint8_t> be = {
      0x00, 0x00, 0x00, 0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08,
      0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE, 0x00, 0x00, 0x00, 0x00,
      0x0A, 0x0B, 0x0C, 0x0D, 0x80, 0xFF, 0x00, 0x01, 0x02, 0x03, 0x04, 0x7F,
  };
  msg::EmgSample m;
  std::string why;
  ASSERT_TRUE(Deserialize(be.data(), be.size(), &m, &why)) << why;
  EXPECT_EQ(m.stamp_ns, 0x0102030405060708);
  EXPECT_EQ(m.source_stamp_ns, -2);
  EXPECT_EQ(m.seq, 0x0A0B0C0Du);
  EXPECT_EQ(m.emg[7], 127);
}

}  // namespace
}  // namespace tonus::dds
