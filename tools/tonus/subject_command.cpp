// tonus subject init: the arm block of a new subject's calibration (issue 14, docs/subject.md).
// The arm comes from stature and body mass (spec §2.2), with measured segment lengths replacing
// the anthropometric ones; it is written once into the subject's calibration, which every service
// then reads (the posture included). Kbar_J, c1, c2, p0 are the base calibration's (the thesis
// subject's by default) until `tonus calibrate --subject` fits the subject's own.

#include <filesystem>
#include <iostream>
#include <sstream>

#include "calibration/calibration_file.hpp"
#include "core/layout.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {
namespace {

namespace fs = std::filesystem;

struct SubjectInitArgs {
  double height = 0.0;                  // m
  double body_mass = 0.0;               // kg
  std::vector<double> segment_lengths;  // m: upper arm, forearm, palm offset
  double upper_arm_length = 0.0, forearm_length = 0.0, palm_offset = 0.0;  // m, 0 = not given
  std::string base;
  std::string output;
  std::string label;
  bool force = false;
};

std::string Number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// The arm of the subject: spec §2.2 from height and mass, measured lengths replacing those
// ratios; each centre of mass keeps its Winter ratio of the (measured) segment length.
arm::ArmParameters SubjectArm(const SubjectInitArgs& a, std::vector<std::string>* measured) {
  arm::ArmParameters arm = arm::ArmParameters::FromAnthropometry(a.height, a.body_mass);
  double upper = a.upper_arm_length, fore = a.forearm_length, palm = a.palm_offset;
  if (!a.segment_lengths.empty()) {
    if (a.segment_lengths.size() != 3)
      throw std::invalid_argument("--segment-lengths: expected 3 values UPPER,FORE,PALM (m), got " +
                                  std::to_string(a.segment_lengths.size()));
    if (upper > 0.0 || fore > 0.0 || palm > 0.0)
      throw std::invalid_argument(
          "--segment-lengths and --upper-arm-length/--forearm-length/--palm-offset exclude each "
          "other");
    upper = a.segment_lengths[0];
    fore = a.segment_lengths[1];
    palm = a.segment_lengths[2];
  }
  using A = arm::Anthropometry;
  if (upper != 0.0) {
    arm.upper_arm_length = upper;
    arm.upper_arm_com = A::kUpperArmComRatio * upper;
    measured->push_back("upper_arm_length");
  }
  if (fore != 0.0) {
    arm.forearm_length = fore;
    arm.forearm_com = A::kForearmHandComRatio * fore;
    measured->push_back("forearm_length");
  }
  if (palm != 0.0) {
    arm.hand_length = palm;
    measured->push_back("hand_length");
  }
  std::string why;
  if (!arm.IsValid(&why) || !arm.IsHumanSized(&why)) throw std::invalid_argument(why);
  return arm;
}

int RunSubjectInit(const SubjectInitArgs& a) {
  if (!(a.height >= 1.0 && a.height <= 2.5))
    throw std::invalid_argument("--height " + Number(a.height) + " m is outside [1, 2.5] m");
  if (!(a.body_mass >= 20.0 && a.body_mass <= 250.0))
    throw std::invalid_argument("--mass " + Number(a.body_mass) + " kg is outside [20, 250] kg");
  if (!a.force && fs::exists(a.output))
    throw std::invalid_argument(a.output +
                                ": exists (a subject's calibration is initialised once; --force "
                                "replaces it, losing its emg: block and fit)");
  std::vector<std::string> measured;
  const arm::ArmParameters arm = SubjectArm(a, &measured);
  const std::string base_path =
      a.base.empty() ? core::Shipped().config_dir + "/calibration.yaml" : a.base;
  calibration::CalibrationFile cal = calibration::LoadCalibration(base_path);
  cal.model.arm = arm;
  cal.trials.clear();  // the base fit's postures and residuals belong to its own arm
  cal.fit_yaml.clear();
  cal.emg.reset();
  cal.subject = calibration::SubjectRecord{a.height, a.body_mass, measured};
  cal.label = a.label.empty() ? "Subject " + Number(a.height) + " m, " + Number(a.body_mass) +
                                    " kg (tonus subject init)"
                              : a.label;
  std::string lengths = measured.empty() ? "none" : "";
  for (const auto& m : measured) lengths += (lengths.empty() ? "" : ", ") + m;
  cal.source = "arm: tonus subject init, spec §2.2 anthropometry for height " + Number(a.height) +
               " m and body mass " + Number(a.body_mass) + " kg; measured: " + lengths +
               " (centres of mass at the spec §2.2 ratios of the lengths used).\n"
               "kbar_j, c1, c2, p0, endpoint: copied from " +
               base_path +
               " (not this subject's: fit them with tonus calibrate --subject, docs/subject.md).";
  // The subject's folder (its calibration, sessions and trials live together) is created.
  if (const fs::path parent = fs::path(a.output).parent_path(); !parent.empty())
    fs::create_directories(parent);
  calibration::SaveCalibration(cal, a.output);
  std::cout << "wrote " << a.output << ": upper arm " << Number(arm.upper_arm_length)
            << " m, forearm " << Number(arm.forearm_length) << " m, palm offset "
            << Number(arm.hand_length) << " m, masses " << Number(arm.upper_arm_mass) << " / "
            << Number(arm.forearm_mass) << " kg (measured: " << lengths << ")\n";
  return 0;
}

CommandRunner Setup(CLI::App* app) {
  app->require_subcommand(1);
  auto args = std::make_shared<SubjectInitArgs>();
  CLI::App* init = app->add_subcommand(
      "init", "write a new subject's calibration: the arm from height, mass and measured lengths");
  init->add_option("--height", args->height, "stature [m], 1..2.5")->required();
  init->add_option("--mass", args->body_mass, "body mass [kg], 20..250")->required();
  init->add_option("--segment-lengths", args->segment_lengths,
                   "measured UPPER,FORE,PALM [m]: shoulder-elbow, elbow-wrist, wrist-palm centre "
                   "(replace the anthropometric ones)")
      ->delimiter(',');
  init->add_option("--upper-arm-length", args->upper_arm_length,
                   "measured shoulder-elbow centre distance [m] (alone)");
  init->add_option("--forearm-length", args->forearm_length,
                   "measured elbow-wrist centre distance [m] (alone)");
  init->add_option("--palm-offset", args->palm_offset,
                   "measured wrist centre - palm centre distance [m] (alone)");
  init->add_option("--base", args->base,
                   "calibration whose kbar_j, c1, c2, p0 are copied until the subject's own are "
                   "fitted (default: the shipped calibration.yaml, the thesis subject's)")
      ->check(CLI::ExistingFile);
  init->add_option("--output", args->output, "the subject's calibration YAML to write")->required();
  init->add_option("--label", args->label, "label of the calibration");
  init->add_flag("--force", args->force, "replace an existing output file");
  init->footer(
      "Lengths not measured come from spec §2.2 (upper arm 0.186 H, forearm 0.146 H, palm offset "
      "0.054 H); masses from body mass. Every service reads this file's arm (docs/subject.md).");
  return [args, init] {
    if (init->parsed()) return RunSubjectInit(*args);
    return 2;
  };
}

const bool kRegistered =
    RegisterCommand("subject", "a new subject's calibration file (subject init)", Setup);

}  // namespace
}  // namespace tonus::cli
