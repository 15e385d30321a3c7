// Myo GATT layer on byte sequences written by hand from the protocol definition (myohw.h facts:
// little-endian int16, quaternion w x y z / 16384, accel / 2048 g, gyro / 16 deg/s), not from
// our encoder; malformed payloads included.
#include "myo/gatt.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace tonus::myo {
namespace {

TEST(MyoGatt, UuidsAreTheBaseWithTheShortIdInBytes12And13) {
  // d5060401-a904-deb9-4748-2c7f4a124842 (command characteristic), least significant first.
  const Uuid128 want = {0x42, 0x48, 0x12, 0x4a, 0x7f, 0x2c, 0x48, 0x47,
                        0xb9, 0xde, 0x04, 0xa9, 0x01, 0x04, 0x06, 0xd5};
  EXPECT_EQ(MyoUuid(MyoId::kCommandCharacteristic), want);
  uint16_t id = 0;
  ASSERT_TRUE(IsMyoUuid(want, &id));
  EXPECT_EQ(id, 0x0401);
  Uuid128 other = want;
  other[0] = 0x43;
  EXPECT_FALSE(IsMyoUuid(other, &id));
  EXPECT_EQ(EmgCharacteristicIndex(0x0105), 0);
  EXPECT_EQ(EmgCharacteristicIndex(0x0405), 3);
  EXPECT_EQ(EmgCharacteristicIndex(0x0402), -1);
}

TEST(MyoGatt, CommandBytes) {
  const auto m = SetModeCommand(EmgMode::kRaw, ImuMode::kData, ClassifierMode::kDisabled);
  EXPECT_EQ(std::vector<uint8_t>(m.bytes.begin(), m.bytes.begin() + static_cast<long>(m.size)),
            (std::vector<uint8_t>{0x01, 0x03, 0x03, 0x01, 0x00}));
  const auto v = VibrateCommand(Vibration::kShort);
  EXPECT_EQ(std::vector<uint8_t>(v.bytes.begin(), v.bytes.begin() + static_cast<long>(v.size)),
            (std::vector<uint8_t>{0x03, 0x01, 0x01}));
  const auto s = SleepModeCommand(SleepMode::kNeverSleep);
  EXPECT_EQ(std::vector<uint8_t>(s.bytes.begin(), s.bytes.begin() + static_cast<long>(s.size)),
            (std::vector<uint8_t>{0x09, 0x01, 0x01}));
  ParsedCommand c;
  const uint8_t set_mode[] = {0x01, 0x03, 0x03, 0x01, 0x00};
  ASSERT_TRUE(ParseCommand(set_mode, 5, &c));
  EXPECT_EQ(c.command, Command::kSetMode);
  EXPECT_EQ(c.payload[0], 0x03);
  const uint8_t bad_size[] = {0x01, 0x02, 0x03, 0x01};  // set_mode needs 3 payload bytes
  EXPECT_FALSE(ParseCommand(bad_size, 4, &c));
  const uint8_t short_write[] = {0x03, 0x01};  // size byte says 1, nothing follows
  EXPECT_FALSE(ParseCommand(short_write, 2, &c));
  const uint8_t unknown[] = {0x7f, 0x00};
  EXPECT_FALSE(ParseCommand(unknown, 2, &c));
  EXPECT_FALSE(ParseCommand(nullptr, 0, &c));
}

TEST(MyoGatt, DecodesEmgAsTwoSignedSamples) {
  const uint8_t p[] = {0x00, 0x01, 0x7f, 0x80, 0xff, 0xfe, 0x10, 0xf0,   // sample 1
                       0x05, 0xfb, 0x00, 0x00, 0x81, 0x7e, 0x02, 0x03};  // sample 2
  EmgNotification n;
  ASSERT_EQ(DecodeEmg(p, sizeof(p), &n), DecodeError::kNone);
  EXPECT_EQ(n.samples[0], (EmgSamples{0, 1, 127, -128, -1, -2, 16, -16}));
  EXPECT_EQ(n.samples[1], (EmgSamples{5, -5, 0, 0, -127, 126, 2, 3}));
  EXPECT_EQ(DecodeEmg(p, 15, &n), DecodeError::kLength);
  EXPECT_EQ(DecodeEmg(p, 0, &n), DecodeError::kLength);
  EXPECT_EQ(DecodeEmg(nullptr, 16, &n), DecodeError::kLength);
}

TEST(MyoGatt, DecodesImuScales) {
  // w = 0x4000 (1.0), x = y = z = 0; accel (2048, -1024, 0) = (1, -0.5, 0) g;
  // gyro (16, -32, 0x7fff) = (1, -2, 2047.9375) deg/s.
  const uint8_t p[] = {0x00, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x08,
                       0x00, 0xfc, 0x00, 0x00, 0x10, 0x00, 0xe0, 0xff, 0xff, 0x7f};
  ImuNotification n;
  ASSERT_EQ(DecodeImu(p, sizeof(p), &n), DecodeError::kNone);
  EXPECT_EQ(n.orientation, (std::array<double, 4>{0, 0, 0, 1}));
  EXPECT_EQ(n.accel, (std::array<double, 3>{1.0, -0.5, 0.0}));
  EXPECT_EQ(n.gyro, (std::array<double, 3>{1.0, -2.0, 2047.9375}));
  // 90 deg about z: w = z = 0.70710678 -> 11585 = 0x2d41 each.
  const uint8_t q[] = {0x41, 0x2d, 0x00, 0x00, 0x00, 0x00, 0x41, 0x2d, 0, 0,
                       0,    0,    0,    0,    0,    0,    0,    0,    0, 0};
  ASSERT_EQ(DecodeImu(q, sizeof(q), &n), DecodeError::kNone);
  EXPECT_NEAR(n.orientation[2], std::sqrt(0.5), 1e-4);
  EXPECT_NEAR(n.orientation[3], std::sqrt(0.5), 1e-4);
  EXPECT_EQ(n.orientation[0], 0.0);
}

TEST(MyoGatt, RejectsMalformedImuAndCounts) {
  DecodeStats stats;
  ImuNotification n;
  const uint8_t zeros[20] = {};  // quaternion of norm 0
  Count(DecodeImu(zeros, 20, &n), &stats);
  const uint8_t half[20] = {0x00, 0x20};  // w = 0.5 only
  Count(DecodeImu(half, 20, &n), &stats);
  Count(DecodeImu(zeros, 19, &n), &stats);
  Count(DecodeImu(zeros, 21, &n), &stats);
  const uint8_t ok[20] = {0x00, 0x40};
  Count(DecodeImu(ok, 20, &n), &stats);
  EXPECT_EQ(stats.ok, 1u);
  EXPECT_EQ(stats.bad_value, 2u);
  EXPECT_EQ(stats.bad_length, 2u);
  EXPECT_EQ(stats.malformed(), 4u);
}

TEST(MyoGatt, Battery) {
  uint8_t pct = 0;
  const uint8_t v[] = {0x57};
  ASSERT_EQ(DecodeBattery(v, 1, &pct), DecodeError::kNone);
  EXPECT_EQ(pct, 87);
  const uint8_t over[] = {101};
  EXPECT_EQ(DecodeBattery(over, 1, &pct), DecodeError::kRange);
  EXPECT_EQ(DecodeBattery(v, 2, &pct), DecodeError::kLength);
}

TEST(MyoGatt, EncoderMatchesTheHandWrittenBytes) {
  ImuNotification n;
  n.orientation = {0, 0, 0, 1};
  n.accel = {1.0, -0.5, 0.0};
  n.gyro = {1.0, -2.0, 5000.0};  // clamped to int16
  const auto b = EncodeImu(n);
  const uint8_t want[] = {0x00, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x08,
                          0x00, 0xfc, 0x00, 0x00, 0x10, 0x00, 0xe0, 0xff, 0xff, 0x7f};
  EXPECT_EQ(std::vector<uint8_t>(b.begin(), b.end()), std::vector<uint8_t>(want, want + 20));
}

}  // namespace
}  // namespace tonus::myo
