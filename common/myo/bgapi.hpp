#pragma once
// BGAPI, the binary serial protocol of the Bluegiga/Silicon Labs BLED112 dongle (public protocol
// facts; docs/acquisition.md). Pure: framing, a streaming parser that resynchronises after
// garbage, and the commands, responses and events the acquisition service uses.
//
// Frame = 4-byte header + payload:
//   byte 0: bit 7 message type (0 command/response, 1 event), bits 6..3 technology (0 = Bluetooth
//           Smart), bits 2..0 payload length bits 10..8
//   byte 1: payload length bits 7..0
//   byte 2: class id, byte 3: command / event id
// Payload fields are little endian; a "uint8array" is a length byte followed by that many bytes.
// Bluetooth addresses (bd_addr) travel least significant byte first.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tonus::bgapi {

inline constexpr std::size_t kHeaderSize = 4;
// Longest payload we accept. The BLED112 never sends more than a scan response (10 + 1 + 31
// bytes) or an attribute value (4 + 1 + 22); anything longer is taken for garbage.
inline constexpr std::size_t kMaxPayload = 64;

enum Class : uint8_t {
  kSystem = 0,
  kConnection = 3,
  kAttClient = 4,
  kGap = 6,
};
// Command ids (a response has the id of its command).
enum : uint8_t {
  kSystemReset = 0,
  kSystemHello = 1,
  kConnectionDisconnect = 0,
  kConnectionGetRssi = 1,
  kAttReadByGroupType = 1,
  kAttFindInformation = 3,
  kAttReadByHandle = 4,
  kAttAttributeWrite = 5,
  kGapDiscover = 2,
  kGapConnectDirect = 3,
  kGapEndProcedure = 4,
  kGapSetScanParameters = 7,
};
// Event ids.
enum : uint8_t {
  kEvtSystemBoot = 0,
  kEvtConnectionStatus = 0,
  kEvtConnectionDisconnected = 4,
  kEvtAttProcedureCompleted = 1,
  kEvtAttGroupFound = 2,
  kEvtAttFindInformationFound = 4,
  kEvtAttAttributeValue = 5,
  kEvtGapScanResponse = 0,
};
// attribute_value event types.
enum : uint8_t { kAttValueRead = 0, kAttValueNotify = 1, kAttValueIndicate = 2 };
// gap_discover modes; connection status flag bits.
enum : uint8_t { kDiscoverGeneric = 1, kConnectionConnected = 0x01 };

struct Frame {
  bool event = false;
  uint8_t cls = 0;
  uint8_t id = 0;
  uint16_t length = 0;
  std::array<uint8_t, kMaxPayload> payload{};
};

// Who sends the frames a parser reads: the host reads responses and events (FromDongle), the
// dongle (the emulator) reads commands (ToDongle). Commands and responses share ids but not
// layouts, so the direction decides which layouts are checked.
enum class Direction : uint8_t { kFromDongle, kToDongle };

// Whether a complete frame's payload length fits the layout of its message. Only messages in
// the table (every event a BLED112 sends to a GATT client, the responses and commands we use)
// are accepted: anything else is taken for garbage, which makes resynchronisation robust.
bool LayoutFits(Direction d, bool event, uint8_t cls, uint8_t id, const uint8_t* payload,
                std::size_t length);

struct ParserStats {
  uint64_t frames = 0;           // complete frames delivered
  uint64_t discarded_bytes = 0;  // bytes skipped while resynchronising
  uint64_t resyncs = 0;          // runs of skipped bytes
};

// Streaming parser: feed it bytes in any chunks; it calls on_frame(const Frame&) per frame. A
// byte that cannot start a plausible header, a length above kMaxPayload, or a payload that does
// not fit the message's layout makes it drop one byte and look again (resynchronise). No
// allocation; never throws.
class FrameParser {
 public:
  explicit FrameParser(Direction d) : direction_(d) {}
  template <class Fn>
  void Feed(const uint8_t* data, std::size_t n, Fn&& on_frame) {
    for (std::size_t i = 0; i < n; ++i) {
      buffer_[fill_++] = data[i];
      Process(on_frame);
    }
  }
  const ParserStats& stats() const { return stats_; }
  std::size_t pending() const { return fill_; }  // bytes of an incomplete frame

 private:
  template <class Fn>
  void Process(Fn& on_frame) {
    while (fill_ > 0) {
      const int need = Check();
      if (need < 0) {
        Drop();
        continue;
      }
      if (need > 0) return;  // wait for more bytes
      Frame f;
      f.event = (buffer_[0] & 0x80) != 0;
      f.length = static_cast<uint16_t>(((buffer_[0] & 0x07) << 8) | buffer_[1]);
      f.cls = buffer_[2];
      f.id = buffer_[3];
      for (std::size_t k = 0; k < f.length; ++k) f.payload[k] = buffer_[kHeaderSize + k];
      const std::size_t used = kHeaderSize + f.length;
      for (std::size_t k = used; k < fill_; ++k) buffer_[k - used] = buffer_[k];
      fill_ -= used;
      in_garbage_ = false;
      ++stats_.frames;
      on_frame(static_cast<const Frame&>(f));
    }
  }
  // -1: the buffer cannot start a frame; >0: more bytes needed; 0: a complete frame.
  int Check() const;
  void Drop();

