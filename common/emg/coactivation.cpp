#include "emg/coactivation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tonus::emg {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool Fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

template <typename Config>
const Config& Checked(const Config& config) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument(why);
  return config;
}

}  // namespace

double NormaliseEnvelope(double envelope, double rest, double mvc) {
  if (rest == 0.0) return envelope / mvc;  // no floor: the plain ratio, bit for bit
  if (!(envelope > rest)) return 0.0;
  return std::sqrt((envelope * envelope - rest * rest) / (mvc * mvc - rest * rest));
}

double CocIndexNoiseCorrected(double a, double b, double var_of_difference) {
  a = std::max(0.0, a);
  b = std::max(0.0, b);
  const double s = 0.5 * (a + b);
  if (!(s > 0.0)) return 0.0;
  const double d_obs = 0.5 * std::abs(a - b);
  const double d2 = d_obs * d_obs - 0.25 * std::max(0.0, var_of_difference);
  const double d = d2 > 0.0 ? std::sqrt(d2) : 0.0;
  return (s - d) / (s + d) * s * 100.0;
}

double CocIndex(double e_biceps, double e_triceps) {
  const double a = std::max(0.0, e_biceps);
  const double b = std::max(0.0, e_triceps);
  const double lo = std::min(a, b);
  const double hi = std::max(a, b);
  if (!(hi > 0.0)) return 0.0;  // 0/0: no activity -> no co-contraction
  return lo / hi * (lo + hi) / 2.0 * 100.0;
}

const char* ToString(ActivationLevel level) {
  switch (level) {
    case ActivationLevel::kLow:
      return "low";
    case ActivationLevel::kMid:
      return "mid";
    case ActivationLevel::kHigh:
      return "high";
    case ActivationLevel::kUnknown:
      break;
  }
  return "unknown";
}

const char* ToString(CoactivationStatus status) {
  switch (status) {
    case CoactivationStatus::kOk:
      return "ok";
    case CoactivationStatus::kSettling:
      return "settling";
    case CoactivationStatus::kWindowNotFull:
      return "window not full";
    case CoactivationStatus::kGap:
      return "gap in stamps; filters restarted";
    case CoactivationStatus::kNonFiniteInput:
      return "non-finite input; filters restarted";
    case CoactivationStatus::kStampNotIncreasing:
      return "stamp not increasing; sample ignored";
  }
  return "unknown status";
}

// ---- LevelClassifier -------------------------------------------------------------------------

bool LevelConfig::IsValid(std::string* why) const {
  if (!std::isfinite(low_mid_p) || low_mid_p <= 0.0)
    return Fail(why, "emg.level.low_mid_p = " + Num(low_mid_p) + " must be finite and > 0");
  if (!std::isfinite(mid_high_p) || mid_high_p <= low_mid_p)
    return Fail(why, "emg.level.mid_high_p = " + Num(mid_high_p) +
                         " must be finite and > emg.level.low_mid_p = " + Num(low_mid_p));
  if (!std::isfinite(hysteresis_p) || hysteresis_p < 0.0)
    return Fail(why, "emg.level.hysteresis_p = " + Num(hysteresis_p) + " must be finite and >= 0");
  if (hysteresis_p >= mid_high_p - low_mid_p)
    return Fail(why, "emg.level.hysteresis_p = " + Num(hysteresis_p) +
                         " must be < mid_high_p - low_mid_p = " + Num(mid_high_p - low_mid_p) +
                         " (dead bands would overlap)");
  if (hysteresis_p / 2.0 >= low_mid_p)
    return Fail(why, "emg.level.hysteresis_p = " + Num(hysteresis_p) +
                         " must be < 2 * low_mid_p = " + Num(2.0 * low_mid_p));
  return true;
}

LevelClassifier::LevelClassifier(const LevelConfig& config) : config_(Checked(config)) {}

ActivationLevel LevelClassifier::Update(double p) {
  if (!std::isfinite(p)) return level_;  // callers only pass valid p; keep the level otherwise
  const double boundary[2] = {config_.low_mid_p, config_.mid_high_p};
  int lvl;  // 0 low, 1 mid, 2 high
  if (level_ == ActivationLevel::kUnknown) {
    lvl = (p < boundary[0]) ? 0 : (p < boundary[1]) ? 1 : 2;
  } else {
    const double h = config_.hysteresis_p / 2.0;
    lvl = static_cast<int>(level_);
    while (lvl < 2 && p >= boundary[lvl] + h) ++lvl;
    while (lvl > 0 && p < boundary[lvl - 1] - h) --lvl;
  }
  level_ = static_cast<ActivationLevel>(lvl);
  return level_;
}

