#include "arm/arm_parameters.hpp"

#include <cmath>
#include <sstream>

namespace tonus::arm {

ArmParameters ArmParameters::FromAnthropometry(double height_m, double body_mass_kg) {
  using A = Anthropometry;
  ArmParameters p;
  p.upper_arm_length = A::kUpperArmPerHeight * height_m;
  p.forearm_length = A::kForearmPerHeight * height_m;
  p.hand_length = A::kPalmCentrePerHand * A::kHandPerHeight * height_m;
  p.upper_arm_mass = A::kUpperArmMassRatio * body_mass_kg;
  p.upper_arm_com = A::kUpperArmComRatio * p.upper_arm_length;
  p.forearm_mass = A::kForearmHandMassRatio * body_mass_kg;
  p.forearm_com = A::kForearmHandComRatio * p.forearm_length;
  return p;
}

ArmParameters ArmParameters::ThesisSubject() {
  return FromAnthropometry(Anthropometry::kThesisHeight, Anthropometry::kThesisBodyMass);
}

bool ArmParameters::IsValid(std::string* why) const {
  auto fail = [why](const char* field, double value, const char* rule) {
    if (why) {
      std::ostringstream s;
      s << "arm." << field << " = " << value << " " << rule;
      *why = s.str();
    }
    return false;
  };
  const struct {
    const char* name;
    double value;
  } positive[] = {{"upper_arm_length", upper_arm_length},
                  {"forearm_length", forearm_length},
                  {"hand_length", hand_length},
                  {"upper_arm_mass", upper_arm_mass},
                  {"forearm_mass", forearm_mass}};
  for (const auto& f : positive)
    if (!std::isfinite(f.value) || f.value <= 0.0) return fail(f.name, f.value, "must be > 0");
  if (!std::isfinite(upper_arm_com) || upper_arm_com < 0.0 || upper_arm_com > upper_arm_length)
    return fail("upper_arm_com", upper_arm_com, "must lie within [0, upper_arm_length]");
  // The forearm COM may lie beyond the wrist when the hand is heavy, but not beyond the palm.
  if (!std::isfinite(forearm_com) || forearm_com < 0.0 ||
      forearm_com > forearm_length + hand_length)
    return fail("forearm_com", forearm_com, "must lie within [0, forearm_length + hand_length]");
  return true;
}

bool ArmParameters::IsHumanSized(std::string* why) const {
  const struct {
    const char* name;
    double value, low, high;  // m
  } lengths[] = {{"upper_arm_length", upper_arm_length, 0.15, 0.50},
                 {"forearm_length", forearm_length, 0.12, 0.40},
                 {"hand_length", hand_length, 0.02, 0.15}};
  for (const auto& l : lengths)
    if (!(l.value >= l.low && l.value <= l.high)) {
      if (why) {
        std::ostringstream s;
        s << "arm." << l.name << " = " << l.value << " m is outside the human range [" << l.low
          << ", " << l.high << "] m";
        *why = s.str();
      }
      return false;
    }
  return true;
}

}  // namespace tonus::arm
