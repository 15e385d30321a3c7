// tonus synthesize: writes a synthetic session with known truth (recording::SynthesizeSession):
// the thesis' P5 -> P7 movement and back with co-activation steps, as a real session's files
// (Myo CSV set per armband, robot-state CSV) plus truth.csv, session.yaml and the EMG source's
// licence. docs/recordings.md §5 describes the scenario; docs/replay.md the bundled recording.
//
//   tonus synthesize --output DIR [--seed N] [--repetitions N] [--levels rest,mid,high] ...
//
// Defaults are SynthesisOptions' (23.5 s: calibration 3 s, MVC 2 s, settle 1 s, approach 1.5 s,
// 3 x (hold P5 1 s, move 1.5 s, hold P7 1 s, move 1.5 s) at rest / mid / high, final hold 1 s).
// The output appears complete or not at all: it is written beside DIR and moved into place.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/layout.hpp"
#include "recording/synthesis.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {
namespace {

namespace fs = std::filesystem;

struct SynthesizeArgs {
  recording::SynthesisOptions options;
  std::string output;
  std::string levels = "rest,mid,high";
  std::vector<double> p5, p7;
  double upper_turn_deg = 0.0, forearm_turn_deg = 0.0;
  double height = 0.0, body_mass = 0.0;  // m, kg; 0: the thesis subject
};

// The shipped Myo recordings: deploy/data/myo-readings of the source tree for a build-tree
// binary, <prefix>/share/tonus/data/myo-readings for an installed one (core/layout.hpp).
std::string DefaultMyoReadings() {
  return (fs::path(core::Shipped().data_dir) / "myo-readings").string();
}

std::vector<recording::ActivationLevel> ParseLevels(const std::string& text) {
  std::vector<recording::ActivationLevel> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "rest")
      out.push_back(recording::ActivationLevel::kRest);
    else if (item == "mid")
      out.push_back(recording::ActivationLevel::kMid);
    else if (item == "high")
      out.push_back(recording::ActivationLevel::kHigh);
    else if (item == "mvc")
      out.push_back(recording::ActivationLevel::kMvc);
    else
      throw std::invalid_argument("--levels: '" + item + "' is not one of rest, mid, high, mvc");
  }
  if (out.empty()) throw std::invalid_argument("--levels: empty list");
  return out;
}

// Moves every file of `from` into `to` (replacing files of the same name), then removes `from`.
void MoveInto(const fs::path& from, const fs::path& to) {
  if (!fs::exists(to)) {
    if (!to.parent_path().empty()) fs::create_directories(to.parent_path());
    fs::rename(from, to);
    return;
  }
  for (const auto& entry : fs::recursive_directory_iterator(from)) {
    if (!entry.is_regular_file()) continue;
    const fs::path target = to / fs::relative(entry.path(), from);
    fs::create_directories(target.parent_path());
    fs::rename(entry.path(), target);
  }
  fs::remove_all(from);
}

int RunSynthesize(SynthesizeArgs& args) {
  recording::SynthesisOptions& o = args.options;
  o.levels = ParseLevels(args.levels);
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  o.upper.mount_turn_rad = args.upper_turn_deg * kDeg;
  o.forearm.mount_turn_rad = args.forearm_turn_deg * kDeg;
  if ((args.height > 0.0) != (args.body_mass > 0.0))
    throw std::invalid_argument("--height and --body-mass go together");
  if (args.height > 0.0) o.arm = arm::ArmParameters::FromAnthropometry(args.height, args.body_mass);
  if (!args.p5.empty()) o.p5 = Eigen::Vector2d(args.p5[0], args.p5[1]);
  if (!args.p7.empty()) o.p7 = Eigen::Vector2d(args.p7[0], args.p7[1]);
  const fs::path output = fs::path(args.output).lexically_normal();
  if (fs::exists(output) && !fs::is_directory(output))
    throw std::invalid_argument("--output " + args.output + " exists and is not a directory");
  fs::path partial = output;
  partial += ".partial-" + std::to_string(::getpid());
  fs::remove_all(partial);
  o.output_dir = partial.string();
  recording::SynthesisSummary summary;
  try {
    summary = recording::SynthesizeSession(o);
    MoveInto(partial, output);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    throw;
  }
  std::cout << "synthesized " << summary.scenario.duration_s << " s session (seed " << o.seed
            << ") into " << output.string() << "\n"
            << "  per armband: " << summary.emg_samples << " EMG, " << summary.imu_samples
            << " IMU samples; robot state " << summary.robot_samples << ", truth "
            << summary.truth_samples << " rows\n"
            << "  EMG channels (0-based): biceps " << summary.emg_channels[0] << ", triceps "
            << summary.emg_channels[1] << "\n"
            << "  phases:";
  for (const auto& p : summary.scenario.phases) std::cout << " " << p.name;
  std::cout << "\n";
  return 0;
}

