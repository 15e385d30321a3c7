// tonus mvc: the EMG part of a subject's calibration session (issue 14, docs/subject.md). From
// the upper-arm EMG of a recorded calibration session (rest hold, then maximal co-contraction)
// it picks the biceps/triceps channels, computes their MVC and rest floor exactly as the
// coactivation service's window mode would (emg::CalibrateSession), reports the quality
// (contrast, saturation, dead channels) and writes them into the subject's calibration (emg:).

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "calibration/calibration_file.hpp"
#include "emg/session_calibration.hpp"
#include "recording/myo_csv.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {
namespace {

namespace fs = std::filesystem;

struct MvcArgs {
  std::string recording;
  std::string calibration;
  std::string output;
  std::vector<double> rest_window{1.0, 3.0};
  std::vector<double> mvc_window{3.0, 5.0};
  std::vector<int> channels;
  bool strict = false;
};

// A session directory (upper_arm/ beside forearm/, as recorded or synthesised) or the upper-arm
// Myo CSV set's own directory.
std::string UpperArmSet(const std::string& recording) {
  const fs::path upper = fs::path(recording) / "upper_arm";
  return fs::is_directory(upper) ? upper.string() : recording;
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

std::string QualityYaml(const emg::SessionCalibration& r, const emg::SessionCalibrationOptions& o) {
  YAML::Emitter y;
  y.SetDoublePrecision(6);
  auto list = [&](const char* key, const emg::ChannelValues& v) {
    y << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double x : v) y << x;
    y << YAML::EndSeq;
  };
  y << YAML::BeginMap;
  y << YAML::Key << "rest_window_s" << YAML::Value << YAML::Flow << YAML::BeginSeq << o.rest_start_s
    << o.rest_end_s << YAML::EndSeq;
  y << YAML::Key << "mvc_window_s" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << o.mvc_start_s + o.mvc_edge_s << o.mvc_end_s << YAML::EndSeq;
  y << YAML::Key << "rest_samples" << YAML::Value << r.rest_samples;
  y << YAML::Key << "mvc_samples" << YAML::Value << r.mvc_samples;
  list("contrast", r.contrast);
  list("saturation", r.saturation);
  list("raw_std_counts", r.raw_std);
  list("mvc_counts", r.mvc);
  list("rest_counts", r.rest);
  y << YAML::Key << "dead" << YAML::Value << YAML::Flow << r.dead;
  y << YAML::Key << "pick_margin" << YAML::Value << r.pick_margin;
  y << YAML::Key << "warnings" << YAML::Value << r.warnings;
  y << YAML::EndMap;
  return y.c_str();
}

int RunMvc(const MvcArgs& a) {
  if (a.rest_window.size() != 2 || a.mvc_window.size() != 2)
    throw std::invalid_argument("--rest-window and --mvc-window take START,END (s)");
  emg::SessionCalibrationOptions o;
  o.rest_start_s = a.rest_window[0];
  o.rest_end_s = a.rest_window[1];
  o.mvc_start_s = a.mvc_window[0];
  o.mvc_end_s = a.mvc_window[1];
  if (!a.channels.empty()) {
    if (a.channels.size() != 2)
      throw std::invalid_argument("--channels takes BICEPS,TRICEPS (0-based)");
    o.biceps_channel = a.channels[0];
    o.triceps_channel = a.channels[1];
  }
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  // Load the calibration first: a bad one fails before the recording is read.
  calibration::CalibrationFile cal = calibration::LoadCalibration(a.calibration);
  const std::string set = UpperArmSet(a.recording);
  recording::ReadOptions read;
  read.strict = true;  // a calibration must not silently drop rows
  recording::ReadReport report;
  const auto paths = recording::FindMyoCsvSet(set);
  if (paths.emg.empty()) throw std::invalid_argument(set + ": no emg-*.csv in the set");
  const auto records = recording::ReadMyoEmgCsv(paths.emg, read, &report);
  std::vector<int64_t> stamps;
  std::vector<emg::RawEmgSample> samples;
  for (const auto& r : records) {
    stamps.push_back(r.stamp_ns);
    emg::RawEmgSample s;
    for (std::size_t c = 0; c < s.size(); ++c) s[c] = r.emg[c];
    samples.push_back(s);
  }
  emg::SessionCalibration r;
  try {
    r = emg::CalibrateSession(stamps, samples, o);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(paths.emg + ": " + e.what());
  }
  const auto b = static_cast<std::size_t>(r.biceps_channel);
  const auto t = static_cast<std::size_t>(r.triceps_channel);
  std::cout << paths.emg << ": " << samples.size() << " samples\n"
            << "  channel:   ";
  for (std::size_t c = 0; c < r.contrast.size(); ++c) std::cout << " " << c << "     ";
  std::cout << "\n  contrast:  ";
  for (double v : r.contrast) std::cout << " " << Fixed(v, 2) << (v < 10 ? "  " : " ");
  std::cout << "\n  biceps channel " << r.biceps_channel << " (emg" << r.biceps_channel + 1
            << "): MVC " << Fixed(r.mvc[b], 3) << " counts, rest floor " << Fixed(r.rest[b], 3)
            << ", saturated " << Fixed(100 * r.saturation[b], 2) << " %\n"
            << "  triceps channel " << r.triceps_channel << " (emg" << r.triceps_channel + 1
            << "): MVC " << Fixed(r.mvc[t], 3) << " counts, rest floor " << Fixed(r.rest[t], 3)
            << ", saturated " << Fixed(100 * r.saturation[t], 2) << " %\n"
            << "  pick margin " << Fixed(r.pick_margin, 2) << ", dead channels:";
  if (r.dead.empty()) std::cout << " none";
  for (int c : r.dead) std::cout << " " << c;
  std::cout << "\n";
  for (const auto& w : r.warnings) std::cout << "  warning: " << w << "\n";
  if (a.strict && !r.warnings.empty())
    throw std::invalid_argument(paths.emg + ": " + std::to_string(r.warnings.size()) +
                                " quality warning(s) under --strict (first: " + r.warnings[0] +
                                "); nothing written");

  calibration::EmgCalibration e;
  e.biceps_channel = r.biceps_channel;
  e.triceps_channel = r.triceps_channel;
  e.mvc_biceps = r.mvc[b];
  e.mvc_triceps = r.mvc[t];
  e.rest_biceps = r.rest[b];
  e.rest_triceps = r.rest[t];
  e.recording = paths.emg;
  e.quality_yaml = QualityYaml(r, o);
  if (!e.IsValid(&why)) throw std::invalid_argument(paths.emg + ": " + why);
  cal.emg = e;
  const std::string out = a.output.empty() ? a.calibration : a.output;
  calibration::SaveCalibration(cal, out);
  std::cout << "wrote emg: into " << out << "\n";
  return 0;
}

CommandRunner Setup(CLI::App* app) {
  auto a = std::make_shared<MvcArgs>();
  app->add_option("recording", a->recording,
                  "calibration session directory (upper_arm/ inside) or the upper-arm Myo CSV "
                  "set's directory")
      ->required()
      ->check(CLI::ExistingDirectory);
  app->add_option("--calibration", a->calibration,
                  "the subject's calibration YAML (tonus subject init); its emg: is replaced")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--output", a->output, "write there instead of updating --calibration");
  app->add_option("--rest-window", a->rest_window,
                  "START,END [s after the first sample]: rest floor (coactivation rest.*)")
      ->delimiter(',')
      ->capture_default_str();
  app->add_option("--mvc-window", a->mvc_window,
                  "START,END [s]: maximal co-contraction; its first 0.25 s skipped "
                  "(coactivation mvc.*)")
      ->delimiter(',')
      ->capture_default_str();
  app->add_option("--channels", a->channels,
                  "BICEPS,TRICEPS 0-based channels to use instead of picking them")
      ->delimiter(',');
  app->add_flag("--strict", a->strict, "refuse (exit 1, nothing written) on any quality warning");
  app->footer(
      "Channels: the two of highest MVC/rest contrast, the higher as biceps (a co-contraction "
      "cannot tell which muscle is which; p and COC do not depend on it). MVC: mean envelope "
      "over the MVC window; rest floor: its 0.95 quantile over the rest window (docs/emg.md).");
  return [a] { return RunMvc(*a); };
}

const bool kRegistered = RegisterCommand(
    "mvc", "EMG channels, MVC and rest floor from a calibration session, into a calibration",
    Setup);

}  // namespace
}  // namespace tonus::cli
