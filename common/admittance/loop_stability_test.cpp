// The exact 3-DOF delay margin (Kronecker construction) against three independent computations:
// (a) a dense frequency sweep of the eigenvalue loci of G(jw) = P^-1 Z with bisection on the
// unit-circle crossing, (b) the roots of the characteristic matrix polynomial with a [10/10] Padé
// approximant of the delay (stable just below T*, unstable just above), (c) a time-domain
// simulation of the delayed neutral loop with bisection on the delay. Arms: seeded random
// non-symmetric K_H within the retuner's accepted bounds (asymmetry <= 0.5, K <= 5000 N/m).
#include "admittance/loop_stability.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "admittance/stability.hpp"
#include "admittance/test_oracles.hpp"

namespace tonus::admittance {
namespace {

using testing_oracles::Cx;
using testing_oracles::Loop;
using testing_oracles::RandomLoop;
using testing_oracles::SweepMargin;

// Oracle (b): largest Re(s T) over the roots of det(P(s) Den(s) + Z(s) Num(s)), e^{-sT} ~ Num/Den
// the [n/n] Padé approximant, in the scaled variable u = s T (same sign of the real part).
double PadeMaxRealPart(const Loop& l, double t, int n) {
  auto fact = [](int k) {
    double f = 1;
    for (int i = 2; i <= k; ++i) f *= i;
    return f;
  };
  std::vector<double> den(n + 1), num(n + 1);
  for (int k = 0; k <= n; ++k) {
    den[k] = fact(2 * n - k) * fact(n) / (fact(2 * n) * fact(k) * fact(n - k));
    num[k] = (k % 2 ? -1.0 : 1.0) * den[k];
  }
  // P(u/T) T^2 = M u^2 + D T u + K T^2, the same for Z.
  const Eigen::Matrix3d p[3] = {l.k_d * t * t, l.d_d * t, l.m_d};
  const Eigen::Matrix3d z[3] = {l.arm.k * t * t, l.arm.d * t, l.arm.m};
  const int deg = n + 2;
  std::vector<Eigen::Matrix3d> c(deg + 1, Eigen::Matrix3d::Zero());
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k <= n; ++k) c[i + k] += p[i] * den[k] + z[i] * num[k];
  // u = gamma v balances the Padé coefficients (its poles have |u| ~ n); Re v has Re u's sign.
  const double gamma = static_cast<double>(n);
  for (int k = 0; k <= deg; ++k) c[k] *= std::pow(gamma, k);
  const Eigen::Matrix3d lead_inv = c[deg].inverse();
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(3 * deg, 3 * deg);
  comp.block(0, 3, 3 * (deg - 1), 3 * (deg - 1)).setIdentity();
  for (int k = 0; k < deg; ++k) comp.block(3 * (deg - 1), 3 * k, 3, 3) = -lead_inv * c[k];
  Eigen::EigenSolver<Eigen::MatrixXd> es(comp, false);
  return es.eigenvalues().real().maxCoeff();
}

// Oracle (c): M_d x'' + D_d x' + K_d x = -(M_H x'' + D_H x' + K_H x)(t - T), semi-implicit Euler
// at 0.1 ms, history interpolated linearly. Returns peak |x| over [6, 8) s / over [2, 4) s.
double SimulatedGrowth(const Loop& l, double t_delay) {
  const double dt = 1e-4;
  const int n = 80000;
  std::vector<Eigen::Vector3d> xs(n + 1), vs(n + 1), as(n + 1);
  Eigen::Vector3d x(0.01, -0.005, 0.007), v = Eigen::Vector3d::Zero();
  const Eigen::Matrix3d md_inv = l.m_d.inverse();
  double peak1 = 0.0, peak3 = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double td = i * dt - t_delay;
    Eigen::Vector3d xd = Eigen::Vector3d::Zero(), vd = xd, ad = xd;
    if (td >= 0.0) {
      const int j = static_cast<int>(td / dt);
      const double f = td / dt - j;
      const int j1 = std::min(j + 1, i);
      xd = (1 - f) * xs[j] + f * xs[j1];
      vd = (1 - f) * vs[j] + f * vs[j1];
      ad = (1 - f) * as[j] + f * as[j1];
    } else {
      xd = xs.empty() || i == 0 ? x : xs[0];  // before t = 0 the arm holds the initial offset
    }
    const Eigen::Vector3d a =
        md_inv * (-l.d_d * v - l.k_d * x - l.arm.m * ad - l.arm.d * vd - l.arm.k * xd);
    xs[i] = x;
    vs[i] = v;
    as[i] = a;
    const double tt = i * dt;
    if (tt >= 2.0 && tt < 4.0) peak1 = std::max(peak1, x.norm());
    if (tt >= 6.0) peak3 = std::max(peak3, x.norm());
    v += dt * a;
    x += dt * v;
    if (!x.allFinite() || x.norm() > 1e6) return 1e12;
  }
  return peak3 / std::max(peak1, 1e-300);
}

