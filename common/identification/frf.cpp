#include "identification/frf.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

namespace tonus::identification {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Removes the mean or the least-squares line from `v` in place.
void ApplyDetrend(Detrend detrend, std::vector<double>* v) {
  if (detrend == Detrend::kNone || v->empty()) return;
  const auto n = static_cast<double>(v->size());
  double mean = 0.0;
  for (double s : *v) mean += s;
  mean /= n;
  double slope = 0.0;
  const double centre = 0.5 * (n - 1.0);
  if (detrend == Detrend::kLinear && v->size() > 1) {
    double num = 0.0, den = 0.0;
    for (std::size_t k = 0; k < v->size(); ++k) {
      const double u = static_cast<double>(k) - centre;
      num += u * ((*v)[k] - mean);
      den += u * u;
    }
    slope = num / den;
  }
  for (std::size_t k = 0; k < v->size(); ++k)
    (*v)[k] -= mean + slope * (static_cast<double>(k) - centre);
}

int SegmentSamples(double sample_rate_hz, const WelchOptions& o) {
  return static_cast<int>(std::lround(o.segment_length_s * sample_rate_hz));
}

int SegmentStep(int segment_samples, const WelchOptions& o) {
  const long step = std::lround(segment_samples * (1.0 - o.overlap));
  return static_cast<int>(step < 1 ? 1 : step);
}

}  // namespace

bool WelchOptions::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (!(segment_length_s > 0.0 && std::isfinite(segment_length_s))) {
    msg << "welch.segment_length_s = " << segment_length_s << " must be > 0";
  } else if (!(overlap >= 0.0 && overlap < 1.0)) {
    msg << "welch.overlap = " << overlap << " must be in [0, 1)";
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

int CountSegments(std::size_t n_samples, double sample_rate_hz, const WelchOptions& options) {
  const int seg = SegmentSamples(sample_rate_hz, options);
  if (seg < 4 || n_samples < static_cast<std::size_t>(seg)) return 0;
  const int step = SegmentStep(seg, options);
  return static_cast<int>((n_samples - static_cast<std::size_t>(seg)) / step) + 1;
}

FrequencyResponse EstimateFrequencyResponse(const PerturbationRecording& r,
                                            const WelchOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  const double fs = r.SampleRate();
  const int seg = SegmentSamples(fs, options);
  const int n_seg = CountSegments(r.size(), fs, options);
  if (n_seg < 1)
    throw std::invalid_argument("welch: recording of " + std::to_string(r.size()) + " samples at " +
                                std::to_string(fs) + " Hz is shorter than one " +
                                std::to_string(options.segment_length_s) + " s segment (" +
                                std::to_string(seg) + " samples, need >= 4)");
  const int step = SegmentStep(seg, options);
  const int n_bins = seg / 2;  // bins 1..seg/2 (DC dropped)

  // Periodic Hann: the DFT of a bin-periodic line then spreads to exactly +-1 bin, which the
  // noise-free test relies on; it is also the usual choice for spectral estimation.
  std::vector<double> window(static_cast<std::size_t>(seg));
  for (int k = 0; k < seg; ++k) window[k] = 0.5 - 0.5 * std::cos(2.0 * kPi * k / seg);

  std::vector<Matrix3cd> sxx(n_bins, Matrix3cd::Zero()), sfx(n_bins, Matrix3cd::Zero());
  std::vector<Eigen::Vector3d> sff(n_bins, Eigen::Vector3d::Zero());

  Eigen::FFT<double> fft;
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<double> buffer(static_cast<std::size_t>(seg));
  std::vector<std::complex<double>> spectrum;
  std::vector<std::vector<std::complex<double>>> spectra(6);  // x, y, z, fx, fy, fz

  for (int s = 0; s < n_seg; ++s) {
    const Eigen::Index start = static_cast<Eigen::Index>(s) * step;
    for (int c = 0; c < 6; ++c) {
      for (int k = 0; k < seg; ++k)
        buffer[k] = c < 3 ? r.x_m(start + k, c) : r.f_n(start + k, c - 3);
      ApplyDetrend(options.detrend, &buffer);
      for (int k = 0; k < seg; ++k) buffer[k] *= window[k];
      fft.fwd(spectrum, buffer);
      spectra[c] = spectrum;
    }
    for (int b = 0; b < n_bins; ++b) {
      Eigen::Vector3cd x, f;
      for (int a = 0; a < 3; ++a) {
        x[a] = spectra[a][b + 1];
        f[a] = spectra[a + 3][b + 1];
      }
      sxx[b] += x * x.adjoint();
      sfx[b] += f * x.adjoint();
      sff[b] += f.cwiseAbs2();
    }
  }

  FrequencyResponse out;
  out.n_segments = n_seg;
  out.segment_samples = seg;
  out.sample_rate_hz = fs;
  out.f_hz.resize(n_bins);
  out.g.resize(n_bins);
  out.coherence.resize(n_bins);
  out.input_condition.resize(n_bins);
  Eigen::SelfAdjointEigenSolver<Matrix3cd> eig;
  for (int b = 0; b < n_bins; ++b) {
    out.f_hz[b] = (b + 1) * fs / seg;
    eig.compute(sxx[b]);
    const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending, real
    const double cond = lambda[0] > 0.0 ? lambda[2] / lambda[0] : INFINITY;
    out.input_condition[b] = cond;
    // 1e12: beyond this the inverse loses all significant digits of the smallest direction.
    if (!(lambda[2] > 0.0) || !(cond < 1e12)) {
      out.g[b].setZero();
      out.coherence[b].setZero();
      continue;
    }
    const Matrix3cd inv = eig.eigenvectors() *
                          lambda.cwiseInverse().cast<std::complex<double>>().asDiagonal() *
                          eig.eigenvectors().adjoint();
    out.g[b] = sfx[b] * inv;
    const Matrix3cd explained = out.g[b] * sfx[b].adjoint();  // = S_FX S_XX^-1 S_XF
    for (int i = 0; i < 3; ++i)
      out.coherence[b][i] =
          sff[b][i] > 0.0 ? std::min(1.0, explained(i, i).real() / sff[b][i]) : 0.0;
  }
  return out;
}

}  // namespace tonus::identification
