#include "emg/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace tonus::emg {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

template <typename Sample>
std::vector<ChannelValues> Envelopes(const std::vector<Sample>& samples,
                                     const EnvelopeConfig& config) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument(why);
  std::vector<EnvelopeFilter> filters(kMyoChannels, EnvelopeFilter(config));
  std::vector<ChannelValues> out(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i)
    for (std::size_t c = 0; c < kMyoChannels; ++c)
      out[i][c] = filters[c].Step(static_cast<double>(samples[i][c]));
  return out;
}

std::size_t SkipSamples(double skip_s, const EnvelopeConfig& config) {
  return static_cast<std::size_t>(std::ceil(skip_s * config.sample_rate_hz));
}

template <typename Sample>
ChannelValues MeanEnvelope(const std::vector<Sample>& samples, const EnvelopeConfig& envelope,
                           const MvcConfig& mvc, const char* what) {
  std::string why;
  if (!mvc.IsValid(&why)) throw std::invalid_argument(why);
  const std::size_t skip = SkipSamples(mvc.skip_s, envelope);
  const std::size_t min_samples = skip + SkipSamples(1.0, envelope);
  if (samples.size() < min_samples)
    throw std::invalid_argument(std::string(what) + " recording has " +
                                std::to_string(samples.size()) +
                                " samples, needs >= " + std::to_string(min_samples) +
                                " (skip_s + 1 s at " + Num(envelope.sample_rate_hz) + " Hz)");
  const std::vector<ChannelValues> env = Envelopes(samples, envelope);
  ChannelValues result{};
  for (std::size_t c = 0; c < kMyoChannels; ++c) {
    double sum = 0.0;
    for (std::size_t i = skip; i < env.size(); ++i) sum += env[i][c];
    result[c] = sum / static_cast<double>(env.size() - skip);
  }
  return result;
}

template <typename Sample>
ChannelValues Mvc(const std::vector<Sample>& samples, const EnvelopeConfig& envelope,
                  const MvcConfig& mvc) {
  const ChannelValues result = MeanEnvelope(samples, envelope, mvc, "MVC");
  for (std::size_t c = 0; c < kMyoChannels; ++c) {
    if (!(result[c] > 0.0) || !std::isfinite(result[c]))
      throw std::runtime_error("MVC of channel " + std::to_string(c) + " = " + Num(result[c]) +
                               " must be finite and > 0 (dead or disconnected pod?)");
  }
  return result;
}

}  // namespace

std::vector<ChannelValues> ComputeEnvelopes(const std::vector<RawEmgSample>& samples,
                                            const EnvelopeConfig& config) {
  return Envelopes(samples, config);
}
std::vector<ChannelValues> ComputeEnvelopes(const std::vector<ChannelValues>& samples,
                                            const EnvelopeConfig& config) {
  return Envelopes(samples, config);
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) throw std::invalid_argument("Quantile of an empty set");
  if (!(q >= 0.0 && q <= 1.0))
    throw std::invalid_argument("Quantile q = " + Num(q) + " not in [0, 1]");
  const auto rank =
      static_cast<std::size_t>(std::floor(q * static_cast<double>(values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank),
                   values.end());
  return values[rank];
}

bool MvcConfig::IsValid(std::string* why) const {
  std::string msg;
  if (!std::isfinite(skip_s) || skip_s < 0.0)
    msg = "emg.mvc.skip_s = " + Num(skip_s) + " s must be finite and >= 0";
  else
    return true;
  if (why) *why = msg;
  return false;
}

bool ContrastConfig::IsValid(std::string* why) const {
  std::string msg;
  if (!std::isfinite(margin_s) || margin_s < 0.0)
    msg = "emg.contrast.margin_s = " + Num(margin_s) + " s must be finite and >= 0";
  else if (!std::isfinite(skip_s) || skip_s < 0.0)
    msg = "emg.contrast.skip_s = " + Num(skip_s) + " s must be finite and >= 0";
  else
    return true;
  if (why) *why = msg;
  return false;
}

ChannelValues ComputeMvc(const std::vector<RawEmgSample>& samples, const EnvelopeConfig& envelope,
                         const MvcConfig& mvc) {
  return Mvc(samples, envelope, mvc);
}
ChannelValues ComputeMvc(const std::vector<ChannelValues>& samples, const EnvelopeConfig& envelope,
                         const MvcConfig& mvc) {
  return Mvc(samples, envelope, mvc);
}

