#include "emg/coactivation.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <stdexcept>

#include "emg/calibration.hpp"

// Counts heap allocations of this test binary, to check that Step() allocates nothing.
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace tonus::emg {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kPeriodNs = 5'000'000;  // 200 Hz

TEST(EmgCoc, ClosedFormAndZeroCase) {
  // min/max * (min+max)/2 * 100 by hand: 0.2/0.6 * 0.4 * 100 = 13.333...
  EXPECT_NEAR(CocIndex(0.2, 0.6), 40.0 / 3.0, 1e-12);
  EXPECT_NEAR(CocIndex(0.6, 0.2), 40.0 / 3.0, 1e-12);
  EXPECT_NEAR(CocIndex(0.25, 0.25), 25.0, 1e-12);  // both at m -> 100 m
  EXPECT_NEAR(CocIndex(1.0, 1.0), 100.0, 1e-12);
  EXPECT_EQ(CocIndex(0.0, 0.0), 0.0);  // 0/0 defined as 0
  EXPECT_EQ(CocIndex(0.0, 0.7), 0.0);
  EXPECT_EQ(CocIndex(-0.01, 0.5), 0.0);  // negative treated as 0
}

TEST(EmgCoactivationWindow, ConstantEnvelopesGiveTwiceTheFraction) {
  CoactivationWindow window(40);
  for (int i = 0; i < 39; ++i) {
    window.Push(0.3, 0.3);
    EXPECT_FALSE(window.full());
  }
  window.Push(0.3, 0.3);
  EXPECT_TRUE(window.full());
  EXPECT_NEAR(window.P(), 0.6, 1e-12);  // both at m = 0.3 -> p = 2m
}

TEST(EmgCoactivationWindow, SlidingSumMatchesHandComputation) {
  CoactivationWindow window(4);
  for (int i = 1; i <= 10; ++i) window.Push(0.1 * i, 0.01 * i);
  // Last four samples i = 7..10: (1/4) sum (0.1 i + 0.01 i) = 0.11 * 34 / 4 = 0.935
  EXPECT_NEAR(window.P(), 0.935, 1e-12);
  EXPECT_NEAR(window.MeanBiceps(), 0.85, 1e-12);
  EXPECT_NEAR(window.MeanTriceps(), 0.085, 1e-12);
  EXPECT_THROW(CoactivationWindow(0), std::invalid_argument);
}

TEST(EmgLevelClassifier, HysteresisBoundsAreExact) {
  LevelConfig config;  // band 0.1
  config.low_mid_p = 0.5;
  config.mid_high_p = 1.0;
  LevelClassifier c(config);
  EXPECT_EQ(c.Update(0.52), ActivationLevel::kMid);  // first call: no hysteresis
  c.Reset();
  EXPECT_EQ(c.Update(0.2), ActivationLevel::kLow);
  EXPECT_EQ(c.Update(0.549), ActivationLevel::kLow);
  EXPECT_EQ(c.Update(0.55), ActivationLevel::kMid);
  EXPECT_EQ(c.Update(0.451), ActivationLevel::kMid);
  EXPECT_EQ(c.Update(0.449), ActivationLevel::kLow);
  EXPECT_EQ(c.Update(1.2), ActivationLevel::kHigh);  // two levels in one step
  EXPECT_EQ(c.Update(0.96), ActivationLevel::kHigh);
  EXPECT_EQ(c.Update(0.3), ActivationLevel::kLow);
}

int CountTransitions(double hysteresis, double centre, double noise, std::uint64_t seed) {
  LevelConfig config;
  config.low_mid_p = 0.5;  // the boundaries the centres below are placed on
  config.mid_high_p = 1.0;
  config.hysteresis_p = hysteresis;
  LevelClassifier c(config);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-noise, noise);
  ActivationLevel last = c.Update(centre + u(rng));
  int transitions = 0;
  for (int i = 0; i < 4000; ++i) {
    const ActivationLevel now = c.Update(centre + u(rng));
    transitions += now != last;
    last = now;
  }
  return transitions;
}

TEST(EmgLevelClassifier, NoChatterOnNoisySignalNearThreshold) {
  // p = 0.5 + uniform noise of +-0.04 (within the +-0.05 dead band): the level never changes.
  EXPECT_EQ(CountTransitions(0.1, 0.5, 0.04, 12345), 0);
  EXPECT_EQ(CountTransitions(0.1, 1.0, 0.04, 54321), 0);
  // Control (shows the test can fail): without hysteresis the same signal chatters.
  EXPECT_GT(CountTransitions(0.0, 0.5, 0.04, 12345), 500);
}

