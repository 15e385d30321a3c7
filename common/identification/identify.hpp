#pragma once
// Endpoint impedance identification (spec §2.9 first bullet, thesis eqs. 3.21-3.22): from a
// perturbation recording, the Welch H1 frequency response G(f) (see frf.hpp), then per entry
// (i, j) the fit G_ij(s) = I_ij s^2 + D_ij s + K_ij, s = j 2 pi f, over a band (default
// 0-10 Hz), by coherence-weighted linear least squares:
//   Re G_ij(w) = K_ij - I_ij w^2   (2 unknowns),   Im G_ij(w) = D_ij w   (1 unknown),
// weights = multiple coherence of force axis i at each bin. The two parts decouple, so the
// complex LS problem is exactly these two real ones.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "identification/frf.hpp"
#include "identification/perturbation.hpp"

namespace tonus::identification {

struct IdentifyOptions {
  WelchOptions welch;               // spectral estimation (segment length, overlap, detrend)
  double band_low_hz = 0.0;         // [Hz] lowest fitted frequency (thesis: 0-10 Hz)
  int min_bin = 2;                  // [-] lowest DFT bin index fitted, whatever band_low_hz says:
                                    // bin 0 is DC (removed by detrending) and bin 1 shares the
                                    // Hann main lobe with DC, so detrending distorts it (measured:
                                    // including it doubles the K error). 2 = 0.5 Hz at 4 s.
  double band_high_hz = 10.0;       // [Hz] highest fitted frequency (thesis: 0-10 Hz)
  bool coherence_weighting = true;  // weight bins by multiple coherence (spec); else uniform
  int min_segments = 8;             // [-] fewest Welch segments accepted: coherence is biased by
                                    // about 1/n_segments and S_XX (3x3) needs >= 3 to be regular
  int min_frequency_points = 6;     // [-] fewest bins in band (3 parameters per entry + margin)
  double low_coherence_warning = 0.5;  // [-] warn when an output's mean coherence is below
  RecordingChecks checks;              // applied to in-memory recordings too
  bool IsValid(std::string* why) const;
};

struct EntryQuality {
  double vaf = 0.0;             // [-] 1 - sum w|G - G_fit|^2 / sum w|G|^2 (1 = perfect fit)
  double mean_coherence = 0.0;  // [-] mean multiple coherence of force axis i over the band
  double residual_rms = 0.0;    // [N/m] sqrt(sum w |G - G_fit|^2 / sum w)
};

struct IdentifySummary {
  double band_low_hz = 0.0;              // [Hz] lowest bin actually fitted
  double band_high_hz = 0.0;             // [Hz] highest bin actually fitted
  int n_frequency_points = 0;            // bins in the fit
  int n_segments = 0;                    // Welch segments averaged
  double segment_length_s = 0.0;         // [s]
  double frequency_resolution_hz = 0.0;  // [Hz]
  double sample_rate_hz = 0.0;           // [Hz]
  std::size_t n_samples = 0;
  double duration_s = 0.0;            // [s]
  std::vector<std::string> warnings;  // e.g. low coherence, negative diagonal parameters
};

struct IdentifyResult {
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();    // I_H [N s^2/m = kg], base frame
  Eigen::Matrix3d damping = Eigen::Matrix3d::Zero();    // D_H [N s/m]
  Eigen::Matrix3d stiffness = Eigen::Matrix3d::Zero();  // K_H [N/m]
  EntryQuality quality[3][3];                           // per entry (force i, displacement j)
  IdentifySummary summary;
  FrequencyResponse frf;  // the estimate the fit was made on (all bins), for plots/diagnostics
};

// Fits I, D, K to an existing frequency response (exposed for tests and other estimators).
// Throws std::invalid_argument when the band has fewer than options.min_frequency_points bins
// or band_high_hz is above the response's highest (Nyquist) bin.
IdentifyResult FitImpedance(const FrequencyResponse& frf, const IdentifyOptions& options);

// Validates the recording (throws core::InputError naming file/line/field, including "too short
// for min_segments Welch segments"), refuses a band above the recording's Nyquist frequency
// (std::invalid_argument naming band_high_hz, Nyquist and the sample rate), estimates G(f) and
// fits it. Options are checked first
// (std::invalid_argument naming the field).
IdentifyResult Identify(const PerturbationRecording& recording, const IdentifyOptions& options);

// Physical plausibility of an identified arm: the diagonal of I_H [kg], D_H [N s/m] and K_H
// [N/m] must be positive (a mass, a dissipation, a restoring spring along each base axis).
// Returns one message per violated entry naming it, its value and the bound; empty when
// plausible. A band reaching past the arm's dynamics (e.g. up to Nyquist) typically fails this.
std::vector<std::string> NonPhysicalEntries(const Eigen::Matrix3d& inertia,
                                            const Eigen::Matrix3d& damping,
                                            const Eigen::Matrix3d& stiffness);

// Minimum record duration [s] for these options: segment * (1 + (min_segments - 1)(1 - overlap)).
double MinimumDuration(const IdentifyOptions& options);

}  // namespace tonus::identification