ChannelValues ComputeRestLevel(const std::vector<RawEmgSample>& samples,
                               const EnvelopeConfig& envelope, const MvcConfig& window,
                               double quantile) {
  MeanEnvelope(samples, envelope, window, "rest");  // validates window and length
  const std::vector<ChannelValues> env = Envelopes(samples, envelope);
  const std::size_t skip = SkipSamples(window.skip_s, envelope);
  ChannelValues result{};
  std::vector<double> column(env.size() - skip);
  for (std::size_t c = 0; c < kMyoChannels; ++c) {
    for (std::size_t i = skip; i < env.size(); ++i) column[i - skip] = env[i][c];
    result[c] = std::max(0.0, Quantile(column, quantile));
  }
  return result;
}

ChannelValues ActivationContrast(const MyoRecording& recording, const EnvelopeConfig& envelope,
                                 const ContrastConfig& contrast) {
  std::string why;
  if (!contrast.IsValid(&why)) throw std::invalid_argument(why);
  if (recording.labels.size() != recording.samples.size())
    throw std::invalid_argument(recording.file + ": " + std::to_string(recording.labels.size()) +
                                " labels for " + std::to_string(recording.samples.size()) +
                                " samples");
  const std::vector<ChannelValues> env = Envelopes(recording.samples, envelope);
  const std::size_t n = env.size();
  const std::size_t skip = SkipSamples(contrast.skip_s, envelope);
  const auto margin = static_cast<long>(SkipSamples(contrast.margin_s, envelope));
  // Distance (samples) of each sample to the nearest label change, forward and backward passes.
  std::vector<long> distance(n, static_cast<long>(n));
  for (std::size_t i = 1; i < n; ++i)
    distance[i] = recording.labels[i] != recording.labels[i - 1] ? 0 : distance[i - 1] + 1;
  for (std::size_t i = n - 1; i-- > 0;)
    distance[i] = std::min(
        distance[i], recording.labels[i] != recording.labels[i + 1] ? 0 : distance[i + 1] + 1);
  ChannelValues active_sum{}, rest_sum{};
  std::size_t active_n = 0, rest_n = 0;
  for (std::size_t i = skip; i < n; ++i) {
    if (distance[i] < margin) continue;
    const bool active = recording.labels[i] != 0;
    (active ? active_n : rest_n) += 1;
    for (std::size_t c = 0; c < kMyoChannels; ++c) (active ? active_sum : rest_sum)[c] += env[i][c];
  }
  if (active_n == 0 || rest_n == 0)
    throw std::invalid_argument(recording.file + ": contrast needs active and rest samples, got " +
                                std::to_string(active_n) + " active and " + std::to_string(rest_n) +
                                " rest after the margins");
  ChannelValues result{};
  for (std::size_t c = 0; c < kMyoChannels; ++c) {
    const double rest_mean = rest_sum[c] / static_cast<double>(rest_n);
    const double active_mean = active_sum[c] / static_cast<double>(active_n);
    // A channel that is exactly flat at rest but moves when active is maximally contrasting.
    result[c] = rest_mean > 0.0 ? active_mean / rest_mean : (active_mean > 0.0 ? HUGE_VAL : 1.0);
  }
  return result;
}

std::pair<int, int> PickTwoMostActive(const ChannelValues& contrast) {
  int first = 0;
  for (int c = 1; c < static_cast<int>(kMyoChannels); ++c)
    if (contrast[c] > contrast[first]) first = c;
  int second = first == 0 ? 1 : 0;
  for (int c = 0; c < static_cast<int>(kMyoChannels); ++c)
    if (c != first && contrast[c] > contrast[second]) second = c;
  return {first, second};
}

std::pair<int, int> PickBicepsTriceps(const ChannelValues& flexion_contrast,
                                      const ChannelValues& extension_contrast) {
  const int biceps = PickTwoMostActive(flexion_contrast).first;
  int triceps = biceps == 0 ? 1 : 0;
  for (int c = 0; c < static_cast<int>(kMyoChannels); ++c)
    if (c != biceps && extension_contrast[c] > extension_contrast[triceps]) triceps = c;
  return {biceps, triceps};
}

}  // namespace tonus::emg
