#pragma once
// A perturbation recording: endpoint displacement x(t) and restoring force F(t), 3 axes each,
// uniformly sampled, as used for impedance identification (spec §2.9, §4.2 `tonus identify`).
//
// CSV format (PERT): header `t,x,y,z,fx,fy,fz`; t in s, x/y/z in m (hand position, base frame;
// any constant offset is removed by the estimator's detrending), fx/fy/fz in N (the force the
// arm exerts on the handle, base frame). Leading '#' comment lines are allowed. Extra columns
// are ignored.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace tonus::identification {

using SampleMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3>;  // one row per sample

struct PerturbationRecording {
  std::string source;                     // file it came from ("" for in-memory); for messages
  Eigen::VectorXd t_s;                    // sample times [s], strictly increasing, uniform
  SampleMatrix x_m;                       // displacement/position [m], base frame
  SampleMatrix f_n;                       // restoring force [N], base frame
  std::vector<std::size_t> line_numbers;  // 1-based CSV line of each sample (empty: in-memory)

  std::size_t size() const { return static_cast<std::size_t>(t_s.size()); }
  // Mean sample period [s] from the first and last stamps; 0 for fewer than 2 samples.
  double MeanPeriod() const;
  double SampleRate() const;  // [Hz], 1 / MeanPeriod()
  double Duration() const;    // [s], last - first stamp + one period (the span the samples cover)
  // Line number for messages: the CSV line if known, else the 1-based sample index.
  std::size_t LineOf(std::size_t sample) const;
};

// Structural checks applied by the reader (and by Identify() on in-memory recordings).
struct RecordingChecks {
  // Fewest samples accepted [-]. 256 is far below any useful identification record (Identify
  // also requires enough Welch segments, see IdentifyOptions::min_segments) but rejects empty
  // and truncated files with a clear message before any spectral estimate is attempted.
  std::size_t min_samples = 256;
  // Largest accepted |dt_k - dt_mean| / dt_mean [-]. 1 % admits stamps rounded to 1 us up to
  // 10 kHz sampling; a timing error of 1 % of a 1 ms period shifts the phase at 10 Hz by
  // 2 pi * 10 Hz * 10 us = 0.6 mrad, negligible for the fit. Larger jitter or gaps (dropped
  // samples) mean the record is not uniformly sampled and the DFT-based estimate is invalid.
  double max_relative_jitter = 0.01;

  bool IsValid(std::string* why) const;
};

// Throws core::InputError naming file, line and field when the recording is too short,
// unevenly sampled, not strictly increasing in time, non-finite, or of inconsistent size.
void ValidateRecording(const PerturbationRecording& recording, const RecordingChecks& checks = {});

// Reads a PERT CSV (see above) and validates it; throws core::InputError (file:line: field).
PerturbationRecording ReadPerturbationCsv(const std::string& path,
                                          const RecordingChecks& checks = {});

// Writes a PERT CSV atomically (full round-trip precision); `comments` become '#' lines.
void WritePerturbationCsv(const std::string& path, const PerturbationRecording& recording,
                          const std::vector<std::string>& comments = {});

}  // namespace tonus::identification
