// Tests of the exact 1-DOF delay-margin analysis against independent computations: a hand-derived
// closed form, the undelayed quadratic's roots, a frequency sweep of the loop gain, and the roots
// of the characteristic polynomial with a Padé approximant of the delay.
#include "admittance/stability.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

namespace tonus::admittance {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Cx = std::complex<double>;

// Loop gain without delay L0(jw) = Z(jw) / P(jw).
Cx LoopGain(const AxisModel& a, double w) {
  const Cx s(0.0, w);
  const Cx z = a.m_h * s * s + a.d_h * s + a.k_h;
  const Cx p = a.m_d * s * s + a.d_d * s + a.k_d;
  return z / p;
}

// Oracle 1: delay margin by a log-spaced frequency sweep of |L0(jw)| - 1 with bisection refine.
double SweepDelayMargin(const AxisModel& a) {
  double best = std::numeric_limits<double>::infinity();
  const int n = 20000;
  double w_prev = 1e-3;
  double g_prev = std::abs(LoopGain(a, w_prev)) - 1.0;
  for (int i = 1; i <= n; ++i) {
    const double w = 1e-3 * std::pow(1e7, static_cast<double>(i) / n);  // 1e-3 .. 1e4 rad/s
    const double g = std::abs(LoopGain(a, w)) - 1.0;
    if ((g_prev > 0.0) != (g > 0.0)) {
      double lo = w_prev, hi = w;
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (((std::abs(LoopGain(a, mid)) - 1.0) > 0.0) == (g_prev > 0.0)) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      const double wc = 0.5 * (lo + hi);
      double pm = kPi + std::arg(LoopGain(a, wc));
      while (pm <= 0.0) pm += 2.0 * kPi;
      while (pm > 2.0 * kPi) pm -= 2.0 * kPi;
      best = std::min(best, pm / wc);
    }
    w_prev = w;
    g_prev = g;
  }
  return best;
}

// Polynomial helpers (coefficients in ascending powers).
std::vector<double> Mul(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r(a.size() + b.size() - 1, 0.0);
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}
std::vector<double> Add(std::vector<double> a, const std::vector<double>& b) {
  if (b.size() > a.size()) a.resize(b.size(), 0.0);
  for (size_t i = 0; i < b.size(); ++i) a[i] += b[i];
  return a;
}
double MaxRealRoot(const std::vector<double>& c) {
  const int n = static_cast<int>(c.size()) - 1;
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) comp(i, i - 1) = 1.0;
  for (int i = 0; i < n; ++i) comp(i, n - 1) = -c[i] / c[n];
  Eigen::EigenSolver<Eigen::MatrixXd> es(comp);
  return es.eigenvalues().real().maxCoeff();
}

// Oracle 2: largest real part of the roots of P(s) Den(s) + Z(s) Num(s), e^{-sT} ~ Num/Den the
// [n/n] Padé approximant. Assumes k_h + k_d > 0 (no rigid-body root at s = 0).
double PadeMaxRealRoot(const AxisModel& a, double t, int n) {
  std::vector<double> num(n + 1), den(n + 1);
  auto fact = [](int k) {
    double f = 1;
    for (int i = 2; i <= k; ++i) f *= i;
    return f;
  };
  for (int k = 0; k <= n; ++k) {
    const double ck = fact(2 * n - k) * fact(n) / (fact(2 * n) * fact(k) * fact(n - k));
    den[k] = ck * std::pow(t, k);
    num[k] = ck * std::pow(-t, k);
  }
  const std::vector<double> p = {a.k_d, a.d_d, a.m_d};
  const std::vector<double> z = {a.k_h, a.d_h, a.m_h};
  return MaxRealRoot(Add(Mul(p, den), Mul(z, num)));
}

