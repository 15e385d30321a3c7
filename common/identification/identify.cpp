#include "identification/identify.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/csv.hpp"

namespace tonus::identification {
namespace {

constexpr double kPi = 3.14159265358979323846;
const char* const kAxis = "xyz";

}  // namespace

bool IdentifyOptions::IsValid(std::string* why) const {
  std::ostringstream msg;
  std::string inner;
  if (!welch.IsValid(&inner)) {
    msg << "identify." << inner;
  } else if (!checks.IsValid(&inner)) {
    msg << "identify." << inner;
  } else if (!(band_low_hz >= 0.0 && std::isfinite(band_low_hz))) {
    msg << "identify.band_low_hz = " << band_low_hz << " must be >= 0";
  } else if (!(band_high_hz > band_low_hz && std::isfinite(band_high_hz))) {
    msg << "identify.band_high_hz = " << band_high_hz << " must be > band_low_hz = " << band_low_hz;
  } else if (min_bin < 1) {
    msg << "identify.min_bin = " << min_bin << " must be >= 1 (bin 0 is DC)";
  } else if (min_segments < 3) {
    msg << "identify.min_segments = " << min_segments << " must be >= 3 (S_XX is 3x3)";
  } else if (min_frequency_points < 3) {
    msg << "identify.min_frequency_points = " << min_frequency_points
        << " must be >= 3 (3 parameters per entry)";
  } else if (!(low_coherence_warning >= 0.0 && low_coherence_warning <= 1.0)) {
    msg << "identify.low_coherence_warning = " << low_coherence_warning << " must be in [0, 1]";
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

std::vector<std::string> NonPhysicalEntries(const Eigen::Matrix3d& inertia,
                                            const Eigen::Matrix3d& damping,
                                            const Eigen::Matrix3d& stiffness) {
  std::vector<std::string> problems;
  const struct {
    const char* name;
    const Eigen::Matrix3d& m;
    const char* unit;
  } parts[] = {{"I", inertia, "kg"}, {"D", damping, "N s/m"}, {"K", stiffness, "N/m"}};
  for (const auto& part : parts)
    for (int a = 0; a < 3; ++a)
      if (!(part.m(a, a) > 0.0))
        problems.push_back(std::string(part.name) + "_" + kAxis[a] + kAxis[a] + " = " +
                           core::FormatDouble(part.m(a, a)) + " " + part.unit +
                           " is not positive (must be > 0)");
  return problems;
}

double MinimumDuration(const IdentifyOptions& o) {
  return o.welch.segment_length_s * (1.0 + (o.min_segments - 1) * (1.0 - o.welch.overlap));
}

IdentifyResult FitImpedance(const FrequencyResponse& frf, const IdentifyOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  if (frf.f_hz.empty()) throw std::invalid_argument("identify: empty frequency response");
  // Fitting up to Nyquist fits the anti-aliasing, sampling and noise floor as "arm": measured
  // K_xx = -3.6e7 N/m, I_xx = -29 kg for --band-high 1000 on a 100 Hz recording. Refused.
  const double nyquist_hz = frf.sample_rate_hz > 0.0 ? 0.5 * frf.sample_rate_hz : frf.f_hz.back();
  if (options.band_high_hz > nyquist_hz * (1.0 + 1e-12)) {
    std::ostringstream msg;
    msg << "identify.band_high_hz = " << options.band_high_hz
        << " Hz is above the recording's Nyquist frequency " << nyquist_hz << " Hz (sample rate "
        << frf.sample_rate_hz << " Hz): the band must be <= Nyquist (the thesis fits 0-10 Hz)";
    throw std::invalid_argument(msg.str());
  }
  std::vector<std::size_t> bins;
  for (std::size_t b = 0; b < frf.f_hz.size(); ++b)
    // frf.f_hz[b] is DFT bin b + 1 (DC is not stored).
    if (static_cast<int>(b) + 1 >= options.min_bin && frf.f_hz[b] >= options.band_low_hz &&
        frf.f_hz[b] <= options.band_high_hz)
      bins.push_back(b);
  if (static_cast<int>(bins.size()) < options.min_frequency_points) {
    std::ostringstream msg;
    msg << "identify: " << bins.size() << " frequency bins in band [" << options.band_low_hz << ", "
        << options.band_high_hz << "] Hz (resolution " << (frf.f_hz.empty() ? 0.0 : frf.f_hz[0])
        << " Hz), need >= " << options.min_frequency_points
        << " (lengthen welch.segment_length_s or widen the band)";
    throw std::invalid_argument(msg.str());
  }
  IdentifyResult res;
  IdentifySummary& sum = res.summary;
  sum.band_low_hz = frf.f_hz[bins.front()];
  sum.band_high_hz = frf.f_hz[bins.back()];
  sum.n_frequency_points = static_cast<int>(bins.size());
  sum.n_segments = frf.n_segments;
  sum.sample_rate_hz = frf.sample_rate_hz;
  sum.segment_length_s = frf.sample_rate_hz > 0 ? frf.segment_samples / frf.sample_rate_hz : 0;
  sum.frequency_resolution_hz = frf.f_hz.empty() ? 0.0 : frf.f_hz[0];
  const auto n = static_cast<Eigen::Index>(bins.size());
  for (int i = 0; i < 3; ++i) {
    // Weights: multiple coherence of force axis i (same for every input j: it measures how
    // well force i is explained, i.e. the reliability of row i of G at that bin).
    Eigen::VectorXd w(n), omega(n);
    double coherence_sum = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) {
      const std::size_t b = bins[static_cast<std::size_t>(k)];
      omega[k] = 2.0 * kPi * frf.f_hz[b];
      coherence_sum += frf.coherence[b][i];
      w[k] = options.coherence_weighting ? frf.coherence[b][i] : 1.0;
    }
    const double mean_coherence = coherence_sum / static_cast<double>(n);
    if (mean_coherence < options.low_coherence_warning)
      sum.warnings.push_back(std::string("force axis ") + kAxis[i] + ": mean coherence " +
                             core::FormatDouble(mean_coherence) + " in band is below " +
                             core::FormatDouble(options.low_coherence_warning));
    const double w_sum = w.sum();
    for (int j = 0; j < 3; ++j) {
      EntryQuality& q = res.quality[i][j];
      q.mean_coherence = mean_coherence;
      if (!(w_sum > 0.0)) {  // no coherent bin at all: nothing to fit
        sum.warnings.push_back(std::string("G_") + kAxis[i] + kAxis[j] +
                               ": all weights zero, entry left at 0");
        continue;
      }
      Eigen::VectorXd re(n), im(n);
      for (Eigen::Index k = 0; k < n; ++k) {
        const auto& g = frf.g[bins[static_cast<std::size_t>(k)]](i, j);
        re[k] = g.real();
        im[k] = g.imag();
      }
      // Real part: [1, -w^2] [K; I] = Re G, weighted; solved by QR of the sqrt(w)-scaled
      // system (well conditioned after column scaling by the max w^2).
      const Eigen::VectorXd sw = w.cwiseSqrt();
      const double scale = omega.cwiseAbs2().maxCoeff();
      Eigen::MatrixXd a(n, 2);
      a.col(0) = sw;
      a.col(1) = -sw.cwiseProduct(omega.cwiseAbs2()) / scale;
      const Eigen::Vector2d ki = a.colPivHouseholderQr().solve(sw.cwiseProduct(re));
      const double k_ij = ki[0];
      const double i_ij = ki[1] / scale;
      // Imaginary part: D w = Im G, weighted one-parameter LS.
      const double d_ij = w.cwiseProduct(omega).dot(im) / w.cwiseProduct(omega.cwiseAbs2()).sum();
      res.stiffness(i, j) = k_ij;
      res.inertia(i, j) = i_ij;
      res.damping(i, j) = d_ij;
      double err = 0.0, total = 0.0;
      for (Eigen::Index k = 0; k < n; ++k) {
        const double er = re[k] - (k_ij - i_ij * omega[k] * omega[k]);
        const double ei = im[k] - d_ij * omega[k];
        err += w[k] * (er * er + ei * ei);
        total += w[k] * (re[k] * re[k] + im[k] * im[k]);
      }
      q.vaf = total > 0.0 ? 1.0 - err / total : 0.0;
      q.residual_rms = std::sqrt(err / w_sum);
    }
  }
  for (const std::string& problem : NonPhysicalEntries(res.inertia, res.damping, res.stiffness))
    sum.warnings.push_back(problem);
  res.frf = frf;
  return res;
}

IdentifyResult Identify(const PerturbationRecording& recording, const IdentifyOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  ValidateRecording(recording, options.checks);
  const double fs = recording.SampleRate();
  const int n_seg = CountSegments(recording.size(), fs, options.welch);
  if (n_seg < options.min_segments) {
    std::ostringstream msg;
    msg << "recording too short: " << recording.Duration() << " s (" << recording.size()
        << " samples at " << fs << " Hz) gives " << n_seg << " Welch segments of "
        << options.welch.segment_length_s << " s at " << options.welch.overlap * 100
        << " % overlap; at least " << options.min_segments
        << " required, i.e. >= " << MinimumDuration(options) << " s";
    throw core::InputError(recording.source.empty() ? "<in-memory recording>" : recording.source,
                           recording.LineOf(recording.size() - 1), "t", msg.str());
  }
  const FrequencyResponse frf = EstimateFrequencyResponse(recording, options.welch);
  IdentifyResult res = FitImpedance(frf, options);
  res.summary.n_samples = recording.size();
  res.summary.duration_s = recording.Duration();
  return res;
}

}  // namespace tonus::identification
