#include "messages/messages.hpp"

namespace tonus::msg {

bool operator==(const EmgSample& a, const EmgSample& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns &&
         a.armband == b.armband && a.seq == b.seq && a.emg == b.emg;
}
bool operator==(const ImuSample& a, const ImuSample& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns &&
         a.armband == b.armband && a.seq == b.seq && a.orientation == b.orientation &&
         a.accel == b.accel && a.gyro == b.gyro;
}
bool operator==(const RobotState& a, const RobotState& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns &&
         a.position == b.position && a.orientation == b.orientation &&
         a.linear_velocity == b.linear_velocity && a.wrench == b.wrench &&
         a.wrench_frame == b.wrench_frame;
}
bool operator==(const ArmPosture& a, const ArmPosture& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns && a.q == b.q &&
         a.r == b.r && a.l == b.l && a.alpha == b.alpha && a.elbow == b.elbow &&
         a.wrist == b.wrist && a.flags == b.flags && a.valid == b.valid;
}
bool operator==(const Coactivation& a, const Coactivation& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns && a.p == b.p &&
         a.coc == b.coc && a.envelope_biceps == b.envelope_biceps &&
         a.envelope_triceps == b.envelope_triceps && a.level == b.level && a.valid == b.valid;
}
bool operator==(const ArmStiffness& a, const ArmStiffness& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns && a.k == b.k &&
         a.has_6x6 == b.has_6x6 && a.k6 == b.k6 && a.c == b.c && a.p == b.p &&
         a.manipulability == b.manipulability && a.method == b.method && a.valid == b.valid &&
         a.degraded == b.degraded;
}
bool operator==(const ArmImpedance& a, const ArmImpedance& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns && a.m == b.m &&
         a.d == b.d && a.k == b.k && a.level == b.level && a.extrapolated == b.extrapolated &&
         a.valid == b.valid;
}
bool operator==(const AdmittanceCommand& a, const AdmittanceCommand& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns && a.m_d == b.m_d &&
         a.d_d == b.d_d && a.k_d == b.k_d && a.mode == b.mode && a.reason == b.reason &&
         a.stability_margin == b.stability_margin && a.passivity_margin == b.passivity_margin &&
         a.m_d_robot == b.m_d_robot && a.d_d_robot == b.d_d_robot && a.k_d_robot == b.k_d_robot;
}
bool operator==(const Calibration& a, const Calibration& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns &&
         a.upper_arm_length == b.upper_arm_length && a.forearm_length == b.forearm_length &&
         a.hand_length == b.hand_length && a.upper_arm_mass == b.upper_arm_mass &&
         a.upper_arm_com == b.upper_arm_com && a.forearm_mass == b.forearm_mass &&
         a.forearm_com == b.forearm_com && a.kbar_j == b.kbar_j && a.c1 == b.c1 && a.c2 == b.c2 &&
         a.p0 == b.p0 && a.version == b.version && a.label == b.label;
}

bool operator==(const ProcessStatus& a, const ProcessStatus& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns &&
         a.process == b.process && a.pid == b.pid && a.seq == b.seq && a.uptime_s == b.uptime_s &&
         a.exiting == b.exiting && a.exit_code == b.exit_code && a.published == b.published &&
         a.publish_failed == b.publish_failed && a.received == b.received &&
         a.dropped == b.dropped && a.sample_lost == b.sample_lost && a.unmatched == b.unmatched &&
         a.listener_errors == b.listener_errors && a.events_dropped == b.events_dropped &&
         a.inputs == b.inputs && a.outputs == b.outputs && a.invalid == b.invalid &&
         a.failures == b.failures;
}

bool operator==(const MyoStatus& a, const MyoStatus& b) {
  return a.stamp_ns == b.stamp_ns && a.source_stamp_ns == b.source_stamp_ns &&
         a.armband == b.armband && a.address == b.address && a.link == b.link &&
         a.battery == b.battery && a.rssi == b.rssi && a.seq == b.seq && a.exiting == b.exiting &&
         a.emg_rate_hz == b.emg_rate_hz && a.imu_rate_hz == b.imu_rate_hz &&
         a.emg_jitter_ms == b.emg_jitter_ms && a.emg_samples == b.emg_samples &&
         a.imu_samples == b.imu_samples && a.emg_missing == b.emg_missing &&
         a.imu_missing == b.imu_missing && a.gaps == b.gaps && a.malformed == b.malformed &&
         a.reconnects == b.reconnects && a.connect_failures == b.connect_failures;
}

std::string PostureFlagNames(uint32_t flags) {
  static constexpr struct {
    uint32_t bit;
    const char* name;
  } kNames[] = {
      {kPostureStaleUpperImu, "stale_upper_imu"},
      {kPostureStaleForearmImu, "stale_forearm_imu"},
      {kPostureNonUnitQuaternion, "non_unit_quaternion"},
      {kPostureNotFinite, "not_finite"},
      {kPostureWristAtReference, "wrist_at_reference"},
      {kPostureNotCalibrated, "not_calibrated"},
      {kPostureShoulderSingular, "shoulder_singular"},
      {kPostureElbowStraight, "elbow_straight"},
      {kPostureStaleRobotState, "stale_robot_state"},
  };
  std::string out;
  uint32_t known = 0;
  for (const auto& n : kNames) {
    known |= n.bit;
    if (flags & n.bit) {
      if (!out.empty()) out += ',';
      out += n.name;
    }
  }
  if (flags & ~known) {
    if (!out.empty()) out += ',';
    out += "unknown_bits_0x";
    static constexpr char kHex[] = "0123456789abcdef";
    const uint32_t rest = flags & ~known;
    for (int shift = 28; shift >= 0; shift -= 4) out += kHex[(rest >> shift) & 0xfu];
  }
  return out;
}

}  // namespace tonus::msg
