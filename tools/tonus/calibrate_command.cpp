// tonus calibrate: Kbar_J and c(p) of the proposed stiffness model from perturbation trials
// (spec §4.2, §2.9; thesis §4.1.3). The thesis' estimator (eq. 4.4 + 4.11 + 4.17) is the default;
// the fit report (Ceres solves, per-level gains, in-sample and leave-one-posture-out errors of
// every estimator, warnings) goes into the calibration's `fit:` mapping and to the terminal.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <iostream>
#include <optional>
#include <sstream>

#include "calibration/calibration_file.hpp"
#include "core/csv.hpp"
#include "core/text_file.hpp"
#include "fitting/calibrate.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {
namespace {

struct CalibrateArgs {
  std::string trials;
  std::string positions;
  std::string arm;
  std::string subject;
  std::string output;
  std::string report;
  std::string label;
  std::string postures = "thesis";
  std::vector<int> exclude_postures;
  std::vector<std::size_t> exclude_lines;
  std::string duplicates = "keep";
  std::string endpoint = "palm";
  bool symmetrise = false;
  bool fit_p0 = false;
  bool no_lopo = false;
  bool quiet = false;
  double ridge = 1.0;
};

// ARM.yaml: `arm:` mapping (or the same fields at the root) with the calibration file's field
// names, or `height` [m] and `body_mass` [kg] for the spec §2.2 anthropometry.
arm::ArmParameters LoadArm(const std::string& path, std::string* source) {
  YAML::Node root;
  try {
    root = YAML::Load(core::ReadTextFile(path));
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const YAML::Node a = root["arm"] ? root["arm"] : root;
  if (!a.IsMap()) throw std::runtime_error(path + ": field 'arm': expected a mapping");
  // Unknown keys are refused: a misspelt length would otherwise silently keep the default.
  const bool anthropometric = a["height"] || a["body_mass"];
  const std::vector<std::string> known =
      anthropometric ? std::vector<std::string>{"height", "body_mass"}
                     : std::vector<std::string>{
                           "upper_arm_length", "upper_arm_mass", "upper_arm_com", "forearm_length",
                           "forearm_mass",     "forearm_com",    "hand_length"};
  if (root["arm"])
    for (const auto& kv : root)
      if (kv.first.Scalar() != "arm")
        throw std::runtime_error(path + ":" + std::to_string(kv.first.Mark().line + 1) +
                                 ": field '" + kv.first.Scalar() +
                                 "': unknown key (expected only 'arm:')");
  for (const auto& kv : a) {
    const std::string key = kv.first.Scalar();
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw std::runtime_error(path + ":" + std::to_string(kv.first.Mark().line + 1) +
                               ": field 'arm." + key + "': unknown key (expected " + list + ")");
    }
  }
  auto number = [&](const char* key) {
    if (!a[key]) throw std::runtime_error(path + ": field 'arm." + std::string(key) + "': missing");
    try {
      return a[key].as<double>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(path + ":" + std::to_string(a[key].Mark().line + 1) +
                               ": field 'arm." + key + "': expected a number");
    }
  };
  arm::ArmParameters arm;
  if (anthropometric) {
    arm = arm::ArmParameters::FromAnthropometry(number("height"), number("body_mass"));
    *source = "spec §2.2 anthropometry for height " + std::to_string(arm.upper_arm_length / 0.186) +
              " m and the body mass of " + path;
  } else {
    arm.upper_arm_length = number("upper_arm_length");
    arm.forearm_length = number("forearm_length");
    arm.hand_length = number("hand_length");
    arm.upper_arm_mass = number("upper_arm_mass");
    arm.upper_arm_com = number("upper_arm_com");
    arm.forearm_mass = number("forearm_mass");
    arm.forearm_com = number("forearm_com");
    *source = "arm lengths, masses and COMs of " + path;
  }
  std::string why;
  if (!arm.IsValid(&why)) throw std::runtime_error(path + ": " + why);
  return arm;
}

int RunCalibrate(const CalibrateArgs& args) {
  fitting::CalibrateInputs in;
  in.trials = fitting::ReadTrials(args.trials);
  if (!args.positions.empty()) {
    in.positions = fitting::ReadPositions(args.positions);
  } else if (!in.trials.has_q) {
    in.positions = fitting::ThesisLayout();
    in.positions->file = "the built-in thesis layout (= deploy/data/thesis_positions.csv)";
  }
  if (!args.arm.empty()) {
    in.arm = LoadArm(args.arm, &in.arm_source);
  }
  // The subject's calibration (tonus subject init, tonus mvc): its arm is fitted for, and its
  // subject: and emg: blocks are carried into the output (which may be the same file).
  std::optional<calibration::CalibrationFile> subject;
  if (!args.subject.empty()) {
    subject = calibration::LoadCalibration(args.subject);
    in.arm = subject->model.arm;
    in.arm_source = "the arm: of " + args.subject + " (tonus subject init)";
  }
  in.label = args.label;
  fitting::CalibrateOptions options;
  options.postures = args.postures;
  options.exclude_postures = args.exclude_postures;
  options.exclude_lines = args.exclude_lines;
  options.duplicates = fitting::ParseDuplicatePolicy(args.duplicates);
  options.symmetrise = args.symmetrise;
  options.fit_p0 = args.fit_p0;
  options.endpoint = args.endpoint == "wrist" ? arm::Endpoint::kWrist : arm::Endpoint::kPalm;
  options.cartesian_ridge = args.ridge;
  options.lopo = !args.no_lopo;
  const fitting::CalibrationResult result = fitting::Calibrate(in, options);
  if (!args.quiet) std::cout << result.report.Text();
  if (!args.report.empty()) {
    std::ostringstream md;
    md << "<!-- generated by: tonus calibrate --trials " << args.trials
       << (args.positions.empty() ? "" : " --positions " + args.positions) << " --postures "
       << args.postures << " --duplicates " << args.duplicates
       << (args.symmetrise ? " --symmetrise" : "") << " --ridge " << args.ridge << " -->\n"
       << result.report.ScoreTable();
    core::WriteFileAtomically(args.report, md.str());
  }
  calibration::CalibrationFile out = result.file;
  if (subject) {
    out.subject = subject->subject;
    out.emg = subject->emg;
    if (args.label.empty()) out.label = subject->label + "; fitted by tonus calibrate";
  }
  calibration::SaveCalibration(out, args.output);
  return 0;
}

CommandRunner Setup(CLI::App* app) {
  auto args = std::make_shared<CalibrateArgs>();
  app->add_option("--trials", args->trials,
                  "CSV posture,level,kxx,kxy,kyx,kyy (or 3x3 kxx..kzz) [,q1..q7] [,p] [,coc] "
                  "[,used_in_thesis]; N/m, rad")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--positions", args->positions,
                  "CSV posture,x,y[,z] hand positions [m, base frame] (default: the built-in "
                  "thesis layout, = deploy/data/thesis_positions.csv)")
      ->check(CLI::ExistingFile);
  app->add_option("--arm", args->arm,
                  "YAML: arm: {upper_arm_length, ..} as in a calibration, or {height, body_mass} "
                  "(default: spec §2.2 thesis subject)")
      ->check(CLI::ExistingFile);
  app->add_option("--subject", args->subject,
                  "the subject's calibration (tonus subject init): its arm is used and its "
                  "subject:/emg: blocks are kept in the output (may be the same file)")
      ->check(CLI::ExistingFile)
      ->excludes(app->get_option("--arm"));
  app->add_option("--output", args->output, "calibration YAML to write")->required();
  app->add_option("--report", args->report, "also write the in-sample/LOPO table (Markdown)");
  app->add_option("--label", args->label, "label of the calibration");
  app->add_option("--postures", args->postures,
                  "thesis (used_in_thesis = 1) | all | comma list, e.g. 2,3,5,6,7,10")
      ->capture_default_str();
  app->add_option("--exclude-postures", args->exclude_postures, "postures to leave out")
      ->delimiter(',');
  app->add_option("--exclude-lines", args->exclude_lines, "trials-file lines to leave out")
      ->delimiter(',');
  app->add_option("--duplicates", args->duplicates,
                  "exact duplicate matrices: keep (as the thesis) | drop (all copies) | error")
      ->check(CLI::IsMember({"keep", "drop", "error"}))
      ->capture_default_str();
  app->add_option("--endpoint", args->endpoint, "palm | wrist")
      ->check(CLI::IsMember({"palm", "wrist"}))
      ->capture_default_str();
  app->add_flag("--symmetrise", args->symmetrise,
                "fit (K + K^T)/2 instead of the matrices as printed");
  app->add_flag("--fit-p0", args->fit_p0, "also fit p0 in eq. 4.17");
  app->add_option("--ridge", args->ridge,
                  "ridge weight [1/m^2] of the Cartesian alternative estimator")
      ->capture_default_str();
  app->add_flag("--no-lopo", args->no_lopo, "skip the leave-one-posture-out scores");
  app->add_flag("--quiet", args->quiet, "do not print the report");
  app->footer(
      "p defaults to 2 level (both muscles at level m of MVC), COC to 100 level.\n"
      "Bad input exits 1 naming file, line and field; CAL.yaml is written only when complete.");
  return [args] { return RunCalibrate(*args); };
}

const bool kRegistered = RegisterCommand(
    "calibrate", "fit Kbar_J and c(p) of the proposed model to perturbation trials", Setup);

}  // namespace
}  // namespace tonus::cli
