// Tests of the perturbation I/O, the Welch FRF, the impedance fit and the synthetic generator.
// Tolerances on recovered parameters are the measured errors with about 2-3x margin; the
// measured values are listed in docs/identification.md.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "core/csv.hpp"
#include "identification/frf.hpp"
#include "identification/identify.hpp"
#include "identification/imp_yaml.hpp"
#include "identification/perturbation.hpp"
#include "identification/synthetic.hpp"

namespace tonus::identification {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "ident_" + std::to_string(::getpid()) + "_" + name;
}

// A literature-typical arm endpoint impedance with cross-coupling (all symmetric positive
// definite): mass 0.8-1.6 kg, damping 8-20 N s/m, stiffness 250-700 N/m.
struct Arm {
  Eigen::Matrix3d m, d, k;
};
Arm CoupledArm() {
  Arm a;
  a.m << 1.2, 0.25, 0.05, 0.25, 0.9, -0.1, 0.05, -0.1, 1.6;
  a.d << 15.0, 4.0, -1.0, 4.0, 9.0, 2.0, -1.0, 2.0, 20.0;
  a.k << 650.0, 180.0, 20.0, 180.0, 300.0, -60.0, 20.0, -60.0, 450.0;
  return a;
}

Matrix3cd AnalyticG(const Arm& a, double f_hz) {
  const std::complex<double> s(0.0, 2.0 * kPi * f_hz);
  return a.m.cast<std::complex<double>>() * (s * s) + a.d.cast<std::complex<double>>() * s +
         a.k.cast<std::complex<double>>();
}

// Largest |estimate - truth| over the 3x3 entries, relative to the largest |truth| entry.
double RelativeMatrixError(const Eigen::Matrix3d& est, const Eigen::Matrix3d& truth) {
  return (est - truth).cwiseAbs().maxCoeff() / truth.cwiseAbs().maxCoeff();
}

// --- Welch FRF -----------------------------------------------------------------------------

// Independent construction: non-overlapping blocks, each one period of a multisine on every
// second bin of the segment grid with fresh random phases per block and axis, F computed from
// the analytic derivatives of each block. With a periodic Hann window a bin-periodic line only
// reaches the bins +-1 beside it, so at the excited bins X and F are exact multiples and the
// H1 estimate must equal the analytic G to rounding.
TEST(Welch, NoiseFreeBlockMultisineGivesAnalyticFrfAtExcitedBins) {
  const Arm arm = CoupledArm();
  const int fs = 200, seg = 200, n_blocks = 6;
  const std::vector<int> lines = {2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 24, 30};
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  PerturbationRecording r;
  const int n = seg * n_blocks;
  r.t_s.resize(n);
  r.x_m = SampleMatrix::Zero(n, 3);
  SampleMatrix v = SampleMatrix::Zero(n, 3), acc = SampleMatrix::Zero(n, 3);
  for (int s = 0; s < n; ++s) r.t_s[s] = static_cast<double>(s) / fs;
  for (int b = 0; b < n_blocks; ++b)
    for (int axis = 0; axis < 3; ++axis)
      for (int line : lines) {
        const double phi = phase(rng), w = 2.0 * kPi * line, amp = 1e-3 / line;
        for (int s = 0; s < seg; ++s) {
          const double t = static_cast<double>(s) / fs, arg = w * t + phi;
          r.x_m(b * seg + s, axis) += amp * std::cos(arg);
          v(b * seg + s, axis) -= amp * w * std::sin(arg);
          acc(b * seg + s, axis) -= amp * w * w * std::cos(arg);
        }
      }
  r.f_n = acc * arm.m.transpose() + v * arm.d.transpose() + r.x_m * arm.k.transpose();
  WelchOptions o;
  o.segment_length_s = 1.0;
  o.overlap = 0.0;
  o.detrend = Detrend::kNone;
  const FrequencyResponse frf = EstimateFrequencyResponse(r, o);
  EXPECT_EQ(frf.n_segments, n_blocks);
  ASSERT_EQ(frf.f_hz.size(), 100u);
  for (int line : lines) {
    const std::size_t b = static_cast<std::size_t>(line - 1);
    ASSERT_DOUBLE_EQ(frf.f_hz[b], line);
    const Matrix3cd truth = AnalyticG(arm, line);
    const double err = (frf.g[b] - truth).cwiseAbs().maxCoeff() / truth.cwiseAbs().maxCoeff();
    EXPECT_LT(err, 1e-9) << "bin " << line << " Hz";
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(frf.coherence[b][i], 1.0, 1e-9);
  }
  // Between excited bins the Hann leakage mixes neighbours: the estimate must NOT match there
  // (proves the check above is not trivially satisfied).
  const double err_odd = (frf.g[2] - AnalyticG(arm, 3.0)).cwiseAbs().maxCoeff() /
                         AnalyticG(arm, 3.0).cwiseAbs().maxCoeff();
  EXPECT_GT(err_odd, 1e-3);
}

