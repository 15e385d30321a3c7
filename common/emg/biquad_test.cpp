#include "emg/biquad.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace tonus::emg {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Independent oracle: analog Butterworth |H| = 1 / sqrt(1 + (W/Wc)^(2n)), n = 2, with both the
// signal frequency and the cut-off mapped through the bilinear pre-warp W = tan(pi f / fs).
double AnalyticButterworth(FilterType type, double f, double fc, double fs) {
  const double w = std::tan(kPi * f / fs);
  const double wc = std::tan(kPi * fc / fs);
  const double ratio = type == FilterType::kLowPass ? w / wc : wc / w;
  return 1.0 / std::sqrt(1.0 + std::pow(ratio, 4));
}

// Feeds A sin(2 pi f n / fs) through the filter, drops `settle` samples, then fits
// y = a sin + b cos + c by least squares over the next `measure` samples: returns sqrt(a^2+b^2)/A.
double MeasuredGain(const BiquadCoefficients& coefficients, double f, double fs, int settle,
                    int measure) {
  Biquad filter(coefficients);
  const double amplitude = 3.0;
  // Normal equations of the 3-parameter fit, accumulated.
  double m[3][3] = {}, v[3] = {};
  for (int n = 0; n < settle + measure; ++n) {
    const double phase = 2.0 * kPi * f * n / fs;
    const double y = filter.Step(amplitude * std::sin(phase));
    if (n < settle) continue;
    const double basis[3] = {std::sin(phase), std::cos(phase), 1.0};
    for (int i = 0; i < 3; ++i) {
      v[i] += basis[i] * y;
      for (int j = 0; j < 3; ++j) m[i][j] += basis[i] * basis[j];
    }
  }
  // Gaussian elimination on the 3x3 system (well conditioned for f not near 0 or Nyquist).
  for (int k = 0; k < 3; ++k)
    for (int i = k + 1; i < 3; ++i) {
      const double factor = m[i][k] / m[k][k];
      for (int j = k; j < 3; ++j) m[i][j] -= factor * m[k][j];
      v[i] -= factor * v[k];
    }
  double x[3];
  for (int i = 2; i >= 0; --i) {
    double s = v[i];
    for (int j = i + 1; j < 3; ++j) s -= m[i][j] * x[j];
    x[i] = s / m[i][i];
  }
  return std::hypot(x[0], x[1]) / amplitude;
}

struct Case {
  FilterType type;
  double fc;
};

// Tolerance 1e-6 (absolute, on a gain <= 1): after `settle` samples the transient of the
// slowest pole (|z| ~ 0.935 for 3 Hz at 200 Hz) is below 1e-30; what remains is the fit's
// round-off.
constexpr double kGainTolerance = 1e-6;

TEST(EmgBiquad, SinusoidGainMatchesPrewarpedButterworth) {
  const double fs = 200.0;
  for (const Case& c : {Case{FilterType::kLowPass, 3.0}, Case{FilterType::kLowPass, 20.0},
                        Case{FilterType::kHighPass, 20.0}, Case{FilterType::kHighPass, 3.0}}) {
    const BiquadCoefficients coeff = DesignButterworth(c.type, c.fc, fs);
    for (double ratio : {0.25, 0.5, 1.0, 2.0, 4.0}) {
      const double f = ratio * c.fc;
      if (f >= 0.95 * fs / 2) continue;
      const double measured = MeasuredGain(coeff, f, fs, 4000, 4000);
      const double expected = AnalyticButterworth(c.type, f, c.fc, fs);
      SCOPED_TRACE(testing::Message() << (c.type == FilterType::kLowPass ? "LP" : "HP")
                                      << " fc=" << c.fc << " f=" << f);
      EXPECT_NEAR(measured, expected, kGainTolerance);
      EXPECT_NEAR(MagnitudeResponse(coeff, f, fs), expected, 1e-12);
    }
    // At the cut-off: -3.0103 dB (1/sqrt(2)) by construction of the pre-warp.
    const double at_fc_db = 20.0 * std::log10(MeasuredGain(coeff, c.fc, fs, 4000, 4000));
    EXPECT_NEAR(at_fc_db, -3.0103, 1e-4);
  }
}