TEST(LoopStabilityTest, IsotropicLoopMatchesClosedForm1Dof) {
  // Everything isotropic: the 3-DOF loop is three copies of the 1-DOF one.
  const AxisModel a{1.0, 10.0, 0.0, 0.0, 0.0, 100.0};
  Loop l;
  l.m_d = Eigen::Matrix3d::Identity();
  l.d_d = 10.0 * Eigen::Matrix3d::Identity();
  l.k_d.setZero();
  l.arm.k = 100.0 * Eigen::Matrix3d::Identity();
  const LoopStability st = AnalyzeLoop(l.m_d, l.d_d, l.k_d, l.arm);
  EXPECT_TRUE(st.undelayed_stable);
  EXPECT_NEAR(st.delay_margin_s, 0.11506141436560498, 1e-9);
  EXPECT_NEAR(st.crossover_rad_s, 7.861513777574233, 1e-8);
  EXPECT_NEAR(st.delay_margin_s, AnalyzeAxis(a).delay_margin_s, 1e-9);
}

TEST(LoopStabilityTest, RandomNonSymmetricArmsAgreeWithSweepPadeAndSimulation) {
  std::mt19937_64 rng(20261215);
  int finite = 0, pade_checked = 0, sim_checked = 0, per_axis_overestimates = 0;
  for (int i = 0; i < 150; ++i) {
    const Loop l = RandomLoop(rng, i);
    const LoopStability st = AnalyzeLoop(l.m_d, l.d_d, l.k_d, l.arm);
    // Undelayed stability against the Padé roots at a negligible delay.
    const bool undelayed_ref = PadeMaxRealPart(l, 1e-7, 4) < 1e-12;
    ASSERT_EQ(st.undelayed_stable, undelayed_ref) << "case " << i << " " << st.undelayed_abscissa;
    if (!st.undelayed_stable) {
      EXPECT_EQ(st.delay_margin_s, 0.0);
      continue;
    }
    ASSERT_LT(st.hf_gain, 1.0) << i;
    const double sweep = SweepMargin(l);
    if (std::isinf(sweep)) {
      EXPECT_TRUE(std::isinf(st.delay_margin_s)) << "case " << i;
      continue;
    }
    ++finite;
    // Within 2 % of the independent value and never above it (1e-9 for rounding).
    ASSERT_LE(st.delay_margin_s, sweep * (1.0 + 1e-9)) << "case " << i;
    ASSERT_GE(st.delay_margin_s, 0.98 * sweep) << "case " << i;
    // Padé roots: stable at 0.98 T*, unstable at 1.02 T*.
    if (st.phase_rad < 5.0) {
      EXPECT_LT(PadeMaxRealPart(l, 0.98 * st.delay_margin_s, 10), 0.0) << "case " << i;
      EXPECT_GT(PadeMaxRealPart(l, 1.02 * st.delay_margin_s, 10), 0.0) << "case " << i;
      ++pade_checked;
    }
    // Time domain on every 10th case: decays at 0.9 T*, grows at 1.1 T*.
    if (i % 10 == 0 && st.delay_margin_s < 0.2) {
      EXPECT_LT(SimulatedGrowth(l, 0.9 * st.delay_margin_s), 1.0) << "case " << i;
      EXPECT_GT(SimulatedGrowth(l, 1.1 * st.delay_margin_s), 1.0) << "case " << i;
      ++sim_checked;
    }
    // What the old axis-by-axis check on sym(K_H) reports for the same loop.
    const ArmAxes axes = DecomposeArm(l.arm);
    StabilityConfig cfg;
    const StabilityReport old = CheckStabilityPerAxis(l.m_d, l.d_d, l.k_d, axes, cfg);
    if (old.delay_margin_s > 1.05 * sweep) ++per_axis_overestimates;
  }
  EXPECT_GT(finite, 100);
  EXPECT_GT(pade_checked, 80);
  EXPECT_GE(sim_checked, 5);
  // The defect of issue 12 is real on this population: the old check overestimates often.
  EXPECT_GT(per_axis_overestimates, 10);
  RecordProperty("per_axis_overestimates", per_axis_overestimates);
}