TEST(StabilityTest, HandComputedDelayMarginMasslessSpringArm) {
  // M_H = D_H = 0, K_H = 100 N/m against M_d = 1 kg, D_d = 10 N s/m: |L| = 1 at
  // w^2 = (-D^2 + sqrt(D^4 + 4 M^2 K^2)) / (2 M^2) = 61.8034, w = 7.86151 rad/s;
  // PM = pi/2 - atan(M w / D) = 0.904557 rad; T* = PM / w = 0.115061 s.
  AxisModel a{1.0, 10.0, 0.0, 0.0, 0.0, 100.0};
  const AxisStability st = AnalyzeAxis(a);
  EXPECT_TRUE(st.undelayed_stable);
  EXPECT_EQ(st.crossovers, 1);
  EXPECT_NEAR(st.crossover_rad_s, 7.861513777574233, 1e-9);
  EXPECT_NEAR(st.phase_margin_rad, 0.9045568943023813, 1e-9);
  EXPECT_NEAR(st.delay_margin_s, 0.11506141436560498, 1e-9);
  // And the Padé roots agree: stable just below, unstable just above.
  EXPECT_LT(PadeMaxRealRoot(a, 0.98 * st.delay_margin_s, 6), 0.0);
  EXPECT_GT(PadeMaxRealRoot(a, 1.02 * st.delay_margin_s, 6), 0.0);
}

TEST(StabilityTest, UndelayedAlwaysStableForPositiveParameters) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.01, 1.0);
  StabilityConfig cfg;
  cfg.loop_delay_s = 0.0;
  for (int i = 0; i < 2000; ++i) {
    AxisModel a{20 * u(rng), 300 * u(rng), 100 * u(rng), 2 * u(rng), 50 * u(rng), 5000 * u(rng)};
    const AxisStability st = AnalyzeAxis(a);
    ASSERT_TRUE(st.undelayed_stable);
    // Independent: roots of the undelayed quadratic (M_d+M_H) s^2 + (D_d+D_H) s + (K_d+K_H).
    const double A = a.m_d + a.m_h, B = a.d_d + a.d_h, C = a.k_d + a.k_h;
    const Cx disc = std::sqrt(Cx(B * B - 4 * A * C, 0.0));
    EXPECT_LT(((-B + disc) / (2 * A)).real(), 0.0);
    EXPECT_LT(((-B - disc) / (2 * A)).real(), 0.0);
    if (a.m_h < cfg.max_hf_gain * a.m_d) {
      Eigen::Matrix3d m = a.m_d * Eigen::Matrix3d::Identity();
      Eigen::Matrix3d d = a.d_d * Eigen::Matrix3d::Identity();
      Eigen::Matrix3d k = a.k_d * Eigen::Matrix3d::Identity();
      ArmImpedance arm;
      arm.k = a.k_h * Eigen::Matrix3d::Identity();
      arm.d = a.d_h * Eigen::Matrix3d::Identity();
      arm.m = a.m_h * Eigen::Matrix3d::Identity();
      EXPECT_TRUE(CheckStability(m, d, k, arm, cfg).ok);
    }
  }
}

TEST(StabilityTest, DelayMarginMatchesSweepAndPadeOverRandomSets) {
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked_pade = 0;
  for (int i = 0; i < 300; ++i) {
    AxisModel a{1.0 + 19 * u(rng), 5 + 200 * u(rng),  (i % 3 == 0) ? 300 * u(rng) : 0.0, 0.0,
                50 * u(rng),       50 + 5000 * u(rng)};
    a.m_h = 0.9 * a.m_d * u(rng);
    const AxisStability st = AnalyzeAxis(a);
    const double sweep = SweepDelayMargin(a);
    if (std::isinf(sweep)) {
      EXPECT_TRUE(std::isinf(st.delay_margin_s)) << i;
      continue;
    }
    ASSERT_NEAR(st.delay_margin_s, sweep, 1e-6 * sweep + 1e-9) << "case " << i;
    // Padé order 8 is accurate for w T up to a few rad; check where the crossover phase is modest.
    if (st.phase_margin_rad < 2.0 && a.m_h < 0.5 * a.m_d) {
      EXPECT_LT(PadeMaxRealRoot(a, 0.95 * st.delay_margin_s, 8), 0.0) << "case " << i;
      EXPECT_GT(PadeMaxRealRoot(a, 1.05 * st.delay_margin_s, 8), 0.0) << "case " << i;
      ++checked_pade;
    }
  }
  EXPECT_GT(checked_pade, 100);
}

