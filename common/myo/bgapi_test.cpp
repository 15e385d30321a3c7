// BGAPI framing and messages on frames written by hand from the protocol definition (header:
// type|technology|length-high, length-low, class, id; little-endian fields), garbage and
// truncated frames included.
#include "myo/bgapi.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "myo/gatt.hpp"

namespace tonus::bgapi {
namespace {

std::vector<Frame> ParseAll(Direction d, const std::vector<uint8_t>& bytes, ParserStats* stats,
                            std::size_t chunk = 1) {
  FrameParser p(d);
  std::vector<Frame> out;
  for (std::size_t i = 0; i < bytes.size(); i += chunk)
    p.Feed(bytes.data() + i, std::min(chunk, bytes.size() - i),
           [&](const Frame& f) { out.push_back(f); });
  if (stats != nullptr) *stats = p.stats();
  return out;
}

// attclient_attribute_value, connection 0, handle 0x002b, notify, 16 bytes of EMG.
const std::vector<uint8_t> kEmgValue = {0x80, 0x15, 0x04, 0x05, 0x00, 0x2b, 0x00, 0x01, 0x10,
                                        0x00, 0x01, 0x7f, 0x80, 0xff, 0xfe, 0x10, 0xf0, 0x05,
                                        0xfb, 0x00, 0x00, 0x81, 0x7e, 0x02, 0x03};
// connection_disconnected, connection 1, reason 0x0208 (supervision timeout).
const std::vector<uint8_t> kDisconnected = {0x80, 0x03, 0x03, 0x04, 0x01, 0x08, 0x02};

TEST(Bgapi, AttributeValueNotification) {
  ParserStats st;
  const auto frames = ParseAll(Direction::kFromDongle, kEmgValue, &st);
  ASSERT_EQ(frames.size(), 1u);
  AttributeValue v;
  ASSERT_TRUE(Decode(frames[0], &v));
  EXPECT_EQ(v.connection, 0);
  EXPECT_EQ(v.handle, 0x2b);
  EXPECT_EQ(v.type, kAttValueNotify);
  ASSERT_EQ(v.size, 16);
  myo::EmgNotification n;
  ASSERT_EQ(myo::DecodeEmg(v.value, v.size, &n), myo::DecodeError::kNone);
  EXPECT_EQ(n.samples[0][3], -128);
  EXPECT_EQ(n.samples[1][7], 3);
  EXPECT_EQ(st.discarded_bytes, 0u);
  Disconnected d;
  EXPECT_FALSE(Decode(frames[0], &d));  // another message
}

TEST(Bgapi, ConnectionStatusScanResponseAndResults) {
  const std::vector<uint8_t> bytes = {
      // connection_status: conn 0, flags 0x05, addr 01:07:00:00:00:E0 (LSB first), public,
      // interval 6 (7.5 ms), timeout 100 (1 s), latency 0, bonding 0xff
      0x80, 0x10, 0x03, 0x00, 0x00, 0x05, 0x01, 0x07, 0x00, 0x00, 0x00, 0xe0, 0x00, 0x06, 0x00,
      0x64, 0x00, 0x00, 0x00, 0xff,
      // gap_scan_response: rssi -60, type 4, sender, public, bond 0xff, data "\x04\x09Myo"
      0x80, 0x10, 0x06, 0x00, 0xc4, 0x04, 0x02, 0x07, 0x00, 0x00, 0x00, 0xe0, 0x00, 0xff, 0x05,
      0x04, 0x09, 'M', 'y', 'o',
      // gap_connect_direct response: result 0, connection 1
      0x00, 0x03, 0x06, 0x03, 0x00, 0x00, 0x01,
      // attclient_attribute_write response: connection 1, result 0x0401
      0x00, 0x03, 0x04, 0x05, 0x01, 0x01, 0x04};
  const auto frames = ParseAll(Direction::kFromDongle, bytes, nullptr, 7);
  ASSERT_EQ(frames.size(), 4u);
  ConnectionStatus cs;
  ASSERT_TRUE(Decode(frames[0], &cs));
  EXPECT_EQ(cs.flags & kConnectionConnected, 1);
  EXPECT_EQ(FormatAddress(cs.address), "E0:00:00:00:07:01");
  EXPECT_EQ(cs.interval, 6);
  EXPECT_EQ(cs.timeout, 100);
  ScanResponse sr;
  ASSERT_TRUE(Decode(frames[1], &sr));
  EXPECT_EQ(sr.rssi, -60);
  EXPECT_EQ(FormatAddress(sr.sender), "E0:00:00:00:07:02");
  std::string name;
  ASSERT_TRUE(AdvertisedName(sr.data.data(), sr.data_size, &name));
  EXPECT_EQ(name, "Myo");
  Result r;
  ASSERT_TRUE(DecodeResult(frames[2], &r));
  EXPECT_EQ(r.result, 0);
  EXPECT_EQ(r.connection, 1);
  ASSERT_TRUE(DecodeResult(frames[3], &r));
  EXPECT_EQ(r.result, 0x0401);
  EXPECT_EQ(r.connection, 1);
}

// connection_get_rssi (class 3, id 1): command {connection}, response {connection, rssi int8}.
TEST(Bgapi, GetRssi) {
  EXPECT_EQ(CmdGetRssi(2), (std::vector<uint8_t>{0x00, 0x01, 0x03, 0x01, 0x02}));
  // response: connection 2, rssi -67 dBm (0xbd)
  const std::vector<uint8_t> bytes = {0x00, 0x02, 0x03, 0x01, 0x02, 0xbd};
  const auto frames = ParseAll(Direction::kFromDongle, bytes, nullptr, 3);
  ASSERT_EQ(frames.size(), 1u);
  uint8_t conn = 0;
  int8_t rssi = 0;
  ASSERT_TRUE(DecodeRssi(frames[0], &conn, &rssi));
  EXPECT_EQ(conn, 2);
  EXPECT_EQ(rssi, -67);
  // A disconnect response (class 3, id 0) is not an RSSI answer.
  const auto other =
      ParseAll(Direction::kFromDongle, {0x00, 0x03, 0x03, 0x00, 0x02, 0x00, 0x00}, nullptr, 3);
  ASSERT_EQ(other.size(), 1u);
  EXPECT_FALSE(DecodeRssi(other[0], &conn, &rssi));
  // As the dongle sees the command.
  const auto cmd = ParseAll(Direction::kToDongle, CmdGetRssi(2), nullptr, 1);
  ASSERT_EQ(cmd.size(), 1u);
  EXPECT_EQ(cmd[0].payload[0], 2);
}

TEST(Bgapi, ResynchronisesAfterGarbage) {
  std::vector<uint8_t> bytes = {0xff, 0x13, 0x42, 0x80, 0xff, 0x00, 0x99};  // garbage
  bytes.insert(bytes.end(), kDisconnected.begin(), kDisconnected.end());
  bytes.insert(bytes.end(), {0x12, 0x34});
  bytes.insert(bytes.end(), kEmgValue.begin(), kEmgValue.end());
  ParserStats st;
  const auto frames = ParseAll(Direction::kFromDongle, bytes, &st);
  ASSERT_EQ(frames.size(), 2u);
  Disconnected d;
  ASSERT_TRUE(Decode(frames[0], &d));
  EXPECT_EQ(d.connection, 1);
  EXPECT_EQ(d.reason, 0x0208);
  AttributeValue v;
  EXPECT_TRUE(Decode(frames[1], &v));
  EXPECT_EQ(st.discarded_bytes, 9u);
  EXPECT_GE(st.resyncs, 2u);
}

TEST(Bgapi, TruncatedFrameIsSkippedAndTheNextOneFound) {
  // The EMG value cut after 6 bytes, then a complete disconnect and a complete EMG value: the
  // cut frame's array length byte is then the disconnect's 0x03, which does not fit the
  // length 21 of its header, so the parser drops the 6 bytes and finds both frames.
  std::vector<uint8_t> bytes(kEmgValue.begin(), kEmgValue.begin() + 6);
  bytes.insert(bytes.end(), kDisconnected.begin(), kDisconnected.end());
  bytes.insert(bytes.end(), kEmgValue.begin(), kEmgValue.end());
  ParserStats st;
  const auto frames = ParseAll(Direction::kFromDongle, bytes, &st);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].cls, kConnection);
  EXPECT_EQ(frames[1].id, kEvtAttAttributeValue);
  EXPECT_EQ(st.discarded_bytes, 6u);
}