TEST(LoopStabilityTest, TimeDomainBisectionOnDelayMatchesMargin) {
  std::mt19937_64 rng(4242);
  int done = 0;
  for (int i = 0; i < 40 && done < 4; ++i) {
    const Loop l = RandomLoop(rng, i);
    const LoopStability st = AnalyzeLoop(l.m_d, l.d_d, l.k_d, l.arm);
    if (!st.undelayed_stable || !(st.delay_margin_s < 0.1)) continue;
    double lo = 0.5 * st.delay_margin_s, hi = 1.5 * st.delay_margin_s;
    for (int it = 0; it < 10; ++it) {
      const double mid = 0.5 * (lo + hi);
      (SimulatedGrowth(l, mid) < 1.0 ? lo : hi) = mid;
    }
    // Growth over 4 s resolves the onset to a few per cent; the reported margin is never above.
    EXPECT_NEAR(0.5 * (lo + hi), st.delay_margin_s, 0.05 * st.delay_margin_s) << "case " << i;
    EXPECT_LE(st.delay_margin_s, hi) << "case " << i;
    ++done;
  }
  EXPECT_EQ(done, 4);
}

TEST(LoopStabilityTest, CirculatoryStiffnessCanDestabiliseWithoutDelay) {
  // A strong curl field with little damping: flutter at T = 0 (the symmetric part alone is
  // stable at any damping). The check must see it.
  Loop l;
  l.m_d = 2.0 * Eigen::Matrix3d::Identity();
  l.d_d = 10.0 * Eigen::Matrix3d::Identity();
  l.k_d.setZero();
  l.arm.k << 1000, -600, 0, 600, 1000, 0, 0, 0, 1000;
  l.arm.m = 0.5 * Eigen::Matrix3d::Identity();
  const LoopStability st = AnalyzeLoop(l.m_d, l.d_d, l.k_d, l.arm);
  EXPECT_FALSE(st.undelayed_stable);
  EXPECT_GT(PadeMaxRealPart(l, 1e-7, 4), 0.0);
  EXPECT_EQ(st.delay_margin_s, 0.0);
}

TEST(LoopStabilityTest, RejectsNonPositiveRobotSetsAndHeavyArm) {
  Loop l;
  l.m_d = 2.0 * Eigen::Matrix3d::Identity();
  l.d_d = 50.0 * Eigen::Matrix3d::Identity();
  l.k_d.setZero();
  l.arm.k = 500.0 * Eigen::Matrix3d::Identity();
  l.arm.m = 2.5 * Eigen::Matrix3d::Identity();  // heavier than the robot: neutral, margin 0
  LoopStability st = AnalyzeLoop(l.m_d, l.d_d, l.k_d, l.arm);
  EXPECT_GT(st.hf_gain, 1.0);
  EXPECT_EQ(st.delay_margin_s, 0.0);
  l.arm.m.setZero();
  l.d_d(2, 2) = -1.0;
  st = AnalyzeLoop(l.m_d, l.d_d, l.k_d, l.arm);
  EXPECT_FALSE(st.inputs_ok);
  EXPECT_EQ(st.delay_margin_s, 0.0);
}

}  // namespace
}  // namespace tonus::admittance
