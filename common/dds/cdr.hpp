// CDR (de)serialization of every plain message exactly as it travels on the wire and as rosbag2
// stores it: 4-byte encapsulation header {0x00, 0x01, 0x00, 0x00} (CDR_LE, XCDR1 plain CDR,
// @final types), then the fields in IDL order, little endian, each aligned to its size relative
// to the end of the header. Padding bytes are zero (deterministic bags). Uses the types that
// fastddsgen generates, so it is byte-identical to what FastDdsTransport writes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "messages/messages.hpp"

namespace tonus::dds {

// Upper bound of the serialized size, bytes, header included (bounded strings at full length).
template <class Msg>
std::size_t MaxSerializedSize();

#define TONUS_DDS_DECLARE_CDR(T)                                                              \
  template <>                                                                                 \
  std::size_t MaxSerializedSize<msg::T>();                                                    \
  /* Writes into buffer[0, capacity); returns the size written, 0 when it does not fit. */    \
  std::size_t SerializeInto(const msg::T& m, uint8_t* buffer, std::size_t capacity) noexcept; \
  /* Reads a complete sample (header included); false with a reason on malformed data. */     \
  bool Deserialize(const uint8_t* data, std::size_t size, msg::T* out, std::string* why);
TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_DDS_DECLARE_CDR)
#undef TONUS_DDS_DECLARE_CDR

// Allocating convenience for tools and tests.
template <class Msg>
std::vector<uint8_t> Serialize(const Msg& m) {
  std::vector<uint8_t> out(MaxSerializedSize<Msg>(), 0);
  out.resize(SerializeInto(m, out.data(), out.size()));
  return out;
}

}  // namespace tonus::dds
