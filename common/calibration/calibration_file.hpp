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
//   subject: {height, body_mass,      # optional (tonus subject init): m, kg the arm came from
//             measured: [..]}         # the arm fields measured on the subject (others: spec §2.2)
//   emg: {biceps_channel, triceps_channel,   # optional (tonus mvc): 0-based Myo channels
//         mvc_biceps, mvc_triceps,           # counts, mean envelope at MVC (emg::ComputeMvc)
//         rest_biceps, rest_triceps,         # counts, rest floor (emg::ComputeRestLevel)
//         recording: text, quality: {...}}   # where they come from; the report, kept as written
//
// Loading validates every field and throws CalibrationError naming the file, the field (dotted
// path) and, where yaml-cpp knows it, the line.

#include <optional>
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
  double level = 0.0;  // nominal co-activation level (fraction of maximum)
  double p = 0.0;      // co-activation index p used for it
  arm::JointVector q = arm::JointVector::Zero();  // [rad]
  double reach_residual = 0.0;                    // [m] IK residual of the trial's hand position
  double fit_residual = 0.0;  // relative error ||K_pred - K_meas||_F / ||K_meas||_F
};

// The subject the arm block was made for (tonus subject init; docs/subject.md).
struct SubjectRecord {
  double height = 0.0;                // m, stature
  double body_mass = 0.0;             // kg
  std::vector<std::string> measured;  // arm fields measured on the subject (e.g.
                                      // upper_arm_length); the others from spec §2.2
};

// The subject's EMG calibration (tonus mvc): the one place a subject's channels, MVC and rest
// floor live (docs/emg.md); the coactivation service takes them from here when present.
struct EmgCalibration {
  int biceps_channel = 7;     // 0-based Myo channel (CSV column emg<c+1>)
  int triceps_channel = 0;    // 0-based
  double mvc_biceps = 0.0;    // counts, mean envelope over the MVC contraction (> 0)
  double mvc_triceps = 0.0;   // counts
  double rest_biceps = 0.0;   // counts, rest floor (>= 0, < MVC)
  double rest_triceps = 0.0;  // counts
  std::string recording;      // the calibration recording they come from
  std::string quality_yaml;   // the `quality:` mapping as YAML text (emitted as is), may be empty
  bool IsValid(std::string* why) const;  // names emg.<field> and value
};

struct CalibrationFile {
  std::string label;
  std::string source;
  stiffness::ProposedModel model;  // arm, kbar_j, c1/c2/p0, endpoint
  std::vector<TrialRecord> trials;
  std::string fit_yaml;  // the `fit:` mapping as YAML text (emitted as is), may be empty
  std::optional<SubjectRecord> subject;
  std::optional<EmgCalibration> emg;
};

CalibrationFile LoadCalibration(const std::string& path);
CalibrationFile ParseCalibration(const std::string& yaml_text, const std::string& name);
std::string EmitCalibration(const CalibrationFile& calibration);
// Writes atomically (never a partial file in place of a good one).
void SaveCalibration(const CalibrationFile& calibration, const std::string& path);

}  // namespace tonus::calibration