CommandRunner Setup(CLI::App* app) {
  auto args = std::make_shared<SynthesizeArgs>();
  recording::SynthesisOptions& o = args->options;
  o.myo_readings_dir = DefaultMyoReadings();
  app->add_option("--output", args->output,
                  "session directory: upper_arm/, forearm/, robot_state.csv, truth.csv, "
                  "session.yaml, LICENSE.myo-readings")
      ->required();
  app->add_option("--seed", o.seed, "seed of every random stream")->capture_default_str();
  app->add_option(
         "--myo-readings", o.myo_readings_dir,
         "myo-readings dataset (real EMG, MIT licence) with LICENSE and <session>/{0,7}.txt")
      ->capture_default_str();
  app->add_option("--myo-session", o.myo_session, "session subdirectory of --myo-readings")
      ->capture_default_str();
  app->add_option("--p5", args->p5, "P5 palm position x,y [m], base frame, shoulder height")
      ->expected(2)
      ->delimiter(',');
  app->add_option("--p7", args->p7, "P7 palm position x,y [m]")->expected(2)->delimiter(',');
  app->add_option("--calibration-hold", o.calibration_hold_s, "s at q_init, rest")
      ->capture_default_str();
  app->add_option("--mvc", o.mvc_s, "s at q_init, maximal co-contraction")->capture_default_str();
  app->add_option("--settle", o.settle_s, "s at q_init, rest, after the MVC")
      ->capture_default_str();
  app->add_option("--check-hold", o.check_hold_s,
                  "s at the check posture after the settle phase (tonus-posture's "
                  "calibration.check; 0 = no check phase)")
      ->capture_default_str();
  app->add_option("--upper-mount-turn", args->upper_turn_deg,
                  "deg, upper armband turned about the elbow flexion axis (180 = worn the other "
                  "way round, a few deg = off the segment axis)")
      ->capture_default_str();
  app->add_option("--forearm-mount-turn", args->forearm_turn_deg,
                  "deg, forearm armband turned likewise about its DH z axis")
      ->capture_default_str();
  app->add_option("--emg-pod-shift", o.emg_pod_shift,
                  "pods (0..7) the upper armband is turned by: its EMG channels move by as many")
      ->capture_default_str();
  app->add_option("--height", args->height,
                  "subject stature [m] for the spec §2.2 arm (with --body-mass; default: the "
                  "thesis subject)");
  app->add_option("--body-mass", args->body_mass, "subject body mass [kg] (with --height)");
  app->add_option("--move", o.move_s, "s per minimum-jerk move")->capture_default_str();
  app->add_option("--hold", o.hold_s, "s per hold at P5 / P7")->capture_default_str();
  app->add_option("--repetitions", o.repetitions, "P5 -> P7 -> P5 cycles")->capture_default_str();
  app->add_option("--levels", args->levels,
                  "co-activation level per repetition, cycled: rest, mid, high, mvc")
      ->capture_default_str();
  app->add_option("--mid-activation", o.mid_activation, "fraction of MVC of level mid")
      ->capture_default_str();
  app->add_option("--high-activation", o.high_activation, "fraction of MVC of level high")
      ->capture_default_str();
  app->add_option("--emg-rate", o.emg_rate_hz, "Hz, Myo EMG")->capture_default_str();
  app->add_option("--imu-rate", o.imu_rate_hz, "Hz, Myo IMU")->capture_default_str();
  app->add_option("--robot-rate", o.robot_rate_hz, "Hz, robot state (100..500)")
      ->capture_default_str();
  app->add_option("--truth-rate", o.truth_rate_hz, "Hz, truth.csv")->capture_default_str();
  app->add_option("--start-stamp-ns", o.start_stamp_ns, "ns since the epoch of the first sample")
      ->capture_default_str();
  app->add_option("--heading-drift", o.heading_drift_deg_per_min,
                  "deg/min heading drift of both armbands")
      ->capture_default_str();
  app->add_option("--orientation-noise", o.orientation_noise_deg, "deg RMS orientation noise")
      ->capture_default_str();
  app->footer(
      "Deterministic for a given seed and options. Bad options exit 1 naming the option.\n"
      "The bundled replay/data/session-p5p7 was made with the command in replay/data/README.md.");
  return [args] { return RunSynthesize(*args); };
}

const bool kRegistered = RegisterCommand(
    "synthesize", "synthetic P5 -> P7 session (Myo CSV sets, robot state, truth)", Setup);

}  // namespace
}  // namespace tonus::cli
