#include "dds/cdr.hpp"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <cstring>
#include <exception>

#include "dds/convert.hpp"
#include "messages/topics.hpp"

namespace tonus::dds {

namespace {

template <class Msg>
std::size_t SerializeImpl(const Msg& m, uint8_t* buffer, std::size_t capacity) noexcept {
  using D = typename DdsTypeOf<Msg>::type;
  try {
    D d;
    ToDds(m, &d);
    const std::size_t need = 4 + D::getCdrSerializedSize(d);
    if (need > capacity) return 0;
    std::memset(buffer, 0, need);  // zero padding: identical bytes for identical messages
    eprosima::fastcdr::FastBuffer fb(reinterpret_cast<char*>(buffer), capacity);
    eprosima::fastcdr::Cdr cdr(fb, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS,
                               eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.serialize_encapsulation();
    d.serialize(cdr);
    return cdr.getSerializedDataLength();
  } catch (...) {
    return 0;
  }
}

template <class Msg>
bool DeserializeImpl(const uint8_t* data, std::size_t size, Msg* out, std::string* why) {
  using D = typename DdsTypeOf<Msg>::type;
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (size < 4)
    return fail("CDR sample of " + std::to_string(size) +
                " bytes: shorter than the 4-byte encapsulation header");
  if (data[0] != 0x00 || (data[1] != 0x00 && data[1] != 0x01))
    return fail("CDR encapsulation 0x" + std::to_string(data[0]) + "," + std::to_string(data[1]) +
                " is not CDR_BE (0x0000) or CDR_LE (0x0001): only XCDR1 plain CDR is supported");
  try {
    D d;
    eprosima::fastcdr::FastBuffer fb(reinterpret_cast<char*>(const_cast<uint8_t*>(data)), size);
    eprosima::fastcdr::Cdr cdr(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                               eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    d.deserialize(cdr);
    FromDds(d, out);
    return true;
  } catch (const std::exception& e) {
    return fail(std::string("CDR sample of ") + std::to_string(size) + " bytes for " +
                std::string(msg::MessageTraits<Msg>::kName) + " is malformed: " + e.what());
  }
}

}  // namespace

#define TONUS_DDS_DEFINE_CDR(T)                                                                \
  template <>                                                                                  \
  std::size_t MaxSerializedSize<msg::T>() {                                                    \
    return 4 + msg::dds_::T##_::getMaxCdrSerializedSize();                                     \
  }                                                                                            \
  std::size_t SerializeInto(const msg::T& m, uint8_t* buffer, std::size_t capacity) noexcept { \
    return SerializeImpl(m, buffer, capacity);                                                 \
  }                                                                                            \
  bool Deserialize(const uint8_t* data, std::size_t size, msg::T* out, std::string* why) {     \
    return DeserializeImpl(data, size, out, why);                                              \
  }
TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_DDS_DEFINE_CDR)

}  // namespace tonus::dds
