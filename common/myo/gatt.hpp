#pragma once
// The Myo armband's GATT protocol (public facts of Thalmic Labs' myohw.h, written in our own
// words; docs/acquisition.md). Pure: no I/O, no allocation. Multi-byte values on the air are
// little endian (the header says "big-endian", but every value the firmware sends and every
// client in use reads them little endian, e.g. 0x0401 is sent as 01 04).
//
// UUIDs: every Myo service/characteristic is the 128-bit base d506xxxx-a904-deb9-4748-2c7f4a124842
// with its 16-bit short id in xxxx. Over BLE (and in BGAPI) a 128-bit UUID travels as 16 bytes
// least significant first, so the short id is bytes 12 (low) and 13 (high).

#include <array>
#include <cstddef>
#include <cstdint>

namespace tonus::myo {

using Uuid128 = std::array<uint8_t, 16>;  // least significant byte first (BLE order)

// Short ids of the Myo services and characteristics.
enum class MyoId : uint16_t {
  kControlService = 0x0001,      // advertised; holds info, firmware and command
  kInfoCharacteristic = 0x0101,  // read: serial number, unlock pose, SKU, ...
  kFirmwareCharacteristic = 0x0201,
  kCommandCharacteristic = 0x0401,  // write: set mode, vibrate, sleep mode, ...
  kImuService = 0x0002,
  kImuDataCharacteristic = 0x0402,  // notify: 20 bytes, 50 Hz
  kClassifierService = 0x0003,
  kClassifierEventCharacteristic = 0x0103,  // indicate (we switch the classifier off)
  kEmgService = 0x0005,
  kEmgData0Characteristic = 0x0105,  // notify: 16 bytes = two 8-channel samples
  kEmgData1Characteristic = 0x0205,
  kEmgData2Characteristic = 0x0305,
  kEmgData3Characteristic = 0x0405,
};
// Standard Bluetooth SIG 16-bit UUIDs used on the way.
inline constexpr uint16_t kUuidBatteryService = 0x180f;
inline constexpr uint16_t kUuidBatteryLevel = 0x2a19;  // uint8 percent, read / notify
inline constexpr uint16_t kUuidDeviceName = 0x2a00;
inline constexpr uint16_t kUuidPrimaryService = 0x2800;
inline constexpr uint16_t kUuidCharacteristicDecl = 0x2803;
inline constexpr uint16_t kUuidClientConfig = 0x2902;  // CCCD: 01 00 notify, 02 00 indicate

Uuid128 MyoUuid(MyoId id);
// True when `u` is a Myo UUID; *id gets its short id.
bool IsMyoUuid(const Uuid128& u, uint16_t* id);
// Index 0..3 of an EMG data characteristic short id, -1 otherwise.
int EmgCharacteristicIndex(uint16_t short_id);

// ---- commands (written to kCommandCharacteristic) -----------------------------------------
// Layout: command byte, payload size byte, payload.
enum class Command : uint8_t {
  kSetMode = 0x01,       // emg_mode, imu_mode, classifier_mode
  kVibrate = 0x03,       // vibration type
  kDeepSleep = 0x04,     // no payload
  kSetSleepMode = 0x09,  // sleep mode
  kUnlock = 0x0a,
  kUserAction = 0x0b,
};
enum class EmgMode : uint8_t { kNone = 0x00, kFiltered = 0x02, kRaw = 0x03 };
enum class ImuMode : uint8_t {
  kNone = 0x00,
  kData = 0x01,
  kEvents = 0x02,
  kAll = 0x03,
  kRaw = 0x04
};
enum class ClassifierMode : uint8_t { kDisabled = 0x00, kEnabled = 0x01 };
enum class Vibration : uint8_t { kNone = 0x00, kShort = 0x01, kMedium = 0x02, kLong = 0x03 };
enum class SleepMode : uint8_t { kNormal = 0x00, kNeverSleep = 0x01 };

struct CommandBytes {
  std::array<uint8_t, 8> bytes{};
  std::size_t size = 0;
};
CommandBytes SetModeCommand(EmgMode emg, ImuMode imu, ClassifierMode classifier);
CommandBytes VibrateCommand(Vibration v);
CommandBytes SleepModeCommand(SleepMode m);
// The CCCD value that enables notifications.
inline constexpr std::array<uint8_t, 2> kEnableNotify = {0x01, 0x00};

// A command as the armband (the emulator) parses it: false when the size byte disagrees with
// the length or the payload size is wrong for a known command.
struct ParsedCommand {
  Command command = Command::kSetMode;
  uint8_t payload[6] = {};
  uint8_t payload_size = 0;
};
bool ParseCommand(const uint8_t* data, std::size_t size, ParsedCommand* out);

// ---- notifications -----------------------------------------------------------------------------
inline constexpr std::size_t kEmgChannels = 8;
inline constexpr std::size_t kEmgPayloadSize = 16;    // two samples of 8 int8
inline constexpr std::size_t kImuPayloadSize = 20;    // 10 int16
inline constexpr double kOrientationScale = 16384.0;  // int16 / 16384 = quaternion component
inline constexpr double kAccelScale = 2048.0;         // int16 / 2048 = g
inline constexpr double kGyroScale = 16.0;            // int16 / 16 = deg/s
inline constexpr double kEmgRateHz = 200.0;           // per armband (4 characteristics)
inline constexpr double kImuRateHz = 50.0;

using EmgSamples = std::array<int8_t, kEmgChannels>;
struct EmgNotification {
  std::array<EmgSamples, 2> samples{};  // older first
};
struct ImuNotification {
  std::array<double, 4> orientation{0, 0, 0, 1};  // x, y, z, w (sent as w, x, y, z)
  std::array<double, 3> accel{};                  // g, sensor frame
  std::array<double, 3> gyro{};                   // deg/s, sensor frame
};

// Why a payload was rejected.
enum class DecodeError : uint8_t { kNone = 0, kLength, kQuaternion, kRange };

// Counters of a stream's decoder (malformed payloads are counted and skipped, never thrown).
struct DecodeStats {
  uint64_t ok = 0;
  uint64_t bad_length = 0;
  uint64_t bad_value = 0;  // quaternion norm off by > 1e-3 (after quantisation), battery > 100
  uint64_t malformed() const { return bad_length + bad_value; }
};

DecodeError DecodeEmg(const uint8_t* data, std::size_t size, EmgNotification* out);
// Rejects a quaternion whose norm differs from 1 by more than 1e-3 (spec §2.4's tolerance;
// int16 quantisation alone stays below 2e-4).
DecodeError DecodeImu(const uint8_t* data, std::size_t size, ImuNotification* out);
// uint8 percent 0..100.
DecodeError DecodeBattery(const uint8_t* data, std::size_t size, uint8_t* percent);
void Count(DecodeError e, DecodeStats* stats);

// Encoders (the emulator's side): values are rounded and clamped to int16.
std::array<uint8_t, kEmgPayloadSize> EncodeEmg(const EmgNotification& n);
std::array<uint8_t, kImuPayloadSize> EncodeImu(const ImuNotification& n);

}  // namespace tonus::myo