// The generator's broadband record with default Welch settings (50 % overlap, linear detrend):
// noise-free, the estimate follows the analytic G to within the leakage variance of a finite
// number of segments (a windowed derivative is not the derivative of the windowed signal).
// Measured over 0.5-10 Hz: median 1.2 %, max 5.2 % (near the natural frequency, where |G| is
// smallest), coherence >= 0.973.
TEST(Welch, NoiseFreeBroadbandFrfIsCloseToAnalytic) {
  const Arm arm = CoupledArm();
  SyntheticOptions so;
  so.force_noise_rel = 0.0;
  const SyntheticRecording syn = GeneratePerturbation(arm.m, arm.d, arm.k, so);
  const FrequencyResponse frf = EstimateFrequencyResponse(syn.recording, WelchOptions{});
  EXPECT_EQ(frf.n_segments, 29);
  std::vector<double> errors;
  double worst_coh = 1.0;
  for (std::size_t b = 0; b < frf.f_hz.size(); ++b) {
    if (frf.f_hz[b] < 0.5 || frf.f_hz[b] > 10.0) continue;
    const Matrix3cd truth = AnalyticG(arm, frf.f_hz[b]);
    errors.push_back((frf.g[b] - truth).cwiseAbs().maxCoeff() / truth.cwiseAbs().maxCoeff());
    worst_coh = std::min(worst_coh, frf.coherence[b].minCoeff());
  }
  ASSERT_EQ(errors.size(), 39u);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.025);
  EXPECT_LT(errors.back(), 0.10);
  EXPECT_GT(worst_coh, 0.95);
}

// --- Fit ---------------------------------------------------------------------------------

