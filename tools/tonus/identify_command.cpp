// tonus identify: endpoint inertia, damping and stiffness from a perturbation recording
// (spec §2.9, §4.2), and tonus perturb: the synthetic recording generator used for tests and
// for the default damping table.

#include <Eigen/Core>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/csv.hpp"
#include "identification/identify.hpp"
#include "identification/imp_yaml.hpp"
#include "identification/synthetic.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {
namespace {

struct IdentifyArgs {
  std::string perturbation;
  std::string output;
  double band_low_hz = 0.0;
  double band_high_hz = 10.0;
  double segment_s = 4.0;
  bool no_coherence_weighting = false;
  bool allow_nonphysical = false;
  // The bridge to tonus calibrate (issue 14): one row of its trials CSV per identified trial.
  std::string trials;   // TRIALS.csv to append to (created with its header)
  int posture = -1;     // posture id of the trial
  double level = -1.0;  // nominal co-activation level [fraction of MVC]
  double p = -1.0;      // measured co-activation index of the trial (-1: not written)
  bool planar = false;  // write kxx,kxy,kyx,kyy only (planar calibration)
};

// Appends the trial's K_H to the trials CSV `tonus calibrate --trials` reads (common/fitting/
// trials.hpp): posture,level, then kxx,kxy,kyx,kyy (--planar) or the nine kxx..kzz, then p if
// given. A new file gets the header; an existing one must have the same header (one layout
// per file), and the file is rewritten atomically (never half a row).
void AppendTrial(const IdentifyArgs& a, const Eigen::Matrix3d& k) {
  if (a.posture < 0) throw std::invalid_argument("--trials needs --posture N (>= 0)");
  if (!(a.level >= 0.0 && a.level <= 1.0))
    throw std::invalid_argument("--trials needs --level in [0, 1] (fraction of MVC), got " +
                                std::to_string(a.level));
  std::string header = "posture,level";
  const char* axes = "xyz";
  const int n = a.planar ? 2 : 3;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) header += std::string(",k") + axes[i] + axes[j];
  if (a.p >= 0.0) header += ",p";
  std::ostringstream row;
  row.precision(17);
  row << a.posture << "," << a.level;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) row << "," << k(i, j);
  if (a.p >= 0.0) row << "," << a.p;
  std::string text;
  if (std::ifstream in(a.trials); in) {
    std::stringstream all;
    all << in.rdbuf();
    text = all.str();
    std::istringstream lines(text);
    std::string first;
    while (std::getline(lines, first) && (first.empty() || first[0] == '#')) {
    }
    if (first != header)
      throw std::invalid_argument(a.trials + ": header '" + first + "' is not this trial's '" +
                                  header + "' (one layout per trials file)");
    if (!text.empty() && text.back() != '\n') text += "\n";
  } else {
    text =
        "# trials for tonus calibrate, appended by tonus identify --trials (K_H [N/m], base "
        "frame)\n" +
        header + "\n";
  }
  text += row.str() + "\n";
  core::WriteFileAtomically(a.trials, text);
  std::cout << "appended posture " << a.posture << " level " << a.level << " to " << a.trials
            << "\n";
}

void PrintMatrix(const char* name, const Eigen::Matrix3d& m, const char* unit) {
  std::cout << name << " [" << unit << "]:\n";
  for (int i = 0; i < 3; ++i) std::cout << "  " << m.row(i) << "\n";
}

int RunIdentify(const IdentifyArgs& args) {
  identification::IdentifyOptions options;
  options.band_low_hz = args.band_low_hz;
  options.band_high_hz = args.band_high_hz;
  options.welch.segment_length_s = args.segment_s;
  options.coherence_weighting = !args.no_coherence_weighting;
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  const auto recording = identification::ReadPerturbationCsv(args.perturbation, options.checks);
  const auto result = identification::Identify(recording, options);
  const std::vector<std::string> problems =
      identification::NonPhysicalEntries(result.inertia, result.damping, result.stiffness);
  if (!problems.empty() && !args.allow_nonphysical) {
    std::string all;
    for (const auto& p : problems) all += (all.empty() ? "" : "; ") + p;
    throw std::runtime_error(args.perturbation + ": identified arm is not physical (band " +
                             std::to_string(result.summary.band_low_hz) + "-" +
                             std::to_string(result.summary.band_high_hz) + " Hz): " + all +
                             "; nothing written (--allow-nonphysical writes it anyway)");
  }
  identification::WriteImpedanceYaml(args.output, result, options, args.perturbation);
  const auto& s = result.summary;
  std::cout << "identified " << args.perturbation << ": " << s.n_samples << " samples, "
            << s.duration_s << " s at " << s.sample_rate_hz << " Hz, band " << s.band_low_hz << "-"
            << s.band_high_hz << " Hz (" << s.n_frequency_points << " bins, " << s.n_segments
            << " segments)\n";
  PrintMatrix("I_H", result.inertia, "kg");
  PrintMatrix("D_H", result.damping, "N s/m");
  PrintMatrix("K_H", result.stiffness, "N/m");
  for (const auto& w : s.warnings) std::cout << "warning: " << w << "\n";
  std::cout << "wrote " << args.output << "\n";
  if (!args.trials.empty()) AppendTrial(args, result.stiffness);
  return 0;
}

