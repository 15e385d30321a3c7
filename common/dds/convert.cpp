#include "dds/convert.hpp"

namespace tonus::dds {

// Field lists in IDL order. F: plain field, S: bounded string.
#define TONUS_FIELDS_EmgSample(F, S) F(stamp_ns) F(source_stamp_ns) F(armband) F(seq) F(emg)
#define TONUS_FIELDS_ImuSample(F, S) \
  F(stamp_ns) F(source_stamp_ns) F(armband) F(seq) F(orientation) F(accel) F(gyro)
#define TONUS_FIELDS_RobotState(F, S) \
  F(stamp_ns)                         \
  F(source_stamp_ns) F(position) F(orientation) F(linear_velocity) F(wrench) F(wrench_frame)
#define TONUS_FIELDS_ArmPosture(F, S) \
  F(stamp_ns) F(source_stamp_ns) F(q) F(r) F(l) F(alpha) F(elbow) F(wrist) F(flags) F(valid)
#define TONUS_FIELDS_Coactivation(F, S) \
  F(stamp_ns)                           \
  F(source_stamp_ns) F(p) F(coc) F(envelope_biceps) F(envelope_triceps) F(level) F(valid)
#define TONUS_FIELDS_ArmStiffness(F, S) \
  F(stamp_ns)                           \
  F(source_stamp_ns)                    \
  F(k) F(has_6x6) F(k6) F(c) F(p) F(manipulability) F(method) F(valid) F(degraded)
#define TONUS_FIELDS_ArmImpedance(F, S) \
  F(stamp_ns) F(source_stamp_ns) F(m) F(d) F(k) F(level) F(extrapolated) F(valid)
#define TONUS_FIELDS_AdmittanceCommand(F, S)                                           \
  F(stamp_ns)                                                                          \
  F(source_stamp_ns)                                                                   \
  F(m_d)                                                                               \
  F(d_d) F(k_d) F(mode) S(reason) F(stability_margin) F(passivity_margin) F(m_d_robot) \
      F(d_d_robot) F(k_d_robot)
#define TONUS_FIELDS_Calibration(F, S)                                                \
  F(stamp_ns)                                                                         \
  F(source_stamp_ns)                                                                  \
  F(upper_arm_length)                                                                 \
  F(forearm_length) F(hand_length) F(upper_arm_mass) F(upper_arm_com) F(forearm_mass) \
      F(forearm_com) F(kbar_j) F(c1) F(c2) F(p0) F(version) S(label)

#define TONUS_FIELDS_ProcessStatus(F, S)                                                       \
  F(stamp_ns)                                                                                  \
  F(source_stamp_ns)                                                                           \
  S(process)                                                                                   \
  F(pid) F(seq) F(uptime_s) F(exiting) F(exit_code) F(published) F(publish_failed) F(received) \
      F(dropped) F(sample_lost) F(unmatched) F(listener_errors) F(events_dropped) F(inputs)    \
          F(outputs) F(invalid) F(failures)

#define TONUS_FIELDS_MyoStatus(F, S)                                                       \
  F(stamp_ns)                                                                              \
  F(source_stamp_ns)                                                                       \
  F(armband)                                                                               \
  S(address) F(link) F(battery) F(rssi) F(seq) F(exiting) F(emg_rate_hz) F(imu_rate_hz)    \
      F(emg_jitter_ms) F(emg_samples) F(imu_samples) F(emg_missing) F(imu_missing) F(gaps) \
          F(malformed) F(reconnects) F(connect_failures)

#define TONUS_TO_F(f) out->f() = in.f;
#define TONUS_TO_S(f) out->f() = in.f.data.data();
#define TONUS_FROM_F(f) out->f = in.f();
#define TONUS_FROM_S(f) out->f.Set(in.f().c_str());

#define TONUS_DDS_DEFINE_CONVERT(T)                               \
  void ToDds(const msg::T& in, msg::dds_::T##_* out) noexcept {   \
    TONUS_FIELDS_##T(TONUS_TO_F, TONUS_TO_S)                      \
  }                                                               \
  void FromDds(const msg::dds_::T##_& in, msg::T* out) noexcept { \
    TONUS_FIELDS_##T(TONUS_FROM_F, TONUS_FROM_S)                  \
  }
TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_DDS_DEFINE_CONVERT)

}  // namespace tonus::dds
