#include "myo/bgapi.hpp"

#include <cctype>
#include <cstdio>

namespace tonus::bgapi {
namespace {

constexpr int kVariable = 0x100;  // layout flag: fixed part followed by a uint8array

// Payload layout of a known message: fixed length, | kVariable when a uint8array ends it;
// -1 not a message we know.
int Layout(Direction d, bool event, uint8_t cls, uint8_t id) {
  if (event) {  // only the dongle sends events
    if (d != Direction::kFromDongle) return -1;
    switch (cls) {
      case kSystem:
        return id == kEvtSystemBoot ? 12 : id == 6 ? 2 : -1;  // boot, protocol_error
      case 2:  // attributes (local GATT server): value, user_read_request, status
        return id == 0 ? 6 | kVariable : id == 1 ? 6 : id == 2 ? 3 : -1;
      case kConnection:
        switch (id) {
          case kEvtConnectionStatus:
            return 16;
          case 1:
            return 6;  // version_ind
          case 2:
            return 1 | kVariable;  // feature_ind
          case kEvtConnectionDisconnected:
            return 3;
          default:
            return -1;
        }
      case kAttClient:
        switch (id) {
          case 0:
            return 3;  // indicated
          case kEvtAttProcedureCompleted:
            return 5;
          case kEvtAttGroupFound:
            return 5 | kVariable;
          case 3:
            return 6 | kVariable;  // attribute_found
          case kEvtAttFindInformationFound:
            return 3 | kVariable;
          case kEvtAttAttributeValue:
            return 4 | kVariable;
          case 6:
            return 1 | kVariable;  // read_multiple_response
          default:
            return -1;
        }
      case 5:  // security manager: bonding_fail, bond_status
        return id == 1 ? 3 : id == 4 ? 4 : -1;
      case kGap:
        return id == kEvtGapScanResponse ? 10 | kVariable : id == 1 ? 2 : -1;
      case 7:  // hardware: io_port_status, soft_timer, adc_result
        return id == 0 ? 7 : id == 1 ? 1 : id == 2 ? 3 : -1;
      default:
        return -1;
    }
  }
  if (d == Direction::kFromDongle) {  // responses
    switch (cls) {
      case kSystem:
        return id == kSystemHello ? 0 : -1;
      case kConnection:
        return id == kConnectionDisconnect ? 3 : id == kConnectionGetRssi ? 2 : -1;
      case kAttClient:
        return id >= 1 && id <= 6 ? 3 : -1;
      case kGap:
        switch (id) {
          case 1:
          case kGapDiscover:
          case kGapEndProcedure:
          case kGapSetScanParameters:
            return 2;
          case kGapConnectDirect:
            return 3;
          default:
            return -1;
        }
      default:
        return -1;
    }
  }
  switch (cls) {  // commands
    case kSystem:
      return id == kSystemReset ? 1 : id == kSystemHello ? 0 : -1;
    case kConnection:
      return id == kConnectionDisconnect || id == kConnectionGetRssi ? 1 : -1;
    case kAttClient:
      switch (id) {
        case kAttReadByGroupType:
          return 5 | kVariable;
        case kAttFindInformation:
          return 5;
        case kAttReadByHandle:
          return 3;
        case kAttAttributeWrite:
        case 6:
          return 3 | kVariable;
        default:
          return -1;
      }
    case kGap:
      switch (id) {
        case 1:
          return 2;
        case kGapDiscover:
          return 1;
        case kGapConnectDirect:
          return 15;
        case kGapEndProcedure:
          return 0;
        case kGapSetScanParameters:
          return 5;
        default:
          return -1;
      }
    default:
      return -1;
  }
}

uint16_t U16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }

}  // namespace

bool LayoutFits(Direction d, bool event, uint8_t cls, uint8_t id, const uint8_t* payload,
                std::size_t length) {
  if (cls > 9 || length > kMaxPayload) return false;
  const int layout = Layout(d, event, cls, id);
  if (layout < 0) return false;
  const std::size_t fixed = static_cast<std::size_t>(layout & 0xff);
  if ((layout & kVariable) == 0) return length == fixed;
  return length >= fixed + 1 && length == fixed + 1 + payload[fixed];
}

int FrameParser::Check() const {
  const uint8_t b0 = buffer_[0];
  if ((b0 & 0x7f) != 0) return -1;  // technology 0, length < 256 (and here <= kMaxPayload)
  if (fill_ < 2) return 1;
  if (buffer_[1] > kMaxPayload) return -1;
  if (fill_ < 3) return 1;
  if (buffer_[2] > 9) return -1;
  const std::size_t total = kHeaderSize + buffer_[1];
  if (fill_ < total) return static_cast<int>(total - fill_);
  return LayoutFits(direction_, (b0 & 0x80) != 0, buffer_[2], buffer_[3], buffer_.data() + 4,
                    buffer_[1])
             ? 0
             : -1;
}

