#include "emg/session_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace tonus::emg {
namespace {

int64_t Ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

std::string Num(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

}  // namespace

bool SessionCalibrationOptions::IsValid(std::string* why) const {
  std::ostringstream s;
  if (!envelope.IsValid(why)) return false;
  if (!(rest_start_s >= 0.0 && rest_start_s < rest_end_s))
    s << "rest window " << rest_start_s << ".." << rest_end_s << " s must satisfy 0 <= start < end";
  else if (!(rest_end_s <= mvc_start_s && mvc_start_s + mvc_edge_s < mvc_end_s))
    s << "mvc window " << mvc_start_s << ".." << mvc_end_s << " s (edge " << mvc_edge_s
      << " s) must start after the rest window ends (" << rest_end_s << " s) and be longer than "
      << "its edge";
  else if (!(mvc_lead_s >= 0.0 && mvc_edge_s >= 0.0))
    s << "mvc lead / edge " << mvc_lead_s << " / " << mvc_edge_s << " s must be >= 0";
  else if (!(rest_quantile >= 0.0 && rest_quantile <= 1.0))
    s << "rest quantile " << rest_quantile << " must be in [0, 1]";
  else if ((biceps_channel < -1 || biceps_channel > 7) ||
           (triceps_channel < -1 || triceps_channel > 7) ||
           ((biceps_channel == -1) != (triceps_channel == -1)) ||
           (biceps_channel >= 0 && biceps_channel == triceps_channel))
    s << "channels " << biceps_channel << " / " << triceps_channel
      << " must both be -1 (picked) or two different channels in 0..7";
  if (s.str().empty()) return true;
  if (why) *why = s.str();
  return false;
}

SessionCalibration CalibrateSession(const std::vector<int64_t>& stamps_ns,
                                    const std::vector<RawEmgSample>& samples,
                                    const SessionCalibrationOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  if (stamps_ns.size() != samples.size() || samples.empty())
    throw std::invalid_argument("no EMG samples (or stamps and samples differ in number)");
  SessionCalibration r;
  const int64_t first = stamps_ns.front();
  const double length_s = static_cast<double>(stamps_ns.back() - first) * 1e-9;
  if (length_s < o.mvc_end_s)
    throw std::invalid_argument("the recording is " + Num(length_s) +
                                " s long, shorter than the MVC window's end " + Num(o.mvc_end_s) +
                                " s");

  // Rest floor: the samples before rest_end_s, the first rest_start_s skipped (service: same).
  std::vector<RawEmgSample> rest;
  const int64_t rest_end = first + Ns(o.rest_end_s);
  for (std::size_t i = 0; i < samples.size() && stamps_ns[i] < rest_end; ++i)
    rest.push_back(samples[i]);
  MvcConfig rest_window;
  rest_window.skip_s = o.rest_start_s;
  r.rest = ComputeRestLevel(rest, o.envelope, rest_window, o.rest_quantile);
  {
    const auto env = ComputeEnvelopes(rest, o.envelope);
    const auto skip =
        static_cast<std::size_t>(std::ceil(o.rest_start_s * o.envelope.sample_rate_hz));
    for (std::size_t c = 0; c < kMyoChannels; ++c) {
      double sum = 0.0;
      for (std::size_t i = skip; i < env.size(); ++i) sum += env[i][c];
      r.rest_mean[c] = sum / static_cast<double>(env.size() - skip);
    }
    r.rest_samples = env.size() - skip;
  }

  // MVC: [start - lead, end) through the filters, lead + edge skipped: emg::ComputeMvc's mean
  // envelope, computed per channel here so that a dead unused pod does not fail the others.
  const double begin_s = std::max(0.0, o.mvc_start_s - o.mvc_lead_s);
  const double lead_s = o.mvc_start_s - begin_s;
  std::vector<RawEmgSample> window;
  const int64_t begin = first + Ns(begin_s), end = first + Ns(o.mvc_end_s);
  const int64_t contraction = first + Ns(o.mvc_start_s + o.mvc_edge_s);
  std::size_t contraction_samples = 0;
  ChannelValues saturated{};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (stamps_ns[i] < begin || stamps_ns[i] >= end) continue;
    window.push_back(samples[i]);
    if (stamps_ns[i] < contraction) continue;
    ++contraction_samples;
    for (std::size_t c = 0; c < kMyoChannels; ++c)
      if (samples[i][c] == -128 || samples[i][c] == 127) saturated[c] += 1.0;
  }
  const auto skip =
      static_cast<std::size_t>(std::ceil((lead_s + o.mvc_edge_s) * o.envelope.sample_rate_hz));
  if (window.size() < skip + static_cast<std::size_t>(o.envelope.sample_rate_hz))
    throw std::invalid_argument("the MVC window " + Num(o.mvc_start_s) + ".." + Num(o.mvc_end_s) +
                                " s holds " + std::to_string(window.size()) +
                                " samples, fewer than its skipped start plus 1 s");
  const auto env = ComputeEnvelopes(window, o.envelope);
  for (std::size_t c = 0; c < kMyoChannels; ++c) {
    double sum = 0.0;
    for (std::size_t i = skip; i < env.size(); ++i) sum += env[i][c];
    r.mvc[c] = sum / static_cast<double>(env.size() - skip);
    r.saturation[c] =
        contraction_samples ? saturated[c] / static_cast<double>(contraction_samples) : 0.0;
  }
  r.mvc_samples = env.size() - skip;