TEST(StabilityTest, HeavyArmNeutralSystemHasZeroMargin) {
  AxisModel a{1.0, 50.0, 0.0, 1.2, 10.0, 500.0};
  const AxisStability st = AnalyzeAxis(a);
  EXPECT_EQ(st.delay_margin_s, 0.0);
  EXPECT_GT(st.hf_gain, 1.0);
  // No crossover at all when the robot dominates at every frequency: infinite margin.
  AxisModel b{2.0, 50.0, 0.0, 1.0, 10.0, 0.0};
  EXPECT_TRUE(std::isinf(AnalyzeAxis(b).delay_margin_s));
  // Non-finite input: not stable, zero margin.
  AxisModel c{std::nan(""), 50.0, 0.0, 1.0, 10.0, 0.0};
  EXPECT_FALSE(AnalyzeAxis(c).undelayed_stable);
  EXPECT_EQ(AnalyzeAxis(c).delay_margin_s, 0.0);
}

TEST(StabilityTest, ThreeAxisCheckUsesPrincipalAxesOfArmStiffness) {
  // Stiff along a rotated direction; robot damping large along it, small across: passes. Swap
  // the robot damping onto the wrong axes: the stiff axis has too little damping: fails.
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  ArmImpedance arm;
  arm.k = r * Eigen::Vector3d(200, 400, 3000).asDiagonal() * r.transpose();
  arm.d = 15.0 * Eigen::Matrix3d::Identity();
  arm.m = 1.5 * Eigen::Matrix3d::Identity();
  arm.valid = true;
  const ArmAxes axes = DecomposeArm(arm);
  EXPECT_NEAR(axes.k(2), 3000.0, 1e-9);
  EXPECT_NEAR(std::abs(axes.basis.col(2).dot(r.col(2))), 1.0, 1e-9);
  StabilityConfig cfg;  // 30 ms, factor 1.5
  const Eigen::Matrix3d m = 4.0 * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d good = r * Eigen::Vector3d(15, 20, 150).asDiagonal() * r.transpose();
  const Eigen::Matrix3d bad = r * Eigen::Vector3d(150, 20, 15).asDiagonal() * r.transpose();
  const StabilityReport ok = CheckStabilityPerAxis(m, good, Eigen::Matrix3d::Zero(), axes, cfg);
  const StabilityReport ko = CheckStabilityPerAxis(m, bad, Eigen::Matrix3d::Zero(), axes, cfg);
  EXPECT_TRUE(ok.ok) << ok.why << " margin " << ok.delay_margin_s;
  EXPECT_FALSE(ko.ok);
  EXPECT_EQ(ko.worst_axis, 2);
  // Shared axes (symmetric arm, robot set diagonal in its basis): the full 3-DOF check agrees.
  const StabilityReport ok3 = CheckStability(m, good, Eigen::Matrix3d::Zero(), arm, cfg);
  const StabilityReport ko3 = CheckStability(m, bad, Eigen::Matrix3d::Zero(), arm, cfg);
  EXPECT_TRUE(ok3.ok) << ok3.why;
  EXPECT_FALSE(ko3.ok);
  EXPECT_NEAR(ok3.delay_margin_s, ok.delay_margin_s, 1e-7);
  EXPECT_NEAR(ko3.delay_margin_s, ko.delay_margin_s, 1e-7);
  // Independent 1-DOF value along the stiff axis.
  AxisModel stiff{4.0, 15.0, 0.0, 1.5, 15.0, 3000.0};
  EXPECT_NEAR(ko.delay_margin_s, SweepDelayMargin(stiff), 1e-6);
}

TEST(StabilityTest, ConfigValidationNamesField) {
  StabilityConfig c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why));
  c.max_hf_gain = 1.5;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("stability.max_hf_gain = 1.5"), std::string::npos) << why;
}

}  // namespace
}  // namespace tonus::admittance
