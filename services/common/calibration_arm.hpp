#pragma once
// The arm of a calibration message (rt/tonus/calibration): `base` with the calibration's segment
// lengths, masses and centres of mass (every service that draws or models the arm takes them
// from there). The caller checks the result (arm::ArmParameters::IsValid) before using it.

#include "arm/arm_parameters.hpp"
#include "messages/messages.hpp"

namespace tonus::service {

inline arm::ArmParameters ArmOfCalibration(arm::ArmParameters base, const msg::Calibration& c) {
  base.upper_arm_length = c.upper_arm_length;
  base.forearm_length = c.forearm_length;
  base.hand_length = c.hand_length;
  base.upper_arm_mass = c.upper_arm_mass;
  base.upper_arm_com = c.upper_arm_com;
  base.forearm_mass = c.forearm_mass;
  base.forearm_com = c.forearm_com;
  return base;
}

}  // namespace tonus::service