TEST(Fit, ExactFrfGivesExactParameters) {
  const Arm arm = CoupledArm();
  FrequencyResponse frf;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coh(0.3, 1.0);  // arbitrary weights: exact data
  for (int b = 1; b <= 80; ++b) {
    frf.f_hz.push_back(0.25 * b);
    frf.g.push_back(AnalyticG(arm, 0.25 * b));
    frf.coherence.emplace_back(coh(rng), coh(rng), coh(rng));
    frf.input_condition.push_back(1.0);
  }
  frf.n_segments = 10;
  frf.segment_samples = 4000;
  frf.sample_rate_hz = 1000.0;
  const IdentifyResult r = FitImpedance(frf, IdentifyOptions{});
  EXPECT_LT(RelativeMatrixError(r.stiffness, arm.k), 1e-10);
  EXPECT_LT(RelativeMatrixError(r.damping, arm.d), 1e-10);
  EXPECT_LT(RelativeMatrixError(r.inertia, arm.m), 1e-10);
  EXPECT_EQ(r.summary.n_frequency_points, 39);  // 0.5..10 Hz (min_bin = 2)
  EXPECT_DOUBLE_EQ(r.summary.band_low_hz, 0.5);
  EXPECT_DOUBLE_EQ(r.summary.band_high_hz, 10.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(r.quality[i][j].vaf, 1.0, 1e-12);
  // Fitting a band that excludes the inertia-dominated part changes nothing for exact data,
  // but a too narrow band is refused.
  IdentifyOptions narrow;
  narrow.band_low_hz = 1.0;
  narrow.band_high_hz = 2.0;
  EXPECT_THROW(FitImpedance(frf, narrow), std::invalid_argument);
}

// --- Identify end to end -------------------------------------------------------------------

// 1 % force noise (std / RMS force), no position noise, 60 s at 1 kHz, default options.
// Errors are max |entry error| / max |true entry| (off-diagonal coupling included). Measured
// over seeds 1000-1019: worst K 0.86 %, D 0.79 %, M 0.33 %; diagonal entries relative to
// themselves: K 0.69 %, D 1.14 %, M 0.10 %. Tolerances: about 2x those.
TEST(Identify, RecoversCoupledImpedanceAtOnePercentForceNoise) {
  const Arm arm = CoupledArm();
  const SyntheticRecording syn = GeneratePerturbation(arm.m, arm.d, arm.k, SyntheticOptions{});
  const IdentifyResult r = Identify(syn.recording, IdentifyOptions{});
  const double ek = RelativeMatrixError(r.stiffness, arm.k);
  const double ed = RelativeMatrixError(r.damping, arm.d);
  const double em = RelativeMatrixError(r.inertia, arm.m);
  RecordProperty("err_K", std::to_string(ek));
  RecordProperty("err_D", std::to_string(ed));
  RecordProperty("err_M", std::to_string(em));
  std::printf("1%% force noise: max rel err K %.4f %%, D %.4f %%, M %.4f %%\n", 100 * ek, 100 * ed,
              100 * em);
  EXPECT_LT(ek, 0.02);
  EXPECT_LT(ed, 0.02);
  EXPECT_LT(em, 0.01);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.stiffness(i, i) / arm.k(i, i), 1.0, 0.015);
    EXPECT_NEAR(r.damping(i, i) / arm.d(i, i), 1.0, 0.025);
    EXPECT_NEAR(r.inertia(i, i) / arm.m(i, i), 1.0, 0.005);
  }
  EXPECT_EQ(r.summary.n_segments, 29);
  EXPECT_EQ(r.summary.n_frequency_points, 39);
  EXPECT_TRUE(r.summary.warnings.empty()) << r.summary.warnings.front();
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(r.quality[i][i].vaf, 0.99);
    EXPECT_GT(r.quality[i][i].mean_coherence, 0.95);
  }
}

// Harder: 10 % force noise and 2 % position noise (input noise biases H1 low by
// S_nn/S_xx, tiny here because the noise is white over 0-500 Hz and the signal is in 0-15 Hz).
// Measured over seeds 1000-1019: worst K 3.2 %, D 1.5 %, M 0.8 % (matrix-relative).
TEST(Identify, RecoversImpedanceAtTenPercentForceAndPositionNoise) {
  const Arm arm = CoupledArm();
  SyntheticOptions so;
  so.force_noise_rel = 0.10;
  so.position_noise_rel = 0.02;
  so.seed = 777;
  so.offset_m = Eigen::Vector3d(0.1, 0.3, 0.0);
  const SyntheticRecording syn = GeneratePerturbation(arm.m, arm.d, arm.k, so);
  const IdentifyResult r = Identify(syn.recording, IdentifyOptions{});
  const double ek = RelativeMatrixError(r.stiffness, arm.k);
  const double ed = RelativeMatrixError(r.damping, arm.d);
  const double em = RelativeMatrixError(r.inertia, arm.m);
  std::printf("10%% force + 2%% position noise: max rel err K %.4f %%, D %.4f %%, M %.4f %%\n",
              100 * ek, 100 * ed, 100 * em);
  EXPECT_LT(ek, 0.05);
  EXPECT_LT(ed, 0.03);
  EXPECT_LT(em, 0.015);
}

// The estimate must respond to the truth: a different damping gives a different answer.
TEST(Identify, DistinguishesDampingLevels) {
  Arm arm = CoupledArm();
  const IdentifyResult low = Identify(
      GeneratePerturbation(arm.m, arm.d, arm.k, SyntheticOptions{}).recording, IdentifyOptions{});
  arm.d *= 2.5;
  const IdentifyResult high = Identify(
      GeneratePerturbation(arm.m, arm.d, arm.k, SyntheticOptions{}).recording, IdentifyOptions{});
  EXPECT_NEAR(high.damping(0, 0) / low.damping(0, 0), 2.5, 0.05);
}