// ---- CoactivationWindow ----------------------------------------------------------------------

namespace {
int CheckedWindow(int window_samples) {
  if (window_samples < 1)
    throw std::invalid_argument("emg.window_samples = " + std::to_string(window_samples) +
                                " must be >= 1");
  return window_samples;
}
}  // namespace

CoactivationWindow::CoactivationWindow(int window_samples)
    : biceps_(static_cast<std::size_t>(CheckedWindow(window_samples)), 0.0),
      triceps_(static_cast<std::size_t>(window_samples), 0.0) {}

void CoactivationWindow::Push(double e_biceps, double e_triceps) {
  biceps_[next_] = e_biceps;
  triceps_[next_] = e_triceps;
  next_ = (next_ + 1) % size();
  if (count_ < size()) ++count_;
}

void CoactivationWindow::Reset() {
  next_ = 0;
  count_ = 0;
  std::fill(biceps_.begin(), biceps_.end(), 0.0);
  std::fill(triceps_.begin(), triceps_.end(), 0.0);
}

// Direct sums (2 W_s additions per sample, W_s = 40 by default) rather than a running sum: no
// round-off drift over hours of streaming, and cheap at 200 Hz. Unfilled slots hold 0.
double CoactivationWindow::MeanBiceps() const {
  if (count_ == 0) return kNaN;
  double sum = 0.0;
  for (double v : biceps_) sum += v;
  return sum / count_;
}

double CoactivationWindow::MeanSquaredDifference() const {
  if (count_ == 0) return kNaN;
  double sum = 0.0;
  for (std::size_t i = 0; i < biceps_.size(); ++i) {
    const double d = biceps_[i] - triceps_[i];
    sum += d * d;
  }
  return sum / count_;
}

double CoactivationWindow::MeanTriceps() const {
  if (count_ == 0) return kNaN;
  double sum = 0.0;
  for (double v : triceps_) sum += v;
  return sum / count_;
}

// ---- CoactivationProcessor -------------------------------------------------------------------

bool CoactivationConfig::IsValid(std::string* why) const {
  if (!envelope.IsValid(why)) return false;
  const int n = static_cast<int>(kMyoChannels);
  if (biceps_channel < 0 || biceps_channel >= n)
    return Fail(why, "emg.biceps_channel = " + std::to_string(biceps_channel) + " must be in 0.." +
                         std::to_string(n - 1));
  if (triceps_channel < 0 || triceps_channel >= n)
    return Fail(why, "emg.triceps_channel = " + std::to_string(triceps_channel) +
                         " must be in 0.." + std::to_string(n - 1));
  if (triceps_channel == biceps_channel)
    return Fail(why, "emg.triceps_channel = " + std::to_string(triceps_channel) +
                         " must differ from emg.biceps_channel");
  if (!std::isfinite(mvc_biceps) || mvc_biceps <= 0.0)
    return Fail(why, "emg.mvc_biceps = " + Num(mvc_biceps) + " must be finite and > 0");
  if (!std::isfinite(mvc_triceps) || mvc_triceps <= 0.0)
    return Fail(why, "emg.mvc_triceps = " + Num(mvc_triceps) + " must be finite and > 0");
  if (!(rest_biceps >= 0.0 && rest_biceps < mvc_biceps))
    return Fail(why, "emg.rest_biceps = " + Num(rest_biceps) +
                         " must be in [0, emg.mvc_biceps = " + Num(mvc_biceps) + ")");
  if (!(rest_triceps >= 0.0 && rest_triceps < mvc_triceps))
    return Fail(why, "emg.rest_triceps = " + Num(rest_triceps) +
                         " must be in [0, emg.mvc_triceps = " + Num(mvc_triceps) + ")");
  // Upper bound: 10 min of samples, far beyond any sensible window, keeps the buffer small.
  const double max_window = 600.0 * envelope.sample_rate_hz;
  if (window_samples < 1 || window_samples > max_window)
    return Fail(why, "emg.window_samples = " + std::to_string(window_samples) + " must be in 1.." +
                         Num(max_window) + " (10 min at sample_rate_hz)");
  if (coc_window_samples < 1 || coc_window_samples > max_window)
    return Fail(why, "emg.coc_window_samples = " + std::to_string(coc_window_samples) +
                         " must be in 1.." + Num(max_window) + " (10 min at sample_rate_hz)");
  if (!std::isfinite(settle_s) || settle_s < 0.0 || settle_s > 60.0)
    return Fail(why, "emg.settle_s = " + Num(settle_s) + " s must be in 0..60");
  const double period_s = 1.0 / envelope.sample_rate_hz;
  if (!std::isfinite(max_gap_s) || max_gap_s < period_s || max_gap_s > 60.0)
    return Fail(why, "emg.max_gap_s = " + Num(max_gap_s) + " s must be in one sample period (" +
                         Num(period_s) + " s)..60 s");
  return level.IsValid(why);
}