CommandRunner SetupIdentify(CLI::App* app) {
  auto args = std::make_shared<IdentifyArgs>();
  app->add_option("--perturbation", args->perturbation,
                  "CSV t,x,y,z,fx,fy,fz (s, m, N), uniformly sampled")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--output", args->output, "IMP YAML: I_H, D_H, K_H, band, per-entry quality")
      ->required();
  app->add_option("--band-low", args->band_low_hz, "lowest fitted frequency [Hz]")
      ->capture_default_str();
  app->add_option("--band-high", args->band_high_hz, "highest fitted frequency [Hz]")
      ->capture_default_str();
  app->add_option("--segment", args->segment_s, "Welch segment length [s]")->capture_default_str();
  app->add_flag("--no-coherence-weighting", args->no_coherence_weighting,
                "weight all frequency bins equally");
  app->add_flag("--allow-nonphysical", args->allow_nonphysical,
                "write the result even when a diagonal entry of I_H, D_H or K_H is <= 0 (for "
                "diagnosis; tonus damping-table refuses such a file)");
  app->add_option("--trials", args->trials,
                  "also append K_H as a row of this trials CSV (tonus calibrate --trials); "
                  "needs --posture and --level");
  app->add_option("--posture", args->posture, "posture id of the trial (with --trials)");
  app->add_option("--level", args->level,
                  "nominal co-activation level of the trial, fraction of MVC (with --trials)");
  app->add_option("--p", args->p,
                  "measured co-activation index of the trial (with --trials; default: not "
                  "written, tonus calibrate then uses p = 2 level)");
  app->add_flag("--planar", args->planar,
                "with --trials: write the planar kxx,kxy,kyx,kyy only (planar calibration)");
  app->footer("--band-high must be <= the recording's Nyquist frequency.");
  return [args] { return RunIdentify(*args); };
}

Eigen::Matrix3d ParseMatrix(const std::string& text, const char* option) {
  std::stringstream s(text);
  std::string item;
  std::vector<double> values;
  while (std::getline(s, item, ',')) {
    try {
      std::size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::invalid_argument(std::string(option) + ": '" + item + "' is not a number");
    }
  }
  if (values.size() == 3) return Eigen::Vector3d(values[0], values[1], values[2]).asDiagonal();
  if (values.size() != 9)
    throw std::invalid_argument(std::string(option) +
                                ": expected 3 (diagonal) or 9 (row-major) "
                                "values, got " +
                                std::to_string(values.size()));
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = values[static_cast<std::size_t>(i)];
  return m;
}

struct PerturbArgs {
  std::string output;
  std::string m = "1.2,1.0,1.4";
  std::string d = "15,10,12";
  std::string k = "600,300,400";
  identification::SyntheticOptions options;
};

CommandRunner SetupPerturb(CLI::App* app) {
  auto args = std::make_shared<PerturbArgs>();
  app->add_option("--output", args->output, "PERT CSV to write")->required();
  app->add_option("--mass", args->m, "arm endpoint inertia M [kg]: 3 diagonal or 9 row-major")
      ->capture_default_str();
  app->add_option("--damping", args->d, "arm damping D [N s/m]: 3 diagonal or 9 row-major")
      ->capture_default_str();
  app->add_option("--stiffness", args->k, "arm stiffness K [N/m]: 3 diagonal or 9 row-major")
      ->capture_default_str();
  app->add_option("--rate", args->options.sample_rate_hz, "sample rate [Hz]")
      ->capture_default_str();
  app->add_option("--duration", args->options.duration_s, "length [s]")->capture_default_str();
  app->add_option("--rms", args->options.rms_displacement_m, "RMS displacement per axis [m]")
      ->capture_default_str();
  app->add_option("--force-noise", args->options.force_noise_rel, "force noise std / RMS force [-]")
      ->capture_default_str();
  app->add_option("--position-noise", args->options.position_noise_rel,
                  "position noise std / RMS displacement [-]")
      ->capture_default_str();
  app->add_option("--seed", args->options.seed, "random seed")->capture_default_str();
  return [args] {
    std::string why;
    if (!args->options.IsValid(&why)) throw std::invalid_argument(why);
    const Eigen::Matrix3d m = ParseMatrix(args->m, "--mass");
    const Eigen::Matrix3d d = ParseMatrix(args->d, "--damping");
    const Eigen::Matrix3d k = ParseMatrix(args->k, "--stiffness");
    // The generator integrates M x'' + D x' + K x = F: a non-positive mass, damping or spring
    // along an axis is no arm (and can diverge), so it is refused like an identified one.
    const std::vector<std::string> problems = identification::NonPhysicalEntries(m, d, k);
    if (!problems.empty()) {
      const char option = problems.front()[0];
      throw std::invalid_argument(std::string(option == 'I'   ? "--mass"
                                              : option == 'D' ? "--damping"
                                                              : "--stiffness") +
                                  ": " + problems.front());
    }
    identification::WriteSyntheticPerturbationCsv(args->output, m, d, k, args->options);
    std::cout << "wrote " << args->output << "\n";
    return 0;
  };
}

const bool kIdentify = RegisterCommand(
    "identify", "endpoint M, D, K from a perturbation recording (FRF least squares)",
    SetupIdentify);
const bool kPerturb = RegisterCommand(
    "perturb", "write a synthetic perturbation recording from known M, D, K", SetupPerturb);

}  // namespace
}  // namespace tonus::cli
