#include "myo/gatt.hpp"

#include <algorithm>
#include <cmath>

namespace tonus::myo {
namespace {

// d5060000-a904-deb9-4748-2c7f4a124842, least significant byte first.
constexpr Uuid128 kBase = {0x42, 0x48, 0x12, 0x4a, 0x7f, 0x2c, 0x48, 0x47,
                           0xb9, 0xde, 0x04, 0xa9, 0x00, 0x00, 0x06, 0xd5};

int16_t I16(const uint8_t* p) {
  return static_cast<int16_t>(static_cast<uint16_t>(p[0] | (p[1] << 8)));
}
void PutI16(double v, uint8_t* p) {
  const double r = std::clamp(std::round(v), -32768.0, 32767.0);
  const auto u = static_cast<uint16_t>(static_cast<int16_t>(r));
  p[0] = static_cast<uint8_t>(u & 0xff);
  p[1] = static_cast<uint8_t>(u >> 8);
}

}  // namespace

Uuid128 MyoUuid(MyoId id) {
  Uuid128 u = kBase;
  const auto v = static_cast<uint16_t>(id);
  u[12] = static_cast<uint8_t>(v & 0xff);
  u[13] = static_cast<uint8_t>(v >> 8);
  return u;
}

bool IsMyoUuid(const Uuid128& u, uint16_t* id) {
  for (std::size_t i = 0; i < 16; ++i)
    if (i != 12 && i != 13 && u[i] != kBase[i]) return false;
  if (id != nullptr) *id = static_cast<uint16_t>(u[12] | (u[13] << 8));
  return true;
}

int EmgCharacteristicIndex(uint16_t short_id) {
  switch (short_id) {
    case 0x0105:
      return 0;
    case 0x0205:
      return 1;
    case 0x0305:
      return 2;
    case 0x0405:
      return 3;
    default:
      return -1;
  }
}

CommandBytes SetModeCommand(EmgMode emg, ImuMode imu, ClassifierMode classifier) {
  CommandBytes c;
  c.bytes = {static_cast<uint8_t>(Command::kSetMode), 3, static_cast<uint8_t>(emg),
             static_cast<uint8_t>(imu), static_cast<uint8_t>(classifier)};
  c.size = 5;
  return c;
}
CommandBytes VibrateCommand(Vibration v) {
  CommandBytes c;
  c.bytes = {static_cast<uint8_t>(Command::kVibrate), 1, static_cast<uint8_t>(v)};
  c.size = 3;
  return c;
}
CommandBytes SleepModeCommand(SleepMode m) {
  CommandBytes c;
  c.bytes = {static_cast<uint8_t>(Command::kSetSleepMode), 1, static_cast<uint8_t>(m)};
  c.size = 3;
  return c;
}

bool ParseCommand(const uint8_t* data, std::size_t size, ParsedCommand* out) {
  if (data == nullptr || size < 2 || size - 2 != data[1] || data[1] > sizeof(out->payload))
    return false;
  std::size_t expected = 0;
  switch (static_cast<Command>(data[0])) {
    case Command::kSetMode:
      expected = 3;
      break;
    case Command::kVibrate:
    case Command::kSetSleepMode:
    case Command::kUnlock:
    case Command::kUserAction:
      expected = 1;
      break;
    case Command::kDeepSleep:
      expected = 0;
      break;
    default:
      return false;
  }
  if (data[1] != expected) return false;
  out->command = static_cast<Command>(data[0]);
  out->payload_size = data[1];
  std::copy(data + 2, data + size, out->payload);
  return true;
}

DecodeError DecodeEmg(const uint8_t* data, std::size_t size, EmgNotification* out) {
  if (data == nullptr || size != kEmgPayloadSize) return DecodeError::kLength;
  for (std::size_t s = 0; s < 2; ++s)
    for (std::size_t c = 0; c < kEmgChannels; ++c)
      out->samples[s][c] = static_cast<int8_t>(data[s * kEmgChannels + c]);
  return DecodeError::kNone;
}

DecodeError DecodeImu(const uint8_t* data, std::size_t size, ImuNotification* out) {
  if (data == nullptr || size != kImuPayloadSize) return DecodeError::kLength;
  const double w = I16(data) / kOrientationScale, x = I16(data + 2) / kOrientationScale,
               y = I16(data + 4) / kOrientationScale, z = I16(data + 6) / kOrientationScale;
  if (std::abs(std::sqrt(w * w + x * x + y * y + z * z) - 1.0) > 1e-3)
    return DecodeError::kQuaternion;
  out->orientation = {x, y, z, w};
  for (int k = 0; k < 3; ++k) out->accel[k] = I16(data + 8 + 2 * k) / kAccelScale;
  for (int k = 0; k < 3; ++k) out->gyro[k] = I16(data + 14 + 2 * k) / kGyroScale;
  return DecodeError::kNone;
}

DecodeError DecodeBattery(const uint8_t* data, std::size_t size, uint8_t* percent) {
  if (data == nullptr || size != 1) return DecodeError::kLength;
  if (data[0] > 100) return DecodeError::kRange;
  *percent = data[0];
  return DecodeError::kNone;
}

void Count(DecodeError e, DecodeStats* stats) {
  switch (e) {
    case DecodeError::kNone:
      ++stats->ok;
      break;
    case DecodeError::kLength:
      ++stats->bad_length;
      break;
    default:
      ++stats->bad_value;
      break;
  }
}

std::array<uint8_t, kEmgPayloadSize> EncodeEmg(const EmgNotification& n) {
  std::array<uint8_t, kEmgPayloadSize> b{};
  for (std::size_t s = 0; s < 2; ++s)
    for (std::size_t c = 0; c < kEmgChannels; ++c)
      b[s * kEmgChannels + c] = static_cast<uint8_t>(n.samples[s][c]);
  return b;
}

std::array<uint8_t, kImuPayloadSize> EncodeImu(const ImuNotification& n) {
  std::array<uint8_t, kImuPayloadSize> b{};
  PutI16(n.orientation[3] * kOrientationScale, &b[0]);  // w first on the air
  for (int k = 0; k < 3; ++k) PutI16(n.orientation[k] * kOrientationScale, &b[2 + 2 * k]);
  for (int k = 0; k < 3; ++k) PutI16(n.accel[k] * kAccelScale, &b[8 + 2 * k]);
  for (int k = 0; k < 3; ++k) PutI16(n.gyro[k] * kGyroScale, &b[14 + 2 * k]);
  return b;
}

}  // namespace tonus::myo