CoactivationProcessor::CoactivationProcessor(const CoactivationConfig& config)
    : config_(Checked(config)),
      biceps_filter_(config.envelope),
      triceps_filter_(config.envelope),
      window_(config.window_samples),
      coc_window_(config.coc_window_samples),
      classifier_(config.level),
      max_gap_ns_(static_cast<std::int64_t>(std::llround(config.max_gap_s * 1e9))),
      settle_samples_(
          static_cast<int>(std::ceil(config.settle_s * config.envelope.sample_rate_hz))) {}

void CoactivationProcessor::Restart() {
  biceps_filter_.Reset();
  triceps_filter_.Reset();
  window_.Reset();
  coc_window_.Reset();
  classifier_.Reset();
  samples_since_start_ = 0;
}

void CoactivationProcessor::Reset() {
  Restart();
  have_stamp_ = false;
  last_stamp_ns_ = 0;
}

CoactivationResult CoactivationProcessor::Step(const RawEmgSample& raw, std::int64_t stamp_ns) {
  std::array<double, kMyoChannels> sample;
  for (std::size_t c = 0; c < kMyoChannels; ++c) sample[c] = raw[c];
  return Step(sample, stamp_ns);
}

CoactivationResult CoactivationProcessor::Step(const std::array<double, kMyoChannels>& sample,
                                               std::int64_t stamp_ns) {
  CoactivationResult r;
  r.stamp_ns = stamp_ns;
  r.p = r.coc = r.envelope_biceps = r.envelope_triceps = kNaN;
  auto finish = [&r](CoactivationStatus status) {
    r.status = status;
    r.reason = ToString(status);
    r.valid = status == CoactivationStatus::kOk;
    if (!r.valid) {
      r.p = r.coc = kNaN;
      r.level = ActivationLevel::kUnknown;
    }
    return r;
  };

  if (have_stamp_ && stamp_ns <= last_stamp_ns_)
    return finish(CoactivationStatus::kStampNotIncreasing);
  const bool gap = have_stamp_ && stamp_ns - last_stamp_ns_ > max_gap_ns_;
  have_stamp_ = true;
  last_stamp_ns_ = stamp_ns;

  for (double v : sample) {
    if (!std::isfinite(v)) {
      Restart();
      return finish(CoactivationStatus::kNonFiniteInput);
    }
  }
  if (gap) Restart();

  const double eb = NormaliseEnvelope(biceps_filter_.Step(sample[config_.biceps_channel]),
                                      config_.rest_biceps, config_.mvc_biceps);
  const double et = NormaliseEnvelope(triceps_filter_.Step(sample[config_.triceps_channel]),
                                      config_.rest_triceps, config_.mvc_triceps);
  r.envelope_biceps = eb;
  r.envelope_triceps = et;
  window_.Push(eb, et);
  ++samples_since_start_;
  if (samples_since_start_ > settle_samples_) coc_window_.Push(eb, et);  // settled samples only
  // The window holds only settled samples once samples_since_start_ >= settle + W.
  if (gap) return finish(CoactivationStatus::kGap);
  if (samples_since_start_ < settle_samples_ + window_.size()) {
    return finish(samples_since_start_ <= settle_samples_ ? CoactivationStatus::kSettling
                                                          : CoactivationStatus::kWindowNotFull);
  }
  const double mean_b = window_.MeanBiceps();
  const double mean_t = window_.MeanTriceps();
  r.p = mean_b + mean_t;
  // Noise of the difference of the two window means: the per-sample variance of E_B - E_T over
  // the window divided by the independent samples in it, 2 x ENBW x duration (ENBW of the
  // 2nd-order Butterworth low-pass = pi fc / (2 sqrt 2) = 1.11 fc: 6.7 per second at 3 Hz).
  const double cb = coc_window_.MeanBiceps(), ct = coc_window_.MeanTriceps();
  const double spread = std::max(0.0, coc_window_.MeanSquaredDifference() - (cb - ct) * (cb - ct));
  const double independent =
      std::max(1.0, 2.0 * 1.1107 * config_.envelope.lowpass_hz * coc_window_.count() /
                        config_.envelope.sample_rate_hz);
  r.coc = CocIndexNoiseCorrected(cb, ct, spread / independent);
  r.level = classifier_.Update(r.p);
  return finish(CoactivationStatus::kOk);
}

}  // namespace tonus::emg
