// Plain <-> fastddsgen-generated type conversion. Internal to common/dds (includes generated
// headers); services never include it.
#pragma once

#include "AdmittanceCommand_.h"
#include "ArmImpedance_.h"
#include "ArmPosture_.h"
#include "ArmStiffness_.h"
#include "Calibration_.h"
#include "Coactivation_.h"
#include "EmgSample_.h"
#include "ImuSample_.h"
#include "MyoStatus_.h"
#include "ProcessStatus_.h"
#include "RobotState_.h"
#include "messages/messages.hpp"

namespace tonus::dds {

template <class Msg>
struct DdsTypeOf;
#define TONUS_DDS_TYPE_OF(T)      \
  template <>                     \
  struct DdsTypeOf<msg::T> {      \
    using type = msg::dds_::T##_; \
  };
TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_DDS_TYPE_OF)
#undef TONUS_DDS_TYPE_OF

#define TONUS_DDS_DECLARE_CONVERT(T)                           \
  void ToDds(const msg::T& in, msg::dds_::T##_* out) noexcept; \
  void FromDds(const msg::dds_::T##_& in, msg::T* out) noexcept;
TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_DDS_DECLARE_CONVERT)
#undef TONUS_DDS_DECLARE_CONVERT

}  // namespace tonus::dds