TEST(EmgCoactivationConfig, IsValidNamesFieldAndValue) {
  std::string why;
  CoactivationConfig ok;
  EXPECT_TRUE(ok.IsValid(&why)) << why;
  auto expect_invalid = [](CoactivationConfig c, const std::string& text) {
    std::string message;
    EXPECT_FALSE(c.IsValid(&message)) << text;
    EXPECT_NE(message.find(text), std::string::npos) << message;
    EXPECT_THROW(CoactivationProcessor{c}, std::invalid_argument);
  };
  CoactivationConfig c;
  c.envelope.lowpass_hz = -2;
  expect_invalid(c, "emg.envelope.lowpass_hz = -2");
  c = {};
  c.envelope.highpass_hz = 100;
  expect_invalid(c, "emg.envelope.highpass_hz = 100");
  c = {};
  c.biceps_channel = 8;
  expect_invalid(c, "emg.biceps_channel = 8");
  c = {};
  c.triceps_channel = c.biceps_channel;  // the default biceps channel (7)
  expect_invalid(c, "emg.triceps_channel = 7 must differ");
  c = {};
  c.mvc_triceps = 0;
  expect_invalid(c, "emg.mvc_triceps = 0");
  c = {};
  c.mvc_biceps = NAN;
  expect_invalid(c, "emg.mvc_biceps = nan");
  c = {};
  c.window_samples = 0;
  expect_invalid(c, "emg.window_samples = 0");
  c = {};
  c.max_gap_s = 0.001;
  expect_invalid(c, "emg.max_gap_s = 0.001");
  c = {};
  c.level.hysteresis_p = 0.6;
  expect_invalid(c, "emg.level.hysteresis_p = 0.6");
  c = {};
  c.level.mid_high_p = 0.25;  // below low_mid_p = 0.3
  expect_invalid(c, "emg.level.mid_high_p = 0.25");
}

CoactivationConfig FastConfig(int window) {
  CoactivationConfig c;
  c.settle_s = 0.0;
  c.window_samples = window;
  return c;
}

TEST(EmgCoactivationProcessor, ReportsSettlingAndWindowNotFull) {
  CoactivationConfig config;  // settle 0.5 s = 100 samples, window 40
  CoactivationProcessor proc(config);
  RawEmgSample raw{};
  for (int i = 1; i <= 140; ++i) {
    raw[3] = static_cast<std::int8_t>((i * 37) % 21 - 10);
    const CoactivationResult r = proc.Step(raw, i * kPeriodNs);
    const auto expected = i <= 100  ? CoactivationStatus::kSettling
                          : i < 140 ? CoactivationStatus::kWindowNotFull
                                    : CoactivationStatus::kOk;
    ASSERT_EQ(r.status, expected) << "sample " << i;
    EXPECT_EQ(r.valid, expected == CoactivationStatus::kOk);
    EXPECT_EQ(std::isnan(r.p), !r.valid);
    EXPECT_EQ(std::isnan(r.coc), !r.valid);
    EXPECT_TRUE(std::isfinite(r.envelope_biceps));
    EXPECT_EQ(r.level == ActivationLevel::kUnknown, !r.valid);
    EXPECT_EQ(r.stamp_ns, i * kPeriodNs);
  }
  CoactivationProcessor fast(FastConfig(5));
  for (int i = 1; i <= 5; ++i)
    EXPECT_EQ(fast.Step(raw, i * kPeriodNs).status,
              i < 5 ? CoactivationStatus::kWindowNotFull : CoactivationStatus::kOk);
}

// Sinusoidal "EMG" of amplitude a_b on the biceps channel and a_t on the triceps channel
// (37 Hz, with an offset that the high-pass must remove), as double counts.
std::array<double, kMyoChannels> Sine(int n, double a_b, double a_t, int ch_b, int ch_t) {
  std::array<double, kMyoChannels> s{};
  const double phase = 2.0 * kPi * 37.0 * n / 200.0;
  // Other pods: a weak 29 Hz signal, so that every channel has an MVC > 0.
  for (std::size_t c = 0; c < kMyoChannels; ++c)
    s[c] = 4.0 + 2.0 * std::sin(2.0 * kPi * 29.0 * n / 200.0);
  s[ch_b] = 4.0 + a_b * std::sin(phase);
  s[ch_t] = 4.0 + a_t * std::sin(phase + 1.0);
  return s;
}

