#pragma once
// EMG amplitude envelope of one channel: offset removal (2nd-order Butterworth high-pass),
// full-wave rectification, smoothing (2nd-order Butterworth low-pass). Output in the input's
// units (int8 counts for the Myo); MVC normalisation is done by the caller (see
// CoactivationProcessor and calibration.hpp).

#include <string>

#include "emg/biquad.hpp"

namespace tonus::emg {

struct EnvelopeConfig {
  // Hz. Rate the samples arrive at; the Myo streams raw EMG at 200 Hz.
  double sample_rate_hz = 200.0;
  // Hz. Removes the electrode/ADC offset and motion artefacts (which live below ~10-20 Hz)
  // while keeping the 20-100 Hz part of the surface-EMG spectrum that a 200 Hz stream carries;
  // 20 Hz is the usual lower corner of surface-EMG recording (SENIAM/ISEK practice).
  double highpass_hz = 20.0;
  // Hz. Bandwidth of the envelope. Voluntary force modulation is below ~3-5 Hz; 3 Hz leaves
  // little ripple from the rectified 20-100 Hz carrier (>= 40 dB down at 30 Hz) and adds only
  // ~75 ms of group delay at DC (sqrt(2) / (2 pi fc)), fast enough to retune an admittance.
  double lowpass_hz = 3.0;

  // Names the offending field, e.g. "emg.envelope.lowpass_hz = -2 Hz must be finite and > 0".
  bool IsValid(std::string* why) const;
};

// Per-sample envelope of one channel; no allocation, no throw after construction.
class EnvelopeFilter {
 public:
  // Throws std::invalid_argument when !config.IsValid().
  explicit EnvelopeFilter(const EnvelopeConfig& config);

  // One raw sample in, the envelope (>= 0, input units) out. The first sample after
  // construction or Reset() starts the high-pass in steady state on that sample's value, so a
  // DC offset does not ring through; the low-pass starts at 0 and needs ~0.3 s (3 Hz) to settle.
  double Step(double x);
  void Reset() { started_ = false; }

 private:
  Biquad highpass_;
  Biquad lowpass_;
  bool started_ = false;
};

}  // namespace tonus::emg
