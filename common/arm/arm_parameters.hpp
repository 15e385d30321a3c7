#pragma once
// Segment lengths, masses and centres of mass of the 7-DOF arm model (spec §2.2).

#include <string>

namespace tonus::arm {

// Anthropometric defaults (spec §2.2). Lengths from stature (Drillis & Contini), masses and
// centre-of-mass ratios from body mass (Dempster, as tabulated by Winter). One table only: the
// gravity term depends on the COM ratios, and de Leva's upper-arm ratio (0.575) differs.
struct Anthropometry {
  static constexpr double kUpperArmPerHeight = 0.186;  // upper arm length / stature
  static constexpr double kForearmPerHeight = 0.146;   // forearm length / stature
  static constexpr double kHandPerHeight = 0.108;      // hand length / stature
  static constexpr double kPalmCentrePerHand = 0.5;    // l_h / hand length (wrist -> palm centre)
  static constexpr double kUpperArmMassRatio = 0.028;  // upper arm mass / body mass
  static constexpr double kUpperArmComRatio = 0.436;   // COM from shoulder / upper arm length
  static constexpr double kForearmHandMassRatio = 0.022;  // forearm + hand mass / body mass
  static constexpr double kForearmHandComRatio = 0.682;   // COM from elbow / forearm length
  // The thesis' subject (spec §2.2): female, 1.635 m, 59 kg.
  static constexpr double kThesisHeight = 1.635;   // m
  static constexpr double kThesisBodyMass = 59.0;  // kg
};

struct ArmParameters {
  double upper_arm_length = 0.0;  // l_u [m], shoulder centre -> elbow centre
  double forearm_length = 0.0;    // l_l [m], elbow centre -> wrist centre
  double hand_length = 0.0;       // l_h [m], wrist centre -> palm centre (DH row 7 a-offset)
  double upper_arm_mass = 0.0;    // [kg]
  double upper_arm_com = 0.0;     // [m] from the shoulder along the upper arm
  double forearm_mass = 0.0;      // [kg], forearm including the hand (lumped, as the thesis)
  double forearm_com = 0.0;       // [m] from the elbow along the forearm

  // Every length and mass from stature [m] and body mass [kg] with the spec §2.2 ratios.
  static ArmParameters FromAnthropometry(double height_m, double body_mass_kg);
  // The thesis' subject; the default of every tool until a calibration says otherwise.
  static ArmParameters ThesisSubject();

  // Lengths and masses finite and > 0, COMs within their segments. `why` names field and value.
  bool IsValid(std::string* why) const;
  // Segment lengths within a generous adult range (stature ~1.1-2.4 m at the spec §2.2 ratios):
  // upper arm 0.15-0.50 m, forearm 0.12-0.40 m, palm offset 0.02-0.15 m. A 3 m upper arm is a
  // unit slip (mm, cm) that would put every elbow and wrist off silently. `why` names the field.
  bool IsHumanSized(std::string* why) const;
};

}  // namespace tonus::arm