TEST(EmgBiquad, DcGainAndNyquist) {
  const double fs = 200.0;
  const auto lp = DesignButterworth(FilterType::kLowPass, 3.0, fs);
  const auto hp = DesignButterworth(FilterType::kHighPass, 20.0, fs);
  EXPECT_NEAR(Biquad(lp).DcGain(), 1.0, 1e-12);
  EXPECT_NEAR(Biquad(hp).DcGain(), 0.0, 1e-12);
  // The bilinear transform puts the analog zeros at infinity onto z = -1: exact zero at Nyquist.
  EXPECT_NEAR(MagnitudeResponse(lp, fs / 2, fs), 0.0, 1e-12);
  EXPECT_NEAR(MagnitudeResponse(hp, fs / 2, fs), 1.0, 1e-12);
}

TEST(EmgBiquad, LowPassStepSettlesWithButterworthOvershoot) {
  Biquad filter(DesignButterworth(FilterType::kLowPass, 3.0, 200.0));
  double peak = 0.0, y = 0.0;
  for (int n = 0; n < 400; ++n) {  // 2 s
    y = filter.Step(1.0);
    peak = std::max(peak, y);
  }
  EXPECT_NEAR(y, 1.0, 1e-6);
  // Analog 2nd-order Butterworth (zeta = 1/sqrt 2) overshoots by exp(-pi) = 4.3 %.
  EXPECT_NEAR(peak, 1.0 + std::exp(-kPi), 0.005);
}

TEST(EmgBiquad, HighPassRemovesDcOffset) {
  const double fs = 200.0;
  Biquad filter(DesignButterworth(FilterType::kHighPass, 20.0, fs));
  double sum = 0.0, sum_sq = 0.0;
  const int settle = 200, measure = 2000;
  for (int n = 0; n < settle + measure; ++n) {
    const double x = 50.0 + 10.0 * std::sin(2.0 * kPi * 60.0 * n / fs);  // offset + 60 Hz
    const double y = filter.Step(x);
    if (n < settle) continue;
    sum += y;
    sum_sq += y * y;
  }
  EXPECT_NEAR(sum / measure, 0.0, 0.01);  // offset of 50 gone
  const double expected_rms =
      10.0 / std::sqrt(2.0) * AnalyticButterworth(FilterType::kHighPass, 60.0, 20.0, fs);
  EXPECT_NEAR(std::sqrt(sum_sq / measure), expected_rms, 0.01);
}

TEST(EmgBiquad, SteadyStateResetHasNoTransient) {
  Biquad hp(DesignButterworth(FilterType::kHighPass, 20.0, 200.0));
  hp.ResetToSteadyState(-7.0);
  Biquad lp(DesignButterworth(FilterType::kLowPass, 3.0, 200.0));
  lp.ResetToSteadyState(-7.0);
  for (int n = 0; n < 50; ++n) {
    EXPECT_NEAR(hp.Step(-7.0), 0.0, 1e-12);
    EXPECT_NEAR(lp.Step(-7.0), -7.0, 1e-12);
  }
}

TEST(EmgBiquad, DesignRejectsInvalidCutoffs) {
  const struct {
    double fc, fs;
  } bad[] = {{0.0, 200.0}, {-2.0, 200.0}, {100.0, 200.0}, {150.0, 200.0},
             {NAN, 200.0}, {3.0, 0.0},    {3.0, NAN},     {3.0, -200.0}};
  for (const auto& b : bad) {
    EXPECT_THROW(DesignButterworth(FilterType::kLowPass, b.fc, b.fs), std::invalid_argument)
        << b.fc << " " << b.fs;
  }
  try {
    DesignButterworth(FilterType::kHighPass, 120.0, 200.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("120"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Nyquist 100"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(DesignButterworth(FilterType::kLowPass, 99.9, 200.0));
}

}  // namespace
}  // namespace tonus::emg
