#include "identification/imp_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <stdexcept>

#include "core/csv.hpp"
#include "core/text_file.hpp"

namespace tonus::identification {
namespace {

const char* DetrendName(Detrend d) {
  switch (d) {
    case Detrend::kNone:
      return "none";
    case Detrend::kMean:
      return "mean";
    case Detrend::kLinear:
      return "linear";
  }
  return "?";
}

template <typename Get>
void EmitNine(YAML::Emitter& out, const char* key, Get get) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out << get(i, j);
  out << YAML::EndSeq;
}

Eigen::Matrix3d ReadNine(const YAML::Node& node, const std::string& file, const std::string& key) {
  const YAML::Node v = node[key];
  if (!v || !v.IsSequence() || v.size() != 9)
    throw std::runtime_error(file + ": key '" + key +
                             "': expected a list of 9 numbers (row-major"
                             " 3x3), got " +
                             (v ? std::to_string(v.size()) + " items" : "nothing"));
  Eigen::Matrix3d m;
  for (int k = 0; k < 9; ++k) {
    double x = 0;
    try {
      x = v[k].as<double>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(file + ": key '" + key + "' item " + std::to_string(k) +
                               ": not a number");
    }
    if (!std::isfinite(x))
      throw std::runtime_error(file + ": key '" + key + "' item " + std::to_string(k) +
                               " is not finite");
    m(k / 3, k % 3) = x;
  }
  return m;
}

}  // namespace

std::string ImpedanceYaml(const IdentifyResult& r, const IdentifyOptions& o,
                          const std::string& source) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "tonus-impedance";
  out << YAML::Key << "version" << YAML::Value << 1;
  out << YAML::Key << "source" << YAML::Value << source;
  out << YAML::Key << "units" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "I_H"
      << YAML::Value << "kg" << YAML::Key << "D_H" << YAML::Value << "N s/m" << YAML::Key << "K_H"
      << YAML::Value << "N/m" << YAML::Key << "band" << YAML::Value << "Hz" << YAML::EndMap;
  EmitNine(out, "I_H", [&](int i, int j) { return r.inertia(i, j); });
  EmitNine(out, "D_H", [&](int i, int j) { return r.damping(i, j); });
  EmitNine(out, "K_H", [&](int i, int j) { return r.stiffness(i, j); });
  const IdentifySummary& s = r.summary;
  out << YAML::Key << "band" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "low_hz" << YAML::Value << s.band_low_hz;
  out << YAML::Key << "high_hz" << YAML::Value << s.band_high_hz;
  out << YAML::Key << "requested_low_hz" << YAML::Value << o.band_low_hz;
  out << YAML::Key << "requested_high_hz" << YAML::Value << o.band_high_hz;
  out << YAML::Key << "min_bin" << YAML::Value << o.min_bin;
  out << YAML::Key << "n_frequency_points" << YAML::Value << s.n_frequency_points;
  out << YAML::Key << "resolution_hz" << YAML::Value << s.frequency_resolution_hz;
  out << YAML::Key << "coherence_weighting" << YAML::Value << o.coherence_weighting;
  out << YAML::EndMap;
  out << YAML::Key << "welch" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "segment_length_s" << YAML::Value << s.segment_length_s;
  out << YAML::Key << "overlap" << YAML::Value << o.welch.overlap;
  out << YAML::Key << "window" << YAML::Value << "hann";
  out << YAML::Key << "detrend" << YAML::Value << DetrendName(o.welch.detrend);
  out << YAML::Key << "n_segments" << YAML::Value << s.n_segments;
  out << YAML::Key << "sample_rate_hz" << YAML::Value << s.sample_rate_hz;
  out << YAML::Key << "n_samples" << YAML::Value << s.n_samples;
  out << YAML::Key << "duration_s" << YAML::Value << s.duration_s;
  out << YAML::EndMap;
  out << YAML::Key << "quality" << YAML::Value << YAML::BeginMap;
  EmitNine(out, "vaf", [&](int i, int j) { return r.quality[i][j].vaf; });
  EmitNine(out, "mean_coherence", [&](int i, int j) { return r.quality[i][j].mean_coherence; });
  EmitNine(out, "residual_rms_Npm", [&](int i, int j) { return r.quality[i][j].residual_rms; });
  out << YAML::EndMap;
  out << YAML::Key << "warnings" << YAML::Value << YAML::BeginSeq;
  for (const auto& w : s.warnings) out << w;
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void WriteImpedanceYaml(const std::string& path, const IdentifyResult& result,
                        const IdentifyOptions& options, const std::string& source) {
  core::WriteFileAtomically(path, ImpedanceYaml(result, options, source));
}

IdentifyResult ReadImpedanceYaml(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(core::ReadTextFile(path));
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  if (!root["format"] || root["format"].as<std::string>() != "tonus-impedance")
    throw std::runtime_error(path + ": key 'format': expected 'tonus-impedance'");
  IdentifyResult r;
  r.inertia = ReadNine(root, path, "I_H");
  r.damping = ReadNine(root, path, "D_H");
  r.stiffness = ReadNine(root, path, "K_H");
  // A file with a negative mass, damping or stiffness on the diagonal (e.g. written with
  // tonus identify --allow-nonphysical) must not reach a damping table.
  const std::vector<std::string> problems = NonPhysicalEntries(r.inertia, r.damping, r.stiffness);
  if (!problems.empty()) {
    const std::string key = problems.front().substr(0, 1) + "_H";
    throw std::runtime_error(path + ":" + std::to_string(root[key].Mark().line + 1) + ": field '" +
                             key + "': " + problems.front() +
                             " (not a physical arm: re-identify with a band inside the arm's "
                             "dynamics)");
  }
  try {
    if (const YAML::Node band = root["band"]) {
      r.summary.band_low_hz = band["low_hz"].as<double>(0.0);
      r.summary.band_high_hz = band["high_hz"].as<double>(0.0);
      r.summary.n_frequency_points = band["n_frequency_points"].as<int>(0);
      r.summary.frequency_resolution_hz = band["resolution_hz"].as<double>(0.0);
    }
    if (const YAML::Node welch = root["welch"]) {
      r.summary.segment_length_s = welch["segment_length_s"].as<double>(0.0);
      r.summary.n_segments = welch["n_segments"].as<int>(0);
      r.summary.sample_rate_hz = welch["sample_rate_hz"].as<double>(0.0);
    }
    if (const YAML::Node q = root["quality"]) {
      const Eigen::Matrix3d vaf = ReadNine(q, path, "vaf");
      const Eigen::Matrix3d coh = ReadNine(q, path, "mean_coherence");
      const Eigen::Matrix3d res = ReadNine(q, path, "residual_rms_Npm");
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r.quality[i][j] = {vaf(i, j), coh(i, j), res(i, j)};
    }
    if (const YAML::Node w = root["warnings"])
      for (const auto& item : w) r.summary.warnings.push_back(item.as<std::string>());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return r;
}

}  // namespace tonus::identification