TEST(Identify, TooShortForWelchSegmentsNamesTheRequirement) {
  const Arm arm = CoupledArm();
  SyntheticOptions so;
  so.duration_s = 10.0;  // 4 Welch segments of 4 s, 8 required (18 s)
  const SyntheticRecording syn = GeneratePerturbation(arm.m, arm.d, arm.k, so);
  try {
    Identify(syn.recording, IdentifyOptions{});
    FAIL() << "expected InputError";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.field(), "t");
    EXPECT_NE(std::string(e.what()).find("at least 8 required"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(">= 18 s"), std::string::npos) << e.what();
  }
}

TEST(Identify, OptionsValidationNamesField) {
  IdentifyOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.band_high_hz = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("band_high_hz = -1"), std::string::npos) << why;
  o = IdentifyOptions{};
  o.welch.overlap = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("overlap = 1"), std::string::npos) << why;
  EXPECT_THROW(Identify(PerturbationRecording{}, o), std::invalid_argument);
}

// --- PERT CSV ------------------------------------------------------------------------------

std::string Pert(int n, double dt, int bad_line = -1, const std::string& bad_field = "",
                 const std::string& bad_value = "") {
  std::ostringstream s;
  s << "# test\nt,x,y,z,fx,fy,fz\n";
  const char* names[7] = {"t", "x", "y", "z", "fx", "fy", "fz"};
  for (int k = 0; k < n; ++k) {
    const int line = k + 3;
    const double t = k * dt;
    const double v[7] = {t, 1e-3 * std::sin(t), 0.0, 0.0, std::cos(t), 0.0, 0.0};
    for (int c = 0; c < 7; ++c) {
      if (c) s << ",";
      if (line == bad_line && bad_field == names[c])
        s << bad_value;
      else
        s << core::FormatDouble(v[c]);
    }
    s << "\n";
  }
  return s.str();
}

std::string WriteText(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path) << text;
  return path;
}