void FrameParser::Drop() {
  for (std::size_t k = 1; k < fill_; ++k) buffer_[k - 1] = buffer_[k];
  --fill_;
  ++stats_.discarded_bytes;
  if (!in_garbage_) ++stats_.resyncs;
  in_garbage_ = true;
}

std::vector<uint8_t> EncodeFrame(bool event, uint8_t cls, uint8_t id, const Payload& payload) {
  std::size_t n = payload.bytes().size();
  if (n > 2047) n = 2047;
  std::vector<uint8_t> out;
  out.reserve(kHeaderSize + n);
  out.push_back(static_cast<uint8_t>((event ? 0x80 : 0x00) | ((n >> 8) & 0x07)));
  out.push_back(static_cast<uint8_t>(n & 0xff));
  out.push_back(cls);
  out.push_back(id);
  out.insert(out.end(), payload.bytes().begin(), payload.bytes().begin() + static_cast<long>(n));
  return out;
}

std::string FormatAddress(const Address& a) {
  char s[18];
  std::snprintf(s, sizeof(s), "%02X:%02X:%02X:%02X:%02X:%02X", a[5], a[4], a[3], a[2], a[1], a[0]);
  return s;
}

bool ParseAddress(const std::string& text, Address* out) {
  if (text.size() != 17) return false;
  Address a{};
  for (int i = 0; i < 6; ++i) {
    const std::size_t p = static_cast<std::size_t>(i) * 3;
    if (i < 5 && text[p + 2] != ':') return false;
    int v = 0;
    for (int k = 0; k < 2; ++k) {
      const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(text[p + k])));
      if (c >= '0' && c <= '9')
        v = v * 16 + (c - '0');
      else if (c >= 'a' && c <= 'f')
        v = v * 16 + (c - 'a' + 10);
      else
        return false;
    }
    a[static_cast<std::size_t>(5 - i)] = static_cast<uint8_t>(v);
  }
  *out = a;
  return true;
}

std::vector<uint8_t> CmdHello() { return EncodeFrame(false, kSystem, kSystemHello, {}); }
std::vector<uint8_t> CmdDiscover(uint8_t mode) {
  return EncodeFrame(false, kGap, kGapDiscover, Payload().U8(mode));
}
std::vector<uint8_t> CmdEndProcedure() { return EncodeFrame(false, kGap, kGapEndProcedure, {}); }
std::vector<uint8_t> CmdSetScanParameters(uint16_t interval, uint16_t window, bool active) {
  return EncodeFrame(false, kGap, kGapSetScanParameters,
                     Payload().U16(interval).U16(window).U8(active ? 1 : 0));
}
std::vector<uint8_t> CmdConnectDirect(const Address& a, uint8_t address_type, uint16_t interval_min,
                                      uint16_t interval_max, uint16_t timeout, uint16_t latency) {
  return EncodeFrame(false, kGap, kGapConnectDirect,
                     Payload()
                         .Bytes(a.data(), a.size())
                         .U8(address_type)
                         .U16(interval_min)
                         .U16(interval_max)
                         .U16(timeout)
                         .U16(latency));
}
std::vector<uint8_t> CmdDisconnect(uint8_t connection) {
  return EncodeFrame(false, kConnection, kConnectionDisconnect, Payload().U8(connection));
}
std::vector<uint8_t> CmdGetRssi(uint8_t connection) {
  return EncodeFrame(false, kConnection, kConnectionGetRssi, Payload().U8(connection));
}
std::vector<uint8_t> CmdFindInformation(uint8_t connection, uint16_t start, uint16_t end) {
  return EncodeFrame(false, kAttClient, kAttFindInformation,
                     Payload().U8(connection).U16(start).U16(end));
}
std::vector<uint8_t> CmdReadByHandle(uint8_t connection, uint16_t handle) {
  return EncodeFrame(false, kAttClient, kAttReadByHandle, Payload().U8(connection).U16(handle));
}
std::vector<uint8_t> CmdAttributeWrite(uint8_t connection, uint16_t handle, const uint8_t* data,
                                       std::size_t n) {
  return EncodeFrame(false, kAttClient, kAttAttributeWrite,
                     Payload().U8(connection).U16(handle).Array(data, n));
}

namespace {
bool Is(const Frame& f, bool event, uint8_t cls, uint8_t id) {
  return f.event == event && f.cls == cls && f.id == id &&
         LayoutFits(Direction::kFromDongle, event, cls, id, f.payload.data(), f.length);
}
}  // namespace

