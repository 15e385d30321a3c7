#include "emg/envelope.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tonus::emg {

bool EnvelopeConfig::IsValid(std::string* why) const {
  if (!IsValidCutoff(highpass_hz, sample_rate_hz, "emg.envelope.highpass_hz", why)) return false;
  if (!IsValidCutoff(lowpass_hz, sample_rate_hz, "emg.envelope.lowpass_hz", why)) return false;
  return true;
}

namespace {
const EnvelopeConfig& Checked(const EnvelopeConfig& config) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument(why);
  return config;
}
}  // namespace

EnvelopeFilter::EnvelopeFilter(const EnvelopeConfig& config)
    : highpass_(DesignButterworth(FilterType::kHighPass, Checked(config).highpass_hz,
                                  config.sample_rate_hz)),
      lowpass_(DesignButterworth(FilterType::kLowPass, config.lowpass_hz, config.sample_rate_hz)) {}

double EnvelopeFilter::Step(double x) {
  if (!started_) {
    highpass_.ResetToSteadyState(x);
    lowpass_.Reset();
    started_ = true;
  }
  const double rectified = std::abs(highpass_.Step(x));
  // A 2nd-order Butterworth low-pass undershoots by ~4 % after a falling edge, which can take
  // the smoothed value of a non-negative signal slightly below 0; an amplitude is >= 0, so the
  // output (not the filter state) is clamped.
  return std::max(0.0, lowpass_.Step(rectified));
}

}  // namespace tonus::emg
