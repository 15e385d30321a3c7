#pragma once
// The calibration file: everything the stiffness estimator needs (spec §4.2), as YAML in SI units.
//
//   format: tonus-calibration/1
//   label: free text                  # what this calibration is
//   source: free text                 # where every number comes from
//   arm: {upper_arm_length, forearm_length, hand_length,      # m
//         upper_arm_mass, forearm_mass,                       # kg (forearm includes the hand)
//         upper_arm_com, forearm_com}                         # m from shoulder / elbow
//   endpoint: palm | wrist            # optional, default palm
//   kbar_j: 7 rows of 7               # N m/rad, joint stiffness at minimum activity
//   c1: .., c2: .., p0: ..            # size-adjusting index c(p), spec §2.6
//   trials: [...]                     # optional: the fit's trial postures and residuals
//   fit: {...}                        # optional: the fit report, kept as written
//
// Loading validates every field and throws CalibrationError naming the file, the field (dotted
// path) and, where yaml-cpp knows it, the line.

#include <stdexcept>
#include <string>
#include <vector>

#include "stiffness/proposed_model.hpp"

namespace tonus::calibration {

class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One trial posture used by a fit (written by `tonus calibrate`, informational when loading).
struct TrialRecord {
  int posture = 0;
  double level = 0.0;          // nominal co-activation level (fraction of maximum)
  double p = 0.0;              // co-activation index p used for it
  arm::JointVector q = arm::JointVector::Zero();  // [rad]
  double reach_residual = 0.0;  // [m] IK residual of the trial's hand position
  double fit_residual = 0.0;    // relative error ||K_pred - K_meas||_F / ||K_meas||_F
};

struct CalibrationFile {
  std::string label;
  std::string source;
  stiffness::ProposedModel model;  // arm, kbar_j, c1/c2/p0, endpoint
  std::vector<TrialRecord> trials;
  std::string fit_yaml;  // the `fit:` mapping as YAML text (emitted as is), may be empty
};

CalibrationFile LoadCalibration(const std::string& path);
CalibrationFile ParseCalibration(const std::string& yaml_text, const std::string& name);
std::string EmitCalibration(const CalibrationFile& calibration);
// Writes atomically (never a partial file in place of a good one).
void SaveCalibration(const CalibrationFile& calibration, const std::string& path);

}  // namespace tonus::calibration