bool Decode(const Frame& f, ScanResponse* out) {
  if (!Is(f, true, kGap, kEvtGapScanResponse) || f.payload[10] > out->data.size()) return false;
  const uint8_t* p = f.payload.data();
  out->rssi = static_cast<int8_t>(p[0]);
  out->packet_type = p[1];
  for (int i = 0; i < 6; ++i) out->sender[static_cast<std::size_t>(i)] = p[2 + i];
  out->address_type = p[8];
  out->bond = p[9];
  out->data_size = p[10];
  for (std::size_t i = 0; i < out->data_size; ++i) out->data[i] = p[11 + i];
  return true;
}
bool Decode(const Frame& f, ConnectionStatus* out) {
  if (!Is(f, true, kConnection, kEvtConnectionStatus)) return false;
  const uint8_t* p = f.payload.data();
  out->connection = p[0];
  out->flags = p[1];
  for (int i = 0; i < 6; ++i) out->address[static_cast<std::size_t>(i)] = p[2 + i];
  out->address_type = p[8];
  out->interval = U16(p + 9);
  out->timeout = U16(p + 11);
  out->latency = U16(p + 13);
  out->bonding = p[15];
  return true;
}
bool Decode(const Frame& f, Disconnected* out) {
  if (!Is(f, true, kConnection, kEvtConnectionDisconnected)) return false;
  out->connection = f.payload[0];
  out->reason = U16(&f.payload[1]);
  return true;
}
bool Decode(const Frame& f, ProcedureCompleted* out) {
  if (!Is(f, true, kAttClient, kEvtAttProcedureCompleted)) return false;
  out->connection = f.payload[0];
  out->result = U16(&f.payload[1]);
  out->handle = U16(&f.payload[3]);
  return true;
}
bool Decode(const Frame& f, InformationFound* out) {
  if (!Is(f, true, kAttClient, kEvtAttFindInformationFound)) return false;
  const uint8_t n = f.payload[3];
  if (n != 2 && n != 16) return false;
  out->connection = f.payload[0];
  out->handle = U16(&f.payload[1]);
  out->uuid_size = n;
  out->uuid = {};
  for (std::size_t i = 0; i < n; ++i) out->uuid[i] = f.payload[4 + i];
  return true;
}
bool Decode(const Frame& f, AttributeValue* out) {
  if (!Is(f, true, kAttClient, kEvtAttAttributeValue)) return false;
  out->connection = f.payload[0];
  out->handle = U16(&f.payload[1]);
  out->type = f.payload[3];
  out->size = f.payload[4];
  out->value = &f.payload[5];
  return true;
}
bool DecodeResult(const Frame& f, Result* out) {
  if (f.event ||
      !LayoutFits(Direction::kFromDongle, false, f.cls, f.id, f.payload.data(), f.length))
    return false;
  if (f.length == 0) {  // system_hello: no result field
    out->result = 0;
    return true;
  }
  if (f.length == 2) {  // gap: result
    out->result = U16(f.payload.data());
    return true;
  }
  if (f.length != 3) return false;
  if (f.cls == kGap) {  // connect_direct: result, connection
    out->result = U16(f.payload.data());
    out->connection = f.payload[2];
  } else {  // connection / attclient: connection, result
    out->connection = f.payload[0];
    out->result = U16(&f.payload[1]);
  }
  return true;
}

bool DecodeRssi(const Frame& f, uint8_t* connection, int8_t* rssi) {
  if (f.event || f.cls != kConnection || f.id != kConnectionGetRssi || f.length != 2) return false;
  *connection = f.payload[0];
  *rssi = static_cast<int8_t>(f.payload[1]);
  return true;
}

namespace {
// Calls fn(type, data, size) per AD structure; stops at a malformed one.
template <class Fn>
void ForEachAd(const uint8_t* data, std::size_t n, Fn fn) {
  std::size_t i = 0;
  while (i < n) {
    const std::size_t len = data[i];
    if (len == 0 || i + 1 + len > n) return;
    fn(data[i + 1], data + i + 2, len - 1);
    i += 1 + len;
  }
}
}  // namespace

bool AdvertisesUuid(const uint8_t* data, std::size_t n, const std::array<uint8_t, 16>& uuid) {
  bool found = false;
  ForEachAd(data, n, [&](uint8_t type, const uint8_t* p, std::size_t len) {
    if (type != 0x06 && type != 0x07) return;
    for (std::size_t k = 0; k + 16 <= len; k += 16) {
      bool eq = true;
      for (std::size_t b = 0; b < 16; ++b) eq = eq && p[k + b] == uuid[b];
      found = found || eq;
    }
  });
  return found;
}

bool AdvertisedName(const uint8_t* data, std::size_t n, std::string* name) {
  bool found = false;
  ForEachAd(data, n, [&](uint8_t type, const uint8_t* p, std::size_t len) {
    if (type != 0x08 && type != 0x09) return;
    name->assign(reinterpret_cast<const char*>(p), len);
    found = true;
  });
  return found;
}

}  // namespace tonus::bgapi
