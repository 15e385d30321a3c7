#pragma once
// `tonus calibrate` as a library function (spec §4.2, §2.9): trials + hand positions + arm ->
// a CalibrationFile whose every number says where it comes from, plus the fit-quality report.
//
// Steps: select rows (thesis selection by default) -> duplicate check -> postures (measured q,
// else the planar IK of the hand position) -> singularity check -> level check -> optional
// symmetrising -> eq. 4.4 -> eq. 4.11 per level -> eq. 4.17 -> alternatives and leave-one-posture-
// out (LOPO) scores.

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "fitting/fits.hpp"
#include "fitting/trials.hpp"

namespace tonus::fitting {

enum class DuplicatePolicy {
  kKeep,   // keep every row (reproduces the thesis, which used them), warn
  kDrop,   // drop every selected row of a duplicate group (which copy is genuine is unknown)
  kError,  // refuse the data
};
DuplicatePolicy ParseDuplicatePolicy(const std::string& name);  // keep | drop | error

struct CalibrateOptions {
  // "thesis": rows with used_in_thesis = 1 (every row if the column is absent); "all"; or a
  // comma-separated posture list, e.g. "2,3,5,6,7,10".
  std::string postures = "thesis";
  std::vector<int> exclude_postures;          // removed after the selection
  std::vector<std::size_t> exclude_lines;     // trials-file lines removed after the selection
  DuplicatePolicy duplicates = DuplicatePolicy::kKeep;
  bool symmetrise = false;   // fit (K + K^T)/2 instead of the matrices as printed
  bool fit_p0 = false;       // eq. 4.17 also fits p0 (else p0 = p of the minimum level)
  arm::Endpoint endpoint = arm::Endpoint::kPalm;
  double cartesian_ridge = 1.0;  // [1/m^2] of the Cartesian alternative (fits.hpp)
  bool lopo = true;              // compute the leave-one-posture-out scores

  bool IsValid(std::string* why) const;
};

struct CalibrateInputs {
  TrialTable trials;
  std::optional<PositionTable> positions;   // needed unless the trials carry q
  arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  std::string arm_source = "spec §2.2 anthropometry of the thesis subject (female, 1.635 m, 59 kg)";
  std::string label;
};

struct EstimatorScore {
  std::string name;
  std::string description;
  double in_sample = std::numeric_limits<double>::quiet_NaN();  // ||dK||_F / ||K||_F, all trials
  double lopo = std::numeric_limits<double>::quiet_NaN();       // same, each posture held out
  std::map<int, double> lopo_per_posture;
};

struct CalibrationReport {
  std::vector<std::string> warnings;        // each names file:line where it can
  std::vector<std::string> excluded;        // rows not used and why (file:line: reason)
  std::vector<FitTrial> trials;             // the fitted trials
  std::vector<std::size_t> trial_lines;     // their lines in the trials file
  std::vector<double> reach_residuals;      // [m] IK residual per trial (0 with measured q)
  std::vector<double> antisymmetry;         // ||K - K^T||_F / (2 ||K||_F) per trial, as printed
  std::vector<double> fit_residuals;        // default estimator, in-sample, per trial
  KbarFit kbar;
  std::vector<LevelGain> gains;             // eq. 4.11, levels above the minimum
  SizeIndexFit size_index;                  // eq. 4.17
  CartesianFit cartesian;
  SizeIndexFit cartesian_size_index;
  std::vector<EstimatorScore> scores;       // [0] is the default (thesis) estimator

  // The LOPO/in-sample table as Markdown.
  std::string ScoreTable() const;
  // A short human summary (solves, gains, warnings) for the terminal.
  std::string Text() const;
};

struct CalibrationResult {
  calibration::CalibrationFile file;
  CalibrationReport report;
};

// Throws core::InputError / std::runtime_error naming the trials-file row on invalid input.
CalibrationResult Calibrate(const CalibrateInputs& inputs, const CalibrateOptions& options);

}  // namespace tonus::fitting
