#pragma once
// Multi-input frequency-response estimation by Welch's method (spec §2.9, thesis eq. 3.21).
//
// With X(f) the spectra of the three displacement axes and F(f) those of the three forces,
// F(f) = G(f) X(f). Averaged over segments (Hann window, overlap configurable, each segment
// detrended) the cross-spectral matrices S_XX = E[X X^H] (3x3) and S_FX = E[F X^H] (3x3) give
// the H1 estimate G = S_FX S_XX^{-1} per frequency, which is unbiased by force noise. Multiple
// coherence of output i: gamma_i^2 = (G S_XX G^H)_ii / (S_FF)_ii, the fraction of force i's
// power explained linearly by all three inputs (1 = noise-free linear).
//
// One-sided scaling is irrelevant for G and coherence (it cancels) and is not applied.

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "identification/perturbation.hpp"

namespace tonus::identification {

using Matrix3cd = Eigen::Matrix<std::complex<double>, 3, 3>;

enum class Detrend {
  kNone,    // use segments as they are
  kMean,    // remove each segment's mean (the hand's offset in the base frame)
  kLinear,  // remove each segment's least-squares line (offset and slow drift)
};

struct WelchOptions {
  double segment_length_s = 4.0;  // [s] segment length; frequency resolution = 1 / this.
                                  // 4 s gives 0.25 Hz bins (40 points in 0-10 Hz) and keeps the
                                  // Hann window's bias on K (about -M (2 pi / T)^2 / 3, i.e.
                                  // -0.8 N/m for 1 kg) well below 1 % of arm stiffness.
  double overlap = 0.5;           // [-] fraction of a segment shared with the next, [0, 1).
  Detrend detrend = Detrend::kLinear;  // slow voluntary drift of the hand is not perturbation.
  bool IsValid(std::string* why) const;
};

struct FrequencyResponse {
  std::vector<double> f_hz;                // bin frequencies [Hz], DC excluded, up to Nyquist
  std::vector<Matrix3cd> g;                // G(f): F = G X, [N/m]
  std::vector<Eigen::Vector3d> coherence;  // multiple coherence per force axis [-], 0..1
  std::vector<double> input_condition;     // cond(S_XX) [-]; large = inputs not independent
  int n_segments = 0;                      // segments averaged
  int segment_samples = 0;                 // samples per segment
  double sample_rate_hz = 0.0;             // [Hz]
};

// Number of Welch segments a record of `n_samples` gives with these options at `sample_rate_hz`.
int CountSegments(std::size_t n_samples, double sample_rate_hz, const WelchOptions& options);

// Estimates G(f) for all bins 0 < f <= Nyquist. Requires a validated recording and at least one
// full segment; throws std::invalid_argument otherwise. Bins where S_XX is singular (no input
// excitation) get G = 0 and coherence 0.
FrequencyResponse EstimateFrequencyResponse(const PerturbationRecording& recording,
                                            const WelchOptions& options);

}  // namespace tonus::identification
