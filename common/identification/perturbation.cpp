#include "identification/perturbation.hpp"

#include <cmath>
#include <sstream>

#include "core/csv.hpp"

namespace tonus::identification {
namespace {

const char* const kColumns[7] = {"t", "x", "y", "z", "fx", "fy", "fz"};

std::string SourceName(const PerturbationRecording& r) {
  return r.source.empty() ? std::string("<in-memory recording>") : r.source;
}

}  // namespace

double PerturbationRecording::MeanPeriod() const {
  if (t_s.size() < 2) return 0.0;
  return (t_s[t_s.size() - 1] - t_s[0]) / static_cast<double>(t_s.size() - 1);
}

double PerturbationRecording::SampleRate() const {
  const double dt = MeanPeriod();
  return dt > 0.0 ? 1.0 / dt : 0.0;
}

double PerturbationRecording::Duration() const {
  return t_s.size() < 2 ? 0.0 : (t_s[t_s.size() - 1] - t_s[0]) + MeanPeriod();
}

std::size_t PerturbationRecording::LineOf(std::size_t sample) const {
  return sample < line_numbers.size() ? line_numbers[sample] : sample + 1;
}

bool RecordingChecks::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (min_samples < 2) {
    msg << "checks.min_samples = " << min_samples << " must be >= 2";
  } else if (!(max_relative_jitter > 0.0 && max_relative_jitter < 0.5)) {
    msg << "checks.max_relative_jitter = " << max_relative_jitter << " must be in (0, 0.5)";
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

void ValidateRecording(const PerturbationRecording& r, const RecordingChecks& checks) {
  std::string why;
  if (!checks.IsValid(&why)) throw std::invalid_argument(why);
  const std::string file = SourceName(r);
  const std::size_t n = r.size();
  if (static_cast<std::size_t>(r.x_m.rows()) != n || static_cast<std::size_t>(r.f_n.rows()) != n)
    throw core::InputError(file, 0, "-",
                           "size mismatch: " + std::to_string(n) + " stamps, " +
                               std::to_string(r.x_m.rows()) + " positions, " +
                               std::to_string(r.f_n.rows()) + " forces");
  // Non-finite first: a NaN stamp would otherwise show up as a confusing jitter error.
  for (std::size_t k = 0; k < n; ++k) {
    const double values[7] = {r.t_s[k],    r.x_m(k, 0), r.x_m(k, 1), r.x_m(k, 2),
                              r.f_n(k, 0), r.f_n(k, 1), r.f_n(k, 2)};
    for (int c = 0; c < 7; ++c)
      if (!std::isfinite(values[c]))
        throw core::InputError(file, r.LineOf(k), kColumns[c],
                               "value " + core::FormatDouble(values[c]) + " is not finite");
  }
  if (n < checks.min_samples)
    throw core::InputError(file, n == 0 ? 0 : r.LineOf(n - 1), "t",
                           "recording too short: " + std::to_string(n) + " samples, at least " +
                               std::to_string(checks.min_samples) + " required");
  const double dt = r.MeanPeriod();
  if (!(dt > 0.0))
    throw core::InputError(file, r.LineOf(n - 1), "t",
                           "time does not increase (first " + core::FormatDouble(r.t_s[0]) +
                               " s, last " + core::FormatDouble(r.t_s[n - 1]) + " s)");
  for (std::size_t k = 1; k < n; ++k) {
    const double step = r.t_s[k] - r.t_s[k - 1];
    if (std::fabs(step - dt) > checks.max_relative_jitter * dt)
      throw core::InputError(file, r.LineOf(k), "t",
                             "uneven sampling: step " + core::FormatDouble(step) +
                                 " s from the previous sample, "
                                 "mean period " +
                                 core::FormatDouble(dt) + " s (relative deviation " +
                                 core::FormatDouble(std::fabs(step - dt) / dt) + " > tolerance " +
                                 core::FormatDouble(checks.max_relative_jitter) + ")");
  }
}

PerturbationRecording ReadPerturbationCsv(const std::string& path, const RecordingChecks& checks) {
  const std::vector<std::string> required(std::begin(kColumns), std::end(kColumns));
  const core::CsvTable table = core::ReadCsv(path, required);
  std::size_t col[7];
  for (int c = 0; c < 7; ++c) col[c] = table.Require(kColumns[c]);
  PerturbationRecording r;
  r.source = path;
  const auto n = static_cast<Eigen::Index>(table.rows.size());
  r.t_s.resize(n);
  r.x_m.resize(n, 3);
  r.f_n.resize(n, 3);
  r.line_numbers = table.line_numbers;
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& row = table.rows[static_cast<std::size_t>(k)];
    r.t_s[k] = row[col[0]];
    for (int a = 0; a < 3; ++a) {
      r.x_m(k, a) = row[col[1 + a]];
      r.f_n(k, a) = row[col[4 + a]];
    }
  }
  ValidateRecording(r, checks);
  return r;
}

void WritePerturbationCsv(const std::string& path, const PerturbationRecording& r,
                          const std::vector<std::string>& comments) {
  std::string out;
  out.reserve(r.size() * 7 * 24 + 64);
  for (const auto& c : comments) out += "# " + c + "\n";
  out += "t,x,y,z,fx,fy,fz\n";
  for (std::size_t k = 0; k < r.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    out += core::FormatDouble(r.t_s[i]);
    for (int a = 0; a < 3; ++a) out += "," + core::FormatDouble(r.x_m(i, a));
    for (int a = 0; a < 3; ++a) out += "," + core::FormatDouble(r.f_n(i, a));
    out += "\n";
  }
  core::WriteFileAtomically(path, out);
}

}  // namespace tonus::identification