TEST(PertCsv, RoundTripIsExactAndIdentifyMatchesInMemory) {
  const Arm arm = CoupledArm();
  SyntheticOptions so;
  so.duration_s = 20.0;
  const std::string path = TempPath("round.csv");
  WriteSyntheticPerturbationCsv(path, arm.m, arm.d, arm.k, so);
  const PerturbationRecording read = ReadPerturbationCsv(path);
  const SyntheticRecording syn = GeneratePerturbation(arm.m, arm.d, arm.k, so);
  ASSERT_EQ(read.size(), syn.recording.size());
  EXPECT_EQ(read.line_numbers.front(), 7u);  // 5 comment lines + header
  EXPECT_EQ((read.x_m - syn.recording.x_m).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((read.f_n - syn.recording.f_n).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(read.SampleRate(), 1000.0);
  const IdentifyResult a = Identify(read, IdentifyOptions{});
  const IdentifyResult b = Identify(syn.recording, IdentifyOptions{});
  EXPECT_EQ((a.damping - b.damping).cwiseAbs().maxCoeff(), 0.0);
}

TEST(PertCsv, RefusesTooShort) {
  const std::string path = WriteText("short.csv", Pert(100, 0.001));
  try {
    ReadPerturbationCsv(path);
    FAIL() << "expected InputError";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.field(), "t");
    EXPECT_EQ(e.line(), 102u);  // last data line
    EXPECT_NE(std::string(e.what()).find("at least 256"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

TEST(PertCsv, RefusesUnevenSampling) {
  std::string text = Pert(400, 0.001);
  // Drop the data line of sample 200 (file line 203): the step to the sample that now sits on
  // line 203 is two periods.
  std::istringstream in(text);
  std::string line, out;
  for (int number = 1; std::getline(in, line); ++number)
    if (number != 203) out += line + "\n";
  const std::string path = WriteText("gap.csv", out);
  try {
    ReadPerturbationCsv(path);
    FAIL() << "expected InputError";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.field(), "t");
    EXPECT_EQ(e.line(), 203u);  // the first line after the gap
    EXPECT_NE(std::string(e.what()).find("uneven sampling"), std::string::npos) << e.what();
  }
  // A 0.5 % jitter is accepted, 2 % is not (tolerance 1 %).
  const std::string jitter_ok = WriteText("jok.csv", Pert(400, 0.001, 100, "t", "0.097005"));
  EXPECT_NO_THROW(ReadPerturbationCsv(jitter_ok));
  const std::string jitter_bad = WriteText("jbad.csv", Pert(400, 0.001, 100, "t", "0.09702"));
  EXPECT_THROW(ReadPerturbationCsv(jitter_bad), core::InputError);
}

TEST(PertCsv, RefusesNonFiniteNamingLineAndField) {
  const std::string path = WriteText("nan.csv", Pert(400, 0.001, 57, "fy", "nan"));
  try {
    ReadPerturbationCsv(path);
    FAIL() << "expected InputError";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.field(), "fy");
    EXPECT_EQ(e.line(), 57u);
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
  const std::string inf_path = WriteText("inf.csv", Pert(400, 0.001, 300, "z", "inf"));
  try {
    ReadPerturbationCsv(inf_path);
    FAIL() << "expected InputError";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.field(), "z");
    EXPECT_EQ(e.line(), 300u);
  }
  // A missing column is named too (core::ReadCsv).
  EXPECT_THROW(ReadPerturbationCsv(WriteText("nocol.csv", "t,x,y,z,fx,fy\n0,0,0,0,0,0\n")),
               core::InputError);
}

// --- IMP YAML ------------------------------------------------------------------------------

TEST(ImpYaml, RoundTripIsExact) {
  const Arm arm = CoupledArm();
  SyntheticOptions so;
  so.duration_s = 20.0;
  const IdentifyOptions io;
  const IdentifyResult r = Identify(GeneratePerturbation(arm.m, arm.d, arm.k, so).recording, io);
  const std::string path = TempPath("imp.yaml");
  WriteImpedanceYaml(path, r, io, "synthetic.csv");
  const IdentifyResult back = ReadImpedanceYaml(path);
  EXPECT_EQ((back.inertia - r.inertia).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((back.damping - r.damping).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((back.stiffness - r.stiffness).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(back.summary.n_frequency_points, r.summary.n_frequency_points);
  EXPECT_DOUBLE_EQ(back.summary.band_high_hz, 10.0);
  EXPECT_DOUBLE_EQ(back.quality[1][2].vaf, r.quality[1][2].vaf);
  EXPECT_THROW(ReadImpedanceYaml(WriteText("bad.yaml", "format: tonus-impedance\nI_H: [1, 2]\n")),
               std::runtime_error);
}

TEST(Synthetic, ForceIsExactlyTheModelAndNoiseHasTheRequestedLevel) {
  const Arm arm = CoupledArm();
  SyntheticOptions so;
  so.duration_s = 10.0;
  so.force_noise_rel = 0.05;
  const SyntheticRecording syn = GeneratePerturbation(arm.m, arm.d, arm.k, so);
  // Velocity against a central difference of the position (independent of the FFT path).
  const double dt = 1.0 / so.sample_rate_hz;
  double worst = 0.0;
  for (int s = 1; s + 1 < static_cast<int>(syn.recording.size()); s += 97) {
    const Eigen::RowVector3d fd = (syn.x_true_m.row(s + 1) - syn.x_true_m.row(s - 1)) / (2 * dt);
    worst = std::max(worst, (fd - syn.v_true_mps.row(s)).cwiseAbs().maxCoeff());
  }
  const double v_rms =
      std::sqrt(syn.v_true_mps.squaredNorm() / static_cast<double>(syn.v_true_mps.size()));
  EXPECT_LT(worst / v_rms, 5e-3);  // central difference error ~ (w dt)^2 / 6 at 15 Hz
  const double x_rms =
      std::sqrt((syn.x_true_m.rowwise() - syn.x_true_m.colwise().mean()).squaredNorm() /
                static_cast<double>(syn.x_true_m.size()));
  EXPECT_NEAR(x_rms, so.rms_displacement_m, 1e-9);
  const SampleMatrix noise = syn.recording.f_n - syn.f_true_n;
  for (int a = 0; a < 3; ++a) {
    const double measured =
        std::sqrt(noise.col(a).squaredNorm() / static_cast<double>(noise.rows()));
    EXPECT_NEAR(measured / syn.force_noise_std_n[a], 1.0, 0.03);
    const double f_rms =
        std::sqrt(syn.f_true_n.col(a).squaredNorm() / static_cast<double>(noise.rows()));
    EXPECT_NEAR(syn.force_noise_std_n[a] / f_rms, 0.05, 1e-12);
  }
}

}  // namespace
}  // namespace tonus::identification