TEST(EmgCoactivationProcessor, EndToEndPIsSumOfMvcFractions) {
  CoactivationConfig config;
  config.biceps_channel = 3;  // the signal's channels below (not the defaults 7 / 0)
  config.triceps_channel = 7;
  // MVC from a "calibration recording" of amplitude 80 on both channels.
  std::vector<std::array<double, kMyoChannels>> calibration;
  for (int n = 0; n < 2000; ++n) calibration.push_back(Sine(n, 80.0, 80.0, 3, 7));
  const ChannelValues mvc = ComputeMvc(calibration, config.envelope);
  config.mvc_biceps = mvc[3];
  config.mvc_triceps = mvc[7];
  // Independent estimate of the MVC envelope value: the high-pass passes the 37 Hz sine with
  // gain 1/sqrt(1 + (tan(pi 20/200) / tan(pi 37/200))^4) and a rectified sine averages 2A/pi
  // (the residual ripple and the 0.99 quantile put the value within 0.5 %).
  const double hp_gain =
      1.0 / std::sqrt(1.0 + std::pow(std::tan(kPi * 20 / 200) / std::tan(kPi * 37 / 200), 4));
  EXPECT_NEAR(mvc[3], 2.0 * 80.0 * hp_gain / kPi, 0.005 * mvc[3]);
  for (const auto& [m_b, m_t] : {std::pair{0.25, 0.25}, std::pair{0.5, 0.5}, std::pair{0.2, 0.6}}) {
    CoactivationProcessor proc(config);
    CoactivationResult r;
    for (int n = 0; n < 600; ++n)
      r = proc.Step(Sine(n, 80.0 * m_b, 80.0 * m_t, 3, 7), n * kPeriodNs);
    ASSERT_TRUE(r.valid) << r.reason;
    // Tolerance 1 %: the MVC's quantile sits on the envelope's residual ripple.
    EXPECT_NEAR(r.p, m_b + m_t, 0.01 * (m_b + m_t));
    EXPECT_NEAR(r.envelope_biceps, m_b, 0.01 * m_b);
    EXPECT_NEAR(r.envelope_triceps, m_t, 0.01 * m_t);
    const double lo = std::min(m_b, m_t), hi = std::max(m_b, m_t);
    EXPECT_NEAR(r.coc, lo / hi * (lo + hi) / 2 * 100, 0.02 * r.coc);
  }
}

TEST(EmgCoactivationProcessor, GapNonFiniteAndStampOrder) {
  CoactivationProcessor proc(FastConfig(10));
  std::int64_t t = 0;
  CoactivationResult r;
  for (int n = 0; n < 50; ++n) r = proc.Step(Sine(n, 50, 50, 3, 7), t += kPeriodNs);
  ASSERT_TRUE(r.valid);
  // Same stamp again: ignored, state untouched, next sample still valid.
  r = proc.Step(Sine(50, 50, 50, 3, 7), t);
  EXPECT_EQ(r.status, CoactivationStatus::kStampNotIncreasing);
  EXPECT_TRUE(std::isnan(r.p));
  EXPECT_TRUE(proc.Step(Sine(50, 50, 50, 3, 7), t += kPeriodNs).valid);
  // NaN on any channel, even one not used: restart, NaN outputs.
  auto bad = Sine(51, 50, 50, 3, 7);
  bad[0] = NAN;
  r = proc.Step(bad, t += kPeriodNs);
  EXPECT_EQ(r.status, CoactivationStatus::kNonFiniteInput);
  EXPECT_FALSE(r.valid);
  EXPECT_TRUE(std::isnan(r.p) && std::isnan(r.coc) && std::isnan(r.envelope_biceps));
  EXPECT_STREQ(r.reason, "non-finite input; filters restarted");
  for (int n = 0; n < 9; ++n)
    EXPECT_EQ(proc.Step(Sine(52 + n, 50, 50, 3, 7), t += kPeriodNs).status,
              CoactivationStatus::kWindowNotFull);
  EXPECT_TRUE(proc.Step(Sine(61, 50, 50, 3, 7), t += kPeriodNs).valid);
  // A 100 ms jump (> max_gap_s = 50 ms): kGap, then the window refills.
  t += 100'000'000;
  r = proc.Step(Sine(62, 50, 50, 3, 7), t);
  EXPECT_EQ(r.status, CoactivationStatus::kGap);
  EXPECT_FALSE(r.valid);
  for (int n = 0; n < 8; ++n)
    EXPECT_EQ(proc.Step(Sine(63 + n, 50, 50, 3, 7), t += kPeriodNs).status,
              CoactivationStatus::kWindowNotFull);
  EXPECT_TRUE(proc.Step(Sine(71, 50, 50, 3, 7), t += kPeriodNs).valid);
  // A 40 ms step is jitter, not a gap.
  EXPECT_TRUE(proc.Step(Sine(72, 50, 50, 3, 7), t += 40'000'000).valid);
}

TEST(EmgCoactivationProcessor, StepDoesNotAllocate) {
  CoactivationProcessor proc{CoactivationConfig{}};
  RawEmgSample raw{};
  const long before = g_allocations.load();
  for (int n = 0; n < 2000; ++n) {
    raw[3] = static_cast<std::int8_t>(n % 7 - 3);
    proc.Step(raw, (n + 1) * kPeriodNs);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace tonus::emg