  // Dead pods: no signal at all over the recording (a lifted electrode, a broken channel).
  for (std::size_t c = 0; c < kMyoChannels; ++c) {
    double mean = 0.0, sq = 0.0;
    for (const auto& s : samples) mean += s[c];
    mean /= static_cast<double>(samples.size());
    for (const auto& s : samples) sq += (s[c] - mean) * (s[c] - mean);
    r.raw_std[c] = std::sqrt(sq / static_cast<double>(samples.size()));
    const bool dead = r.raw_std[c] < o.dead_std_counts;
    if (dead) r.dead.push_back(static_cast<int>(c));
    r.contrast[c] = dead ? 0.0 : r.mvc[c] / std::max(r.rest_mean[c], 1e-9);
  }

  // Channels: the two of highest contrast, highest first as biceps. A co-contraction alone
  // cannot tell which is which muscle; p and COC are symmetric in the two, so only the labels
  // depend on it (separate flexion/extension trials would: emg::PickBicepsTriceps).
  if (o.biceps_channel >= 0) {
    r.biceps_channel = o.biceps_channel;
    r.triceps_channel = o.triceps_channel;
  } else {
    const auto pick = PickTwoMostActive(r.contrast);
    r.biceps_channel = pick.first;
    r.triceps_channel = pick.second;
  }
  double best_other = 0.0;
  for (int c = 0; c < static_cast<int>(kMyoChannels); ++c)
    if (c != r.biceps_channel && c != r.triceps_channel)
      best_other = std::max(best_other, r.contrast[static_cast<std::size_t>(c)]);
  const auto b = static_cast<std::size_t>(r.biceps_channel);
  const auto t = static_cast<std::size_t>(r.triceps_channel);
  r.pick_margin = std::min(r.contrast[b], r.contrast[t]) / std::max(best_other, 1e-9);

  for (int c : {r.biceps_channel, r.triceps_channel}) {
    const auto u = static_cast<std::size_t>(c);
    const char* muscle = c == r.biceps_channel ? "biceps" : "triceps";
    if (std::find(r.dead.begin(), r.dead.end(), c) != r.dead.end() || !(r.mvc[u] > 0.0))
      throw std::invalid_argument(std::string("the ") + muscle + " channel " + std::to_string(c) +
                                  " is dead (raw std " + Num(r.raw_std[u]) + " counts, MVC " +
                                  Num(r.mvc[u]) + " counts)");
    if (r.contrast[u] < o.min_contrast)
      r.warnings.push_back(std::string(muscle) + " channel " + std::to_string(c) + ": contrast " +
                           Num(r.contrast[u]) + " below " + Num(o.min_contrast) +
                           " (MVC barely above rest: electrode off the muscle, or no contraction)");
    if (r.saturation[u] > o.max_saturation)
      r.warnings.push_back(std::string(muscle) + " channel " + std::to_string(c) + ": " +
                           Num(100.0 * r.saturation[u]) + " % of the MVC samples saturated (> " +
                           Num(100.0 * o.max_saturation) + " %): the MVC is underestimated");
    if (!(r.rest[u] < r.mvc[u]))
      r.warnings.push_back(std::string(muscle) + " channel " + std::to_string(c) + ": rest floor " +
                           Num(r.rest[u]) + " >= MVC " + Num(r.mvc[u]));
  }
  for (int c : r.dead)
    r.warnings.push_back("channel " + std::to_string(c) + " is dead (raw std " +
                         Num(r.raw_std[static_cast<std::size_t>(c)]) + " counts)");
  if (r.pick_margin < o.min_pick_margin)
    r.warnings.push_back("ambiguous channel choice: the weaker chosen contrast is only " +
                         Num(r.pick_margin) + " x the best other channel's (< " +
                         Num(o.min_pick_margin) + ")");
  return r;
}

}  // namespace tonus::emg
