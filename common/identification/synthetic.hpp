#pragma once
// Synthetic perturbation experiments with a known impedance, for tests and for the shipped
// default damping table (spec §2.8: "produced by the project's own identification run on
// synthetic perturbation data").
//
// Displacement: per axis an independent random-phase multisine with flat amplitude on every
// line k / T_record between f_min_hz and f_max_hz (i.e. on the record's own DFT grid), scaled
// to rms_displacement_m. Because the lines sit on the record's DFT grid the signal and its
// derivatives are exact trigonometric polynomials, computed by inverse FFT: x' and x'' carry
// no numerical differentiation error, so F = M x'' + D x' + K x holds to rounding. Over a
// Welch segment (much shorter than the record) the signal is indistinguishable from
// band-limited Gaussian noise with a flat spectrum, and the three axes are independent, so
// S_XX is well conditioned at every bin in the band.
//
// Why flat displacement up to 15 Hz: it covers the 0-10 Hz fit band with margin for the Hann
// window's leakage at the band edge; with displacement flat, the force spectrum |G| |X| rises
// as w^2 above the arm's natural frequency (2-5 Hz), which gives the inertia and damping terms
// good signal; the Welch bias terms of a windowed derivative vanish for a flat input spectrum
// (see docs/identification.md). 2 mm RMS per axis is in the small-signal range used in arm
// perturbation studies (a few mm), where the arm behaves linearly.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "identification/perturbation.hpp"

namespace tonus::identification {

struct SyntheticOptions {
  double sample_rate_hz = 1000.0;     // [Hz] F/T and robot-state rate of a typical cobot
  double duration_s = 60.0;           // [s] record length (29 Welch segments of 4 s at 50 %)
  double f_min_hz = 0.2;              // [Hz] lowest excited line (> 0: no drift of the mean)
  double f_max_hz = 15.0;             // [Hz] highest excited line
  double rms_displacement_m = 0.002;  // [m] RMS displacement per axis
  double force_noise_rel = 0.01;      // [-] white force noise std / RMS noise-free force, per axis
  double position_noise_rel = 0.0;    // [-] white position noise std / rms_displacement_m
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // [m] hand position about which it moves
  std::uint64_t seed = 12345;                          // RNG seed (phases and noise)
  bool IsValid(std::string* why) const;
};

struct SyntheticRecording {
  PerturbationRecording recording;  // measured (noisy) x and F
  SampleMatrix x_true_m;            // noise-free displacement [m] (offset included)
  SampleMatrix v_true_mps;          // exact velocity [m/s]
  SampleMatrix a_true_mps2;         // exact acceleration [m/s^2]
  SampleMatrix f_true_n;            // noise-free force M a + D v + K (x - offset) [N]
  Eigen::Vector3d force_noise_std_n = Eigen::Vector3d::Zero();  // [N] per axis, as applied
  int n_lines = 0;                                              // excited lines per axis
};

// Generates the experiment for the arm impedance (M [kg], D [N s/m], K [N/m], base frame,
// F = force the arm exerts back on the handle). Throws std::invalid_argument on bad options.
SyntheticRecording GeneratePerturbation(const Eigen::Matrix3d& m, const Eigen::Matrix3d& d,
                                        const Eigen::Matrix3d& k, const SyntheticOptions& options);

// GeneratePerturbation + WritePerturbationCsv with the true parameters and options in comments.
void WriteSyntheticPerturbationCsv(const std::string& path, const Eigen::Matrix3d& m,
                                   const Eigen::Matrix3d& d, const Eigen::Matrix3d& k,
                                   const SyntheticOptions& options);

}  // namespace tonus::identification