  Direction direction_;
  std::array<uint8_t, kHeaderSize + kMaxPayload> buffer_{};
  std::size_t fill_ = 0;
  bool in_garbage_ = false;
  ParserStats stats_;
};

// ---- encoding ------------------------------------------------------------------------------
// Little-endian payload builder.
class Payload {
 public:
  Payload& U8(uint8_t v) {
    bytes_.push_back(v);
    return *this;
  }
  Payload& U16(uint16_t v) {
    bytes_.push_back(static_cast<uint8_t>(v & 0xff));
    bytes_.push_back(static_cast<uint8_t>(v >> 8));
    return *this;
  }
  Payload& Bytes(const uint8_t* p, std::size_t n) {
    bytes_.insert(bytes_.end(), p, p + n);
    return *this;
  }
  Payload& Array(const uint8_t* p, std::size_t n) {  // uint8array: length byte + bytes
    U8(static_cast<uint8_t>(n));
    return Bytes(p, n);
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};
// A complete frame (header + payload). Payloads longer than 2047 bytes are truncated.
std::vector<uint8_t> EncodeFrame(bool event, uint8_t cls, uint8_t id, const Payload& payload);

using Address = std::array<uint8_t, 6>;       // least significant byte first (as on the wire)
std::string FormatAddress(const Address& a);  // "AA:BB:CC:DD:EE:FF" (MSB first)
bool ParseAddress(const std::string& text, Address* out);  // case-insensitive

// Host commands.
std::vector<uint8_t> CmdHello();
std::vector<uint8_t> CmdDiscover(uint8_t mode = kDiscoverGeneric);
std::vector<uint8_t> CmdEndProcedure();
std::vector<uint8_t> CmdSetScanParameters(uint16_t interval, uint16_t window, bool active);
// Intervals in units of 1.25 ms, timeout in 10 ms.
std::vector<uint8_t> CmdConnectDirect(const Address& a, uint8_t address_type, uint16_t interval_min,
                                      uint16_t interval_max, uint16_t timeout, uint16_t latency);
std::vector<uint8_t> CmdDisconnect(uint8_t connection);
std::vector<uint8_t> CmdGetRssi(uint8_t connection);  // response {connection u8, rssi int8 dBm}
std::vector<uint8_t> CmdFindInformation(uint8_t connection, uint16_t start, uint16_t end);
std::vector<uint8_t> CmdReadByHandle(uint8_t connection, uint16_t handle);
std::vector<uint8_t> CmdAttributeWrite(uint8_t connection, uint16_t handle, const uint8_t* data,
                                       std::size_t n);

// ---- decoding (each returns false when the payload does not fit) ----------------------------
struct ScanResponse {
  int8_t rssi = 0;          // dBm
  uint8_t packet_type = 0;  // 0 connectable advertisement, 4 scan response, ...
  Address sender{};
  uint8_t address_type = 0;  // 0 public, 1 random
  uint8_t bond = 0xff;
  uint8_t data_size = 0;
  std::array<uint8_t, 31> data{};  // advertising data (AD structures)
};
struct ConnectionStatus {
  uint8_t connection = 0;
  uint8_t flags = 0;  // bit 0 connected
  Address address{};
  uint8_t address_type = 0;
  uint16_t interval = 0;  // 1.25 ms units
  uint16_t timeout = 0;   // 10 ms units
  uint16_t latency = 0;
  uint8_t bonding = 0xff;
};
struct Disconnected {
  uint8_t connection = 0;
  uint16_t reason = 0;
};
struct ProcedureCompleted {
  uint8_t connection = 0;
  uint16_t result = 0;
  uint16_t handle = 0;
};
struct InformationFound {
  uint8_t connection = 0;
  uint16_t handle = 0;
  uint8_t uuid_size = 0;  // 2 or 16
  std::array<uint8_t, 16> uuid{};
};
struct AttributeValue {
  uint8_t connection = 0;
  uint16_t handle = 0;
  uint8_t type = 0;  // kAttValueRead / Notify / Indicate
  uint8_t size = 0;
  const uint8_t* value = nullptr;  // into the frame's payload
};
// The common response layout {connection u8, result u16} and {result u16 [, connection u8]}.
struct Result {
  uint16_t result = 0;
  uint8_t connection = 0;
};

bool Decode(const Frame& f, ScanResponse* out);
bool Decode(const Frame& f, ConnectionStatus* out);
bool Decode(const Frame& f, Disconnected* out);
bool Decode(const Frame& f, ProcedureCompleted* out);
bool Decode(const Frame& f, InformationFound* out);
bool Decode(const Frame& f, AttributeValue* out);
bool DecodeResult(const Frame& f, Result* out);  // any response carrying a result
bool DecodeRssi(const Frame& f, uint8_t* connection, int8_t* rssi);  // connection_get_rssi

// Advertising data: true when it lists the 128-bit `uuid` (AD types 0x06/0x07); the name (AD
// 0x08/0x09) goes to *name when present.
bool AdvertisesUuid(const uint8_t* data, std::size_t n, const std::array<uint8_t, 16>& uuid);
bool AdvertisedName(const uint8_t* data, std::size_t n, std::string* name);

}  // namespace tonus::bgapi
