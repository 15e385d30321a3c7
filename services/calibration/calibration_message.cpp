#include "services/calibration/calibration_message.hpp"

#include <string>

namespace tonus::calibration {

msg::Calibration ToMessage(const CalibrationFile& calibration, int64_t stamp_ns, uint32_t version) {
  const stiffness::ProposedModel& model = calibration.model;
  if (model.options.endpoint != arm::Endpoint::kPalm)
    throw CalibrationError("calibration '" + calibration.label +
                           "': endpoint = wrist cannot be published: msg::Calibration has no "
                           "endpoint field and its readers assume palm");
  std::string why;
  if (!model.IsValid(&why))
    throw CalibrationError("calibration '" + calibration.label + "': invalid model: " + why);

  msg::Calibration m;
  m.stamp_ns = stamp_ns;
  m.source_stamp_ns = stamp_ns;
  m.upper_arm_length = model.arm.upper_arm_length;
  m.forearm_length = model.arm.forearm_length;
  m.hand_length = model.arm.hand_length;
  m.upper_arm_mass = model.arm.upper_arm_mass;
  m.upper_arm_com = model.arm.upper_arm_com;
  m.forearm_mass = model.arm.forearm_mass;
  m.forearm_com = model.arm.forearm_com;
  for (int i = 0; i < arm::kNumJoints; ++i)
    for (int j = 0; j < arm::kNumJoints; ++j)
      m.kbar_j[static_cast<std::size_t>(i * arm::kNumJoints + j)] = model.kbar_j(i, j);
  m.c1 = model.size_index.c1;
  m.c2 = model.size_index.c2;
  m.p0 = model.size_index.p0;
  m.version = version;
  m.label.Set(calibration.label);  // truncated to 127 characters (informational text)
  return m;
}

CalibrationFile FromMessage(const msg::Calibration& m) {
  CalibrationFile calibration;
  calibration.label = m.label.Str();
  stiffness::ProposedModel& model = calibration.model;
  model.arm.upper_arm_length = m.upper_arm_length;
  model.arm.forearm_length = m.forearm_length;
  model.arm.hand_length = m.hand_length;
  model.arm.upper_arm_mass = m.upper_arm_mass;
  model.arm.upper_arm_com = m.upper_arm_com;
  model.arm.forearm_mass = m.forearm_mass;
  model.arm.forearm_com = m.forearm_com;
  for (int i = 0; i < arm::kNumJoints; ++i)
    for (int j = 0; j < arm::kNumJoints; ++j)
      model.kbar_j(i, j) = m.kbar_j[static_cast<std::size_t>(i * arm::kNumJoints + j)];
  model.size_index.c1 = m.c1;
  model.size_index.c2 = m.c2;
  model.size_index.p0 = m.p0;
  model.options.endpoint = arm::Endpoint::kPalm;
  return calibration;
}

}  // namespace tonus::calibration
