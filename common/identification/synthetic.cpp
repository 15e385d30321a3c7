#include "identification/synthetic.hpp"

#include <cmath>
#include <complex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unsupported/Eigen/FFT>
#include <vector>

#include "core/csv.hpp"

namespace tonus::identification {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string MatrixText(const Eigen::Matrix3d& a) {
  std::string s = "[";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += core::FormatDouble(a(i, j)) + (i * 3 + j < 8 ? ", " : "]");
  return s;
}

}  // namespace

bool SyntheticOptions::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (!(sample_rate_hz > 0.0 && std::isfinite(sample_rate_hz))) {
    msg << "synthetic.sample_rate_hz = " << sample_rate_hz << " must be > 0";
  } else if (!(duration_s > 0.0 && std::isfinite(duration_s)) ||
             duration_s * sample_rate_hz < 16.0) {
    msg << "synthetic.duration_s = " << duration_s << " must give >= 16 samples at "
        << sample_rate_hz << " Hz";
  } else if (!(f_min_hz > 0.0)) {
    msg << "synthetic.f_min_hz = " << f_min_hz << " must be > 0";
  } else if (!(f_max_hz >= f_min_hz + 1.0 / duration_s && f_max_hz < 0.5 * sample_rate_hz)) {
    msg << "synthetic.f_max_hz = " << f_max_hz
        << " must be in [f_min_hz + 1/duration_s = " << f_min_hz + 1.0 / duration_s
        << ", Nyquist = " << 0.5 * sample_rate_hz << ")";
  } else if (!(rms_displacement_m > 0.0 && std::isfinite(rms_displacement_m))) {
    msg << "synthetic.rms_displacement_m = " << rms_displacement_m << " must be > 0";
  } else if (!(force_noise_rel >= 0.0 && std::isfinite(force_noise_rel))) {
    msg << "synthetic.force_noise_rel = " << force_noise_rel << " must be >= 0";
  } else if (!(position_noise_rel >= 0.0 && std::isfinite(position_noise_rel))) {
    msg << "synthetic.position_noise_rel = " << position_noise_rel << " must be >= 0";
  } else if (!offset_m.allFinite()) {
    msg << "synthetic.offset_m is not finite";
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

SyntheticRecording GeneratePerturbation(const Eigen::Matrix3d& m, const Eigen::Matrix3d& d,
                                        const Eigen::Matrix3d& k, const SyntheticOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  if (!m.allFinite() || !d.allFinite() || !k.allFinite())
    throw std::invalid_argument("synthetic: M, D or K has non-finite entries");
  const int n = static_cast<int>(std::lround(o.duration_s * o.sample_rate_hz));
  const double t_rec = n / o.sample_rate_hz;  // exact record period [s]
  const int k_min = std::max(1, static_cast<int>(std::ceil(o.f_min_hz * t_rec - 1e-9)));
  const int k_max = std::min(n / 2 - 1, static_cast<int>(std::floor(o.f_max_hz * t_rec + 1e-9)));
  if (k_max < k_min) throw std::invalid_argument("synthetic: no line in [f_min_hz, f_max_hz]");
  const int n_lines = k_max - k_min + 1;

  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  std::normal_distribution<double> normal(0.0, 1.0);

  SyntheticRecording out;
  out.n_lines = n_lines;
  out.x_true_m.resize(n, 3);
  out.v_true_mps.resize(n, 3);
  out.a_true_mps2.resize(n, 3);
  // Line amplitude A such that sum over lines of A^2 / 2 = rms^2.
  const double amp = o.rms_displacement_m * std::sqrt(2.0 / n_lines);
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spec(static_cast<std::size_t>(n));
  std::vector<double> series;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<std::complex<double>> base(static_cast<std::size_t>(n), 0.0);
    for (int line = k_min; line <= k_max; ++line) {
      // A cos(w t + phi) has DFT bins n A/2 e^{+-j phi} at +-line.
      const std::complex<double> c = std::polar(0.5 * n * amp, phase(rng));
      base[line] = c;
      base[n - line] = std::conj(c);
    }
    for (int order = 0; order < 3; ++order) {
      for (int b = 0; b < n; ++b) {
        const int signed_bin = b <= n / 2 ? b : b - n;
        const std::complex<double> jw(0.0, 2.0 * kPi * signed_bin / t_rec);
        spec[b] = base[b] * (order == 0 ? 1.0 : order == 1 ? jw : jw * jw);
      }
      fft.inv(series, spec);
      SampleMatrix& dst = order == 0 ? out.x_true_m : order == 1 ? out.v_true_mps : out.a_true_mps2;
      for (int s = 0; s < n; ++s) dst(s, axis) = series[s];
    }
  }
  out.f_true_n = out.a_true_mps2 * m.transpose() + out.v_true_mps * d.transpose() +
                 out.x_true_m * k.transpose();
  for (int axis = 0; axis < 3; ++axis) out.x_true_m.col(axis).array() += o.offset_m[axis];

  PerturbationRecording& r = out.recording;
  r.t_s.resize(n);
  for (int s = 0; s < n; ++s) r.t_s[s] = s / o.sample_rate_hz;
  r.x_m = out.x_true_m;
  r.f_n = out.f_true_n;
  const double pos_std = o.position_noise_rel * o.rms_displacement_m;
  for (int axis = 0; axis < 3; ++axis) {
    const double f_rms = std::sqrt(out.f_true_n.col(axis).squaredNorm() / n);
    out.force_noise_std_n[axis] = o.force_noise_rel * f_rms;
  }
  // Noise drawn after all phases, sample-major, so a given seed is reproducible.
  for (int s = 0; s < n; ++s)
    for (int axis = 0; axis < 3; ++axis) {
      r.f_n(s, axis) += out.force_noise_std_n[axis] * normal(rng);
      r.x_m(s, axis) += pos_std * normal(rng);
    }
  return out;
}

void WriteSyntheticPerturbationCsv(const std::string& path, const Eigen::Matrix3d& m,
                                   const Eigen::Matrix3d& d, const Eigen::Matrix3d& k,
                                   const SyntheticOptions& o) {
  const SyntheticRecording syn = GeneratePerturbation(m, d, k, o);
  std::ostringstream settings;
  settings << "sample_rate_hz=" << o.sample_rate_hz << " duration_s=" << o.duration_s
           << " f_min_hz=" << o.f_min_hz << " f_max_hz=" << o.f_max_hz
           << " rms_displacement_m=" << o.rms_displacement_m
           << " force_noise_rel=" << o.force_noise_rel
           << " position_noise_rel=" << o.position_noise_rel << " seed=" << o.seed;
  WritePerturbationCsv(
      path, syn.recording,
      {"tonus synthetic perturbation (random-phase multisine), not measured", settings.str(),
       "true M_kg (row-major) = " + MatrixText(m), "true D_Nspm (row-major) = " + MatrixText(d),
       "true K_Npm (row-major) = " + MatrixText(k)});
}

}  // namespace tonus::identification
