#pragma once
// IMP YAML: the output of `tonus identify` (spec §4.2). Layout (matrices row-major, SI units):
//
//   format: tonus-impedance
//   version: 1
//   source: PERT.csv                  # recording identified
//   units: {I_H: kg, D_H: N s/m, K_H: N/m, band: Hz}
//   I_H: [9 numbers]                  # F = I x'' + D x' + K x, base frame
//   D_H: [9 numbers]
//   K_H: [9 numbers]
//   band: {low_hz: .., high_hz: .., n_frequency_points: .., resolution_hz: ..}
//   welch: {segment_length_s: .., overlap: .., n_segments: .., sample_rate_hz: .., detrend: ..}
//   quality:                          # per entry, row-major (force axis i, displacement axis j)
//     vaf: [9], mean_coherence: [9], residual_rms_Npm: [9]
//   warnings: [strings]

#include <string>

#include "identification/identify.hpp"

namespace tonus::identification {

// The YAML text for a result (no file I/O).
std::string ImpedanceYaml(const IdentifyResult& result, const IdentifyOptions& options,
                          const std::string& source);

// Writes ImpedanceYaml atomically (core::WriteFileAtomically): never a partial file.
void WriteImpedanceYaml(const std::string& path, const IdentifyResult& result,
                        const IdentifyOptions& options, const std::string& source);

// Reads back I_H, D_H, K_H, band and quality (the FRF is not stored). Throws std::runtime_error
// naming the file and key on missing/ill-sized/non-finite entries, and file:line:field on a
// non-positive diagonal of I_H, D_H or K_H (NonPhysicalEntries).
IdentifyResult ReadImpedanceYaml(const std::string& path);

}  // namespace tonus::identification