TEST(Bgapi, TruncationThatFitsALayoutCostsTheFollowingFrameOnly) {
  // Cut after 12 bytes the frame still looks whole once 13 foreign bytes are appended (its own
  // array length byte survived): framing alone cannot tell, so one bogus frame comes out (the
  // GATT decoders and the stamp check downstream see it), the next frame is lost, and the
  // parser is in step again for the one after.
  std::vector<uint8_t> bytes(kEmgValue.begin(), kEmgValue.begin() + 12);
  bytes.insert(bytes.end(), kDisconnected.begin(), kDisconnected.end());
  bytes.insert(bytes.end(), kEmgValue.begin(), kEmgValue.end());
  bytes.insert(bytes.end(), kEmgValue.begin(), kEmgValue.end());
  const auto frames = ParseAll(Direction::kFromDongle, bytes, nullptr);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(std::equal(kEmgValue.begin() + 4, kEmgValue.end(), frames[1].payload.begin()));
}

TEST(Bgapi, LayoutMismatchIsRejected) {
  // attribute_value whose array length byte (0x05) disagrees with the frame length (21 - 5).
  std::vector<uint8_t> bad = kEmgValue;
  bad[8] = 0x05;
  ParserStats st;
  EXPECT_TRUE(ParseAll(Direction::kFromDongle, bad, &st).empty());
  EXPECT_GE(st.discarded_bytes, 1u);
  // A connection_status one byte short.
  const std::vector<uint8_t> shrt = {0x80, 0x0f, 0x03, 0x00, 0,  1,  2,  3,  4, 5,
                                     6,    7,    8,    9,    10, 11, 12, 13, 14};
  EXPECT_TRUE(ParseAll(Direction::kFromDongle, shrt, nullptr).empty());
  // Events are not accepted by the dongle side.
  EXPECT_TRUE(ParseAll(Direction::kToDongle, kDisconnected, nullptr).empty());
}

