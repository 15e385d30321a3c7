#pragma once
// Second-order Butterworth sections (low-pass / high-pass) designed by the bilinear transform
// with frequency pre-warping, run in Direct Form II transposed.
//
// Design: analog prototype H(s) = 1 / (s^2 + sqrt(2) s + 1) (low-pass; s^2 / (...) high-pass),
// scaled so that its cut-off maps exactly onto the requested digital cut-off:
// K = tan(pi fc / fs), s -> (1/K) (1 - z^-1) / (1 + z^-1). The digital magnitude response is
// therefore |H(f)| = 1 / sqrt(1 + (tan(pi f/fs) / K)^4) (low-pass), exactly -3.01 dB at fc.

#include <string>

namespace tonus::emg {

enum class FilterType { kLowPass, kHighPass };

// y[n] = b0 x[n] + b1 x[n-1] + b2 x[n-2] - a1 y[n-1] - a2 y[n-2]  (a0 normalised to 1).
struct BiquadCoefficients {
  double b0 = 1.0;
  double b1 = 0.0;
  double b2 = 0.0;
  double a1 = 0.0;
  double a2 = 0.0;
};

// Designs a 2nd-order Butterworth section. Throws std::invalid_argument (with the values) unless
// sample_rate_hz is finite and > 0 and 0 < cutoff_hz < sample_rate_hz / 2 (Nyquist).
BiquadCoefficients DesignButterworth(FilterType type, double cutoff_hz, double sample_rate_hz);

// Same checks as DesignButterworth without throwing; `why` (may be null) gets the reason,
// prefixed by `name` (e.g. "emg.envelope.lowpass_hz").
bool IsValidCutoff(double cutoff_hz, double sample_rate_hz, const std::string& name,
                   std::string* why);

// |H(e^{j 2 pi f / fs})| evaluated from the coefficients (f in Hz, fs in Hz).
double MagnitudeResponse(const BiquadCoefficients& c, double f_hz, double sample_rate_hz);

// One biquad with its state (two doubles). Step() does not allocate and never throws.
class Biquad {
 public:
  Biquad() = default;  // pass-through (b0 = 1)
  explicit Biquad(const BiquadCoefficients& coefficients) : c_(coefficients) {}

  double Step(double x) {
    // Direct Form II transposed: best numerical behaviour of the direct forms in floating point
    // and only two state variables.
    const double y = c_.b0 * x + s1_;
    s1_ = c_.b1 * x - c_.a1 * y + s2_;
    s2_ = c_.b2 * x - c_.a2 * y;
    return y;
  }

  // Zero state: as if the input had been 0 forever.
  void Reset() { s1_ = s2_ = 0.0; }
  // State as if the input had been `x` forever, so a constant input gives no start transient
  // (used to start a high-pass on a signal with a DC offset without a large initial spike).
  void ResetToSteadyState(double x);

  // Gain at DC, sum(b) / (1 + a1 + a2).
  double DcGain() const;
  const BiquadCoefficients& coefficients() const { return c_; }

 private:
  BiquadCoefficients c_;
  double s1_ = 0.0;
  double s2_ = 0.0;
};

}  // namespace tonus::emg
