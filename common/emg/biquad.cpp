#include "emg/biquad.hpp"

#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>

namespace tonus::emg {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kSqrt2 = 1.41421356237309504880;
}  // namespace

bool IsValidCutoff(double cutoff_hz, double sample_rate_hz, const std::string& name,
                   std::string* why) {
  std::ostringstream msg;
  msg.precision(10);
  if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0) {
    msg << name << ": sample rate " << sample_rate_hz << " Hz must be finite and > 0";
  } else if (!std::isfinite(cutoff_hz) || cutoff_hz <= 0.0) {
    msg << name << " = " << cutoff_hz << " Hz must be finite and > 0";
  } else if (cutoff_hz >= 0.5 * sample_rate_hz) {
    msg << name << " = " << cutoff_hz << " Hz must be < Nyquist " << 0.5 * sample_rate_hz
        << " Hz (sample rate " << sample_rate_hz << " Hz)";
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

BiquadCoefficients DesignButterworth(FilterType type, double cutoff_hz, double sample_rate_hz) {
  std::string why;
  if (!IsValidCutoff(cutoff_hz, sample_rate_hz, "butterworth cutoff", &why))
    throw std::invalid_argument(why);
  // Pre-warped analog cut-off (in units of 2/T): the bilinear map sends analog K to digital fc.
  const double k = std::tan(kPi * cutoff_hz / sample_rate_hz);
  const double k2 = k * k;
  const double norm = 1.0 / (1.0 + kSqrt2 * k + k2);
  BiquadCoefficients c;
  c.a1 = 2.0 * (k2 - 1.0) * norm;
  c.a2 = (1.0 - kSqrt2 * k + k2) * norm;
  if (type == FilterType::kLowPass) {
    c.b0 = k2 * norm;  // numerator K^2 (1 + z^-1)^2
    c.b1 = 2.0 * c.b0;
    c.b2 = c.b0;
  } else {
    c.b0 = norm;  // numerator (1 - z^-1)^2
    c.b1 = -2.0 * norm;
    c.b2 = norm;
  }
  return c;
}

double MagnitudeResponse(const BiquadCoefficients& c, double f_hz, double sample_rate_hz) {
  const std::complex<double> z1 = std::polar(1.0, -2.0 * kPi * f_hz / sample_rate_hz);  // z^-1
  const std::complex<double> num = c.b0 + z1 * (c.b1 + z1 * c.b2);
  const std::complex<double> den = 1.0 + z1 * (c.a1 + z1 * c.a2);
  return std::abs(num / den);
}

double Biquad::DcGain() const { return (c_.b0 + c_.b1 + c_.b2) / (1.0 + c_.a1 + c_.a2); }

void Biquad::ResetToSteadyState(double x) {
  // With constant input x the output is y = DcGain x; solve the state update for a fixed point.
  const double y = DcGain() * x;
  s2_ = c_.b2 * x - c_.a2 * y;
  s1_ = y - c_.b0 * x;
}

}  // namespace tonus::emg