TEST(Bgapi, CommandsAsTheDongleSeesThem) {
  // Hand-written: attclient_find_information(connection 0, 0x0001..0xffff).
  const std::vector<uint8_t> want = {0x00, 0x05, 0x04, 0x03, 0x00, 0x01, 0x00, 0xff, 0xff};
  EXPECT_EQ(CmdFindInformation(0, 1, 0xffff), want);
  Address a{};
  ASSERT_TRUE(ParseAddress("e0:00:00:00:07:01", &a));
  const auto connect = CmdConnectDirect(a, 0, 6, 12, 100, 0);
  const std::vector<uint8_t> want_connect = {0x00, 0x0f, 0x06, 0x03, 0x01, 0x07, 0x00,
                                             0x00, 0x00, 0xe0, 0x00, 0x06, 0x00, 0x0c,
                                             0x00, 0x64, 0x00, 0x00, 0x00};
  EXPECT_EQ(connect, want_connect);
  const uint8_t cccd[] = {0x01, 0x00};
  const auto write = CmdAttributeWrite(2, 0x002c, cccd, 2);
  EXPECT_EQ(write,
            (std::vector<uint8_t>{0x00, 0x06, 0x04, 0x05, 0x02, 0x2c, 0x00, 0x02, 0x01, 0x00}));
  std::vector<uint8_t> all = want;
  all.insert(all.end(), connect.begin(), connect.end());
  all.insert(all.end(), write.begin(), write.end());
  const auto frames = ParseAll(Direction::kToDongle, all, nullptr, 3);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[1].cls, kGap);
  EXPECT_EQ(frames[1].length, 15);
  EXPECT_FALSE(ParseAddress("e0:00:00:00:07", &a));
  EXPECT_FALSE(ParseAddress("e0-00:00:00:07:01", &a));
  EXPECT_FALSE(ParseAddress("g0:00:00:00:07:01", &a));
}

TEST(Bgapi, AdvertisingData) {
  const auto uuid = myo::MyoUuid(myo::MyoId::kControlService);
  std::vector<uint8_t> ad = {0x02, 0x01, 0x06, 0x11, 0x07};  // flags; complete 128-bit list
  ad.insert(ad.end(), uuid.begin(), uuid.end());
  EXPECT_TRUE(AdvertisesUuid(ad.data(), ad.size(), uuid));
  EXPECT_FALSE(AdvertisesUuid(ad.data(), ad.size() - 1, uuid));  // truncated AD
  auto other = uuid;
  other[3] ^= 1;
  EXPECT_FALSE(AdvertisesUuid(ad.data(), ad.size(), other));
}

}  // namespace
}  // namespace tonus::bgapi
